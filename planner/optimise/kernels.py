"""Compiled kernels for GPMP2's inner loop (numba, cached on disk).

``linearise`` computes at once what ``gpmp2._Problem.linear_blocks`` computes in numpy
(the reference, which the tests hold this to 1e-9): every factor's whitened residual and
Jacobian blocks per support interval: the GP prior, the obstacle hinges at the supports and
the interpolated checks (the SDF read bilinearly, as ``SignedDistanceField.query``), the
anchors and the curvature hinges. In numpy that is some sixty small array operations per
linearisation, whose dispatch was most of the time on a map like paper-1 (80 supports).

The kernel has one explicit signature and is compiled on first use, not at import
(``cache=True``: a process after the first loads the machine code from ``__pycache__``).
"""

from __future__ import annotations

import math
import threading
from collections.abc import Callable

import numpy as np

SPEED_FLOOR = 1e-3  # m/s: below it a curvature Jacobian treats the speed as this


def _linearise(x, values, ox, oy, cell, prior_a1, prior_a2, phi, whiten, lam, psi, eps_int,
               sig_int, eps_sup, sig_sup, anchor_w, anchor_pos, lam_full, psi_full, curv_w,
               kappa, curved, a1, a2, res, last):  # pragma: no cover  (runs compiled)
    """Fill ``a1, a2 (N-1, m, 4)``, ``res (N-1, m)`` and ``last (3,)`` (the last support's
    hinge residual and its gradient) for support states ``x (N, 4)``; the rows as in
    ``_Problem.linear_blocks``."""
    h, w = values.shape

    def hinge(px, py, eps, sig):
        """Whitened hinge ``max(0, eps - d) / sig`` at one point and its gradient, ``d`` the
        signed distance read as ``SignedDistanceField.query`` reads it (beyond the padded field
        it keeps decreasing with the distance outside)."""
        fx = (px - ox) / cell - 0.5
        fy = (py - oy) / cell - 0.5
        cx = min(max(fx, 0.0), w - 1.0)
        cy = min(max(fy, 0.0), h - 1.0)
        x0 = min(int(math.floor(cx)), w - 2)
        y0 = min(int(math.floor(cy)), h - 2)
        tx = cx - x0
        ty = cy - y0
        v00 = values[y0, x0]
        v10 = values[y0, x0 + 1]
        v01 = values[y0 + 1, x0]
        v11 = values[y0 + 1, x0 + 1]
        a = v00 + (v10 - v00) * tx
        b = v01 + (v11 - v01) * tx
        d = a + (b - a) * ty
        gx = ((v10 - v00) * (1 - ty) + (v11 - v01) * ty) / cell
        gy = (b - a) / cell
        dx = (fx - cx) * cell
        dy = (fy - cy) * cell
        outside = math.hypot(dx, dy)
        if outside > 0:
            d = d - outside
            gx = -dx / outside
            gy = -dy / outside
        if d < eps:
            return (eps - d) / sig, -gx / sig, -gy / sig
        return 0.0, 0.0, 0.0

    def curvature(xi, xj, wt, ji, jj, r):
        """One interval's curvature hinge rows: ``r (K+1,)`` and the Jacobians ``ji, jj
        (K+1, 4)``, as ``_Problem.curvature``."""
        m = lam_full.shape[0]
        dense = np.empty((m, 4))
        for j in range(m):
            for a in range(4):
                s = 0.0
                for b in range(4):
                    s += lam_full[j, a, b] * xi[b]
                t = 0.0
                for b in range(4):
                    t += psi_full[j, a, b] * xj[b]
                dense[j, a] = s + t
        floor = SPEED_FLOOR * SPEED_FLOOR
        ga = np.empty(4)
        gb = np.empty(4)
        for j in range(m - 1):
            vax, vay = dense[j, 2], dense[j, 3]
            vbx, vby = dense[j + 1, 2], dense[j + 1, 3]
            turn = math.atan2(vax * vby - vay * vbx, vax * vbx + vay * vby)
            cx = dense[j + 1, 0] - dense[j, 0]
            cy = dense[j + 1, 1] - dense[j, 1]
            dist = math.hypot(cx, cy)
            excess = abs(turn) - kappa * dist
            for a in range(4):
                ji[j, a] = 0.0
                jj[j, a] = 0.0
            if not excess > 0:
                r[j] = 0.0
                continue
            r[j] = excess * wt
            coef = (1.0 if turn > 0 else (-1.0 if turn < 0 else 0.0)) * wt
            nrm = max(dist, 1e-12)
            ux, uy = cx / nrm, cy / nrm
            sa = max(vax * vax + vay * vay, floor)
            sb = max(vbx * vbx + vby * vby, floor)
            dist_w = kappa * wt
            ga[0], ga[1] = dist_w * ux, dist_w * uy
            ga[2], ga[3] = -coef * (-vay / sa), -coef * (vax / sa)
            gb[0], gb[1] = -dist_w * ux, -dist_w * uy
            gb[2], gb[3] = coef * (-vby / sb), coef * (vbx / sb)
            for b in range(4):
                si, sj, ti, tj = 0.0, 0.0, 0.0, 0.0
                for a in range(4):
                    si += ga[a] * lam_full[j, a, b]
                    sj += gb[a] * lam_full[j + 1, a, b]
                    ti += ga[a] * psi_full[j, a, b]
                    tj += gb[a] * psi_full[j + 1, a, b]
                ji[j, b] = si + sj
                jj[j, b] = ti + tj

    n = x.shape[0]
    k = lam.shape[0]
    a1[:] = 0.0
    a2[:] = 0.0
    res[:] = 0.0
    p = np.empty(2)
    e = np.empty(4)
    # the obstacle hinge of every support state (the last one's goes to ``last``)
    r_sup = np.empty(n)
    g_sup = np.empty((n, 2))
    for i in range(n):
        r_sup[i], g_sup[i, 0], g_sup[i, 1] = hinge(x[i, 0], x[i, 1], eps_sup[i], sig_sup[i])
    last[0], last[1], last[2] = r_sup[n - 1], g_sup[n - 1, 0], g_sup[n - 1, 1]
    for i in range(n - 1):
        xi, xj = x[i], x[i + 1]
        # GP prior: L (x_j - Phi x_i)
        for a in range(4):
            s = 0.0
            for b in range(4):
                s += phi[a, b] * xi[b]
            e[a] = xj[a] - s
        for a in range(4):
            s = 0.0
            for b in range(4):
                s += whiten[a, b] * e[b]
            res[i, a] = s
            for b in range(4):
                a1[i, a, b] = prior_a1[a, b]
                a2[i, a, b] = prior_a2[a, b]
        # obstacle hinges at the interpolated checks
        for j in range(k):
            for a in range(2):
                s = 0.0
                for b in range(4):
                    s += lam[j, a, b] * xi[b]
                t = 0.0
                for b in range(4):
                    t += psi[j, a, b] * xj[b]
                p[a] = s + t
            q = i * k + j
            r, gx, gy = hinge(p[0], p[1], eps_int[q], sig_int[q])
            res[i, 4 + j] = r
            for b in range(4):
                a1[i, 4 + j, b] = gx * lam[j, 0, b] + gy * lam[j, 1, b]
                a2[i, 4 + j, b] = gx * psi[j, 0, b] + gy * psi[j, 1, b]
        # the support's own hinge and its anchor
        res[i, 4 + k] = r_sup[i]
        a1[i, 4 + k, 0] = g_sup[i, 0]
        a1[i, 4 + k, 1] = g_sup[i, 1]
        wa = anchor_w[i]
        a1[i, 5 + k, 0] = wa
        a1[i, 6 + k, 1] = wa
        res[i, 5 + k] = wa * (xi[0] - anchor_pos[i, 0])
        res[i, 6 + k] = wa * (xi[1] - anchor_pos[i, 1])
        if curved:
            curvature(xi, xj, curv_w[i], a1[i, 7 + k:], a2[i, 7 + k:], res[i, 7 + k:])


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
            sig = types.void(v2, sdf, f8, f8, f8, v2, v2, v2, v2, v3, v3, v1, v1, v1, v1, v1,
                             v2, v3, v3, v1, f8, types.boolean, v3, v3, v2, v1)
            _COMPILED["linearise"] = numba.njit(sig, cache=True, nogil=True,
                                                error_model="numpy")(_linearise)
        return _COMPILED["linearise"]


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
    arrays and scalars, in ``_linearise``'s order from ``values`` to ``curved``."""
    n = len(x)
    a1 = np.empty((n - 1, rows, 4))
    a2 = np.empty((n - 1, rows, 4))
    res = np.empty((n - 1, rows))
    last = np.empty(3)
    _compiled()(np.ascontiguousarray(x, dtype=np.float64), *inputs, a1, a2, res, last)
    return a1, a2, res, last
