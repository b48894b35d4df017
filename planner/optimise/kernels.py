"""Compiled kernels for GPMP2's inner loop (numba, cached on disk).

``linearise`` computes at once what ``gpmp2._Problem.numpy_blocks`` computes in numpy
(the reference, which the tests hold this to 1e-9): every factor's whitened residual and
Jacobian blocks per support interval: the GP prior, the obstacle hinges at the supports and
the interpolated checks (the SDF read bilinearly, as ``SignedDistanceField.query``), the
anchors and the curvature hinges. In numpy that is some sixty small array operations per
linearisation, whose dispatch was most of the time on a map like paper-1 (80 supports).

The kernel has one explicit signature and is compiled on first use, not at import: about
5 s of CPU the first time on a clone (measured 4.7-6 s on the shared 2-core machine), then
``cache=True`` has every later process load the machine code from ``__pycache__`` (about
0.5 s with numba's import).
"""

from __future__ import annotations

import math
import threading
from collections.abc import Callable

import numpy as np

SPEED_FLOOR = 1e-3  # m/s: below it a curvature Jacobian treats the speed as this


def _linearise(x, values, ox, oy, cell, prior_a1, prior_a2, phi, whiten, eps_int, sig_int,
               eps_sup, sig_sup, anchor_w, anchor_pos, lam_full, psi_full, curv_w, kappa,
               curved, scratch, a1, a2, res, last):  # pragma: no cover  (runs compiled)
    """Fill ``a1, a2 (N-1, m, 4)``, ``res (N-1, m)`` (given zeroed) and ``last (3,)`` (the
    last support's hinge residual and gradient) for support states ``x (N, 4)``, the rows
    as in ``_Problem.linear_blocks``; ``scratch (K+3, 4)``: room for one interval's states.

    Written without closures, slices or allocations, each check's hinge at one place: every
    one of those costs numba a compilation of its own.
    """
    n = x.shape[0]
    k = lam_full.shape[0] - 2
    h, w = values.shape
    floor = SPEED_FLOOR * SPEED_FLOOR
    for i in range(n - 1):
        # the interval's states: support i, the K checks, support i+1 (Lambda xi + Psi xj)
        for j in range(k + 2):
            for a in range(4):
                s = 0.0
                for b in range(4):
                    s += lam_full[j, a, b] * x[i, b]
                t = 0.0
                for b in range(4):
                    t += psi_full[j, a, b] * x[i + 1, b]
                scratch[j, a] = s + t
        # GP prior rows: L (x_j - Phi x_i)
        for a in range(4):
            s = 0.0
            for b in range(4):
                s += phi[a, b] * x[i, b]
            scratch[k + 2, a] = x[i + 1, a] - s
        for a in range(4):
            s = 0.0
            for b in range(4):
                s += whiten[a, b] * scratch[k + 2, b]
                a1[i, a, b] = prior_a1[a, b]
                a2[i, a, b] = prior_a2[a, b]
            res[i, a] = s
        # obstacle hinges max(0, eps - d) / sig: support i (j = 0), the checks (1..K) and,
        # on the last interval, the goal's support (K+1); d read as SignedDistanceField.query
        for j in range(k + 2 if i == n - 2 else k + 1):
            if j == 0:
                eps, sig = eps_sup[i], sig_sup[i]
            elif j <= k:
                eps, sig = eps_int[i * k + j - 1], sig_int[i * k + j - 1]
            else:
                eps, sig = eps_sup[n - 1], sig_sup[n - 1]
            fx = (scratch[j, 0] - ox) / cell - 0.5
            fy = (scratch[j, 1] - oy) / cell - 0.5
            cx = min(max(fx, 0.0), w - 1.0)
            cy = min(max(fy, 0.0), h - 1.0)
            x0 = min(int(math.floor(cx)), w - 2)
            y0 = min(int(math.floor(cy)), h - 2)
            tx = cx - x0
            ty = cy - y0
            v00, v10 = values[y0, x0], values[y0, x0 + 1]
            v01, v11 = values[y0 + 1, x0], values[y0 + 1, x0 + 1]
            lo = v00 + (v10 - v00) * tx
            hi = v01 + (v11 - v01) * tx
            d = lo + (hi - lo) * ty
            gx = ((v10 - v00) * (1 - ty) + (v11 - v01) * ty) / cell
            gy = (hi - lo) / cell
            dx = (fx - cx) * cell  # beyond the padded field: more negative with the distance
            dy = (fy - cy) * cell
            outside = math.hypot(dx, dy)
            if outside > 0:
                d = d - outside
                gx = -dx / outside
                gy = -dy / outside
            r, rx, ry = 0.0, 0.0, 0.0
            if d < eps:
                r, rx, ry = (eps - d) / sig, -gx / sig, -gy / sig
            if j == 0:
                res[i, 4 + k] = r
                a1[i, 4 + k, 0] = rx
                a1[i, 4 + k, 1] = ry
            elif j <= k:
                res[i, 3 + j] = r
                for b in range(4):
                    a1[i, 3 + j, b] = rx * lam_full[j, 0, b] + ry * lam_full[j, 1, b]
                    a2[i, 3 + j, b] = rx * psi_full[j, 0, b] + ry * psi_full[j, 1, b]
            else:
                last[0], last[1], last[2] = r, rx, ry
        # anchor rows of support i
        wa = anchor_w[i]
        a1[i, 5 + k, 0] = wa
        a1[i, 6 + k, 1] = wa
        res[i, 5 + k] = wa * (x[i, 0] - anchor_pos[i, 0])
        res[i, 6 + k] = wa * (x[i, 1] - anchor_pos[i, 1])
        if not curved:
            continue
        # curvature hinges between consecutive states, as _Problem.curvature
        wt = curv_w[i]
        for j in range(k + 1):
            row = 7 + k + j
            vax, vay = scratch[j, 2], scratch[j, 3]
            vbx, vby = scratch[j + 1, 2], scratch[j + 1, 3]
            turn = math.atan2(vax * vby - vay * vbx, vax * vbx + vay * vby)
            cx = scratch[j + 1, 0] - scratch[j, 0]
            cy = scratch[j + 1, 1] - scratch[j, 1]
            dist = math.hypot(cx, cy)
            excess = abs(turn) - kappa * dist
            if not excess > 0:
                continue
            res[i, row] = excess * wt
            coef = (1.0 if turn > 0 else (-1.0 if turn < 0 else 0.0)) * wt
            nrm = max(dist, 1e-12)
            ux, uy = cx / nrm, cy / nrm
            sa = max(vax * vax + vay * vay, floor)
            sb = max(vbx * vbx + vby * vby, floor)
            dist_w = kappa * wt
            ga0, ga1, ga2, ga3 = dist_w * ux, dist_w * uy, -coef * (-vay / sa), -coef * (vax / sa)
            gb0, gb1, gb2, gb3 = -dist_w * ux, -dist_w * uy, coef * (-vby / sb), coef * (vbx / sb)
            for b in range(4):
                si = (ga0 * lam_full[j, 0, b] + ga1 * lam_full[j, 1, b]
                      + ga2 * lam_full[j, 2, b] + ga3 * lam_full[j, 3, b])
                sj = (gb0 * lam_full[j + 1, 0, b] + gb1 * lam_full[j + 1, 1, b]
                      + gb2 * lam_full[j + 1, 2, b] + gb3 * lam_full[j + 1, 3, b])
                ti = (ga0 * psi_full[j, 0, b] + ga1 * psi_full[j, 1, b]
                      + ga2 * psi_full[j, 2, b] + ga3 * psi_full[j, 3, b])
                tj = (gb0 * psi_full[j + 1, 0, b] + gb1 * psi_full[j + 1, 1, b]
                      + gb2 * psi_full[j + 1, 2, b] + gb3 * psi_full[j + 1, 3, b])
                a1[i, row, b] = si + sj
                a2[i, row, b] = ti + tj


_LOCK = threading.Lock()
_COMPILED: dict[str, Callable] = {}


def _compiled() -> Callable:
    """``_linearise`` compiled for its one signature (once per process; loaded from numba's
    on-disk cache after the first process)."""
    with _LOCK:
        if "linearise" not in _COMPILED:
            import numba
            from numba import types

            f8 = types.float64
            v1, v2, v3 = f8[::1], f8[:, ::1], f8[:, :, ::1]
            sdf = types.Array(f8, 2, "C", readonly=True)
            sig = types.void(v2, sdf, f8, f8, f8, v2, v2, v2, v2, v1, v1, v1, v1, v1, v2, v3,
                             v3, v1, f8, types.boolean, v2, v3, v3, v2, v1)
            _COMPILED["linearise"] = numba.njit(sig, cache=True, nogil=True,
                                                error_model="numpy")(_linearise)
        return _COMPILED["linearise"]


def preload() -> None:
    """Compile (or load from the on-disk cache) every kernel now: a worker process does it
    at its start, so its first plan does not pay it."""
    _compiled()


def read_only(values: np.ndarray) -> np.ndarray:
    """``values`` as the kernel takes a field: float64, C-contiguous, read-only (a view where
    it already is float64 and contiguous)."""
    out = np.ascontiguousarray(values, dtype=np.float64)
    if out.flags.writeable:
        out = out.view()
        out.setflags(write=False)
    return out


def linearise(x: np.ndarray, rows: int, inputs: tuple
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(a1, a2, res, last)`` of support states ``x (N, 4)``: Jacobian blocks ``(N-1, rows,
    4)`` of each interval's first and second state, its residuals ``(N-1, rows)``, and the
    last support's hinge residual and gradient ``(3,)``. ``inputs``: the problem's fixed
    arrays and scalars, in ``_linearise``'s order from ``values`` to ``scratch``."""
    n = len(x)
    a1 = np.zeros((n - 1, rows, 4))
    a2 = np.zeros((n - 1, rows, 4))
    res = np.zeros((n - 1, rows))
    last = np.zeros(3)
    _compiled()(np.ascontiguousarray(x, dtype=np.float64), *inputs, a1, a2, res, last)
    return a1, a2, res, last
