"""GPMP2: trajectory optimisation as MAP inference on a factor graph (Mukadam et al. 2018).

Variables are support states ``x_i = [px, py, vx, vy]``, ``dt`` apart. Factors:

- a constant-velocity GP prior between neighbours (``planner.optimise.gp``);
- tight priors on the start and goal states;
- obstacle factors, the hinge ``max(0, eps - d(p)) / sigma`` on the signed distance ``d`` at
  every support state and at ``check_inter`` GP-interpolated states between neighbours;
- optionally (beyond the paper, off by default) curvature factors, the hinge
  ``max(0, |dheading| - kappa * ds) / sigma_kappa`` between consecutive checked states, which
  bound the turning per metre where the walls leave room for it.

The solver is Levenberg-Marquardt on gtsam's factor-graph machinery. Every iteration all
residuals and Jacobians are computed vectorised in numpy and handed to gtsam as a linear
``GaussianFactorGraph`` (one ``JacobianFactor`` per interval, damping rows included), which
gtsam eliminates. ``solver="gtsam-lm"`` instead runs gtsam's own
``LevenbergMarquardtOptimizer`` on ``CustomFactor``s: slower (a Python callback per factor),
kept as the reference the fast path is tested against.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field
from functools import cached_property, lru_cache

import gtsam
import numpy as np

from planner.core.params import GPMP2Settings
from planner.optimise import gp, kernels
from planner.world.sdf import SignedDistanceField


@dataclass(frozen=True)
class GPMP2Result:
    """Optimised support states ``(N, 4)``, their spacing and the LM history."""

    states: np.ndarray
    dt: float
    iterates: list[np.ndarray] = field(repr=False)  # accepted positions (N, 2), first = init
    errors: list[float] = field(repr=False)  # total cost 0.5*||r||^2 per iterate
    iterations: int = 0
    time_ms: float = 0.0
    timed_out: bool = False  # stopped at ``stop_at`` before converging

    def dense(self, n_inter: int, qc: float) -> np.ndarray:
        """GP-interpolated positions ``(M, 2)`` between the support states."""
        return gp.interpolate(self.states, self.dt, n_inter, qc)[:, :2]


# ----------------------------------------------------------------------------- problem
def _apply(mats: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``out[n, k] = mats[k] @ x[n]`` for ``mats`` ``(K, a, b)`` and ``x`` ``(N, b)``: one
    matrix product (an ``einsum`` over the same indices was the planner's hot spot)."""
    k, a, b = mats.shape
    return (x @ mats.reshape(k * a, b).T).reshape(len(x), k, a)


def _rows(g: np.ndarray, mats: np.ndarray) -> np.ndarray:
    """``out[n, k] = g[n, k] @ mats[k]`` for ``g`` ``(N, K, c)`` and ``mats`` ``(K, c, d)``:
    a matrix product batched over ``k``."""
    return np.matmul(g.transpose(1, 0, 2), mats).transpose(1, 0, 2)


SPEED_FLOOR = kernels.SPEED_FLOOR  # m/s: below it a curvature Jacobian treats the speed as this


class _Problem:
    """Residuals and Jacobians of the whole graph, vectorised over intervals."""

    def __init__(
        self,
        sdf: SignedDistanceField,
        start: np.ndarray,
        goal: np.ndarray,
        n: int,
        settings: GPMP2Settings,
        anchors: np.ndarray | None = None,
        anchor_pos: np.ndarray | None = None,
        epsilons: np.ndarray | None = None,
        sigmas: np.ndarray | None = None,
        curvature_weights: np.ndarray | None = None,
    ) -> None:
        self.sdf = sdf
        self.s = settings
        self.n = n
        # hinge safety distance per support state, and per interval (the tighter end)
        eps = np.full(n, settings.epsilon) if epsilons is None else np.asarray(epsilons, float)
        self.eps_sup = eps
        self.eps_int = np.repeat(np.minimum(eps[:-1], eps[1:]), settings.check_inter)
        sig = np.full(n, settings.obstacle_sigma) if sigmas is None else np.asarray(sigmas, float)
        self.sig_sup = sig
        self.sig_int = np.repeat(np.minimum(sig[:-1], sig[1:]), settings.check_inter)
        self.anchor_w = np.zeros(n) if anchors is None else np.asarray(anchors, dtype=float)
        self.anchor_pos = np.zeros((n, 2)) if anchor_pos is None else np.asarray(anchor_pos)
        self.dt = settings.total_time / (n - 1)
        self.start = start
        self.goal = goal
        self.phi = gp.transition(self.dt)
        self.L = gp.whitening(self.dt, settings.qc)
        self.prior_a1 = -self.L @ self.phi  # d e / d x_i
        self.prior_a2 = self.L  # d e / d x_j
        k = settings.check_inter
        taus = self.dt * np.arange(1, k + 1) / (k + 1)
        mats = [gp.interpolation_matrices(self.dt, t, settings.qc) for t in taus]
        self.lam = np.stack([m[0][:2] for m in mats]) if k else np.zeros((0, 2, 4))
        self.psi = np.stack([m[1][:2] for m in mats]) if k else np.zeros((0, 2, 4))
        # curvature factors: whole states at both supports and every check between them
        eye, zero = np.eye(4), np.zeros((4, 4))
        self.lam_full = np.stack([eye] + [m[0] for m in mats] + [zero])  # (K+2, 4, 4)
        self.psi_full = np.stack([zero] + [m[1] for m in mats] + [eye])
        self.curved = settings.max_curvature > 0
        # per interval, times 1 / curvature_sigma (0: that interval's turns are free)
        self.curv_w = (np.ones(n - 1) if curvature_weights is None
                       else np.asarray(curvature_weights, dtype=float)) / settings.curvature_sigma

    def obstacle_points(self, x: np.ndarray) -> np.ndarray:
        """Checked positions: ``(N-1, K, 2)`` interpolated plus ``(N, 2)`` supports."""
        xi, xj = x[:-1], x[1:]
        inter = _apply(self.lam, xi) + _apply(self.psi, xj)
        return inter

    def hinge(self, pts: np.ndarray, eps, sig) -> tuple[np.ndarray, np.ndarray]:
        """Whitened hinge residual ``(M,)`` and its gradient wrt the points ``(M, 2)``.

        ``eps`` and ``sig``: safety distance and sigma, scalars or one per point.
        """
        d, g = self.sdf.query(pts)
        sig = np.asarray(sig, dtype=float)
        active = d < eps
        r = np.where(active, (eps - d) / sig, 0.0)
        dr = np.where(active[:, None], -g / (sig[..., None] if sig.ndim else sig), 0.0)
        return r, dr

    def curvature(
        self, xi: np.ndarray, xj: np.ndarray, w: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Whitened curvature hinge ``(M, K+1)`` between consecutive checked states of the
        intervals ``xi -> xj`` ``(M, 4)``, and its Jacobians wrt ``xi`` and ``xj``
        ``(M, K+1, 4)``.

        The residual is the velocity's heading change beyond ``max_curvature`` times the
        distance between the two states: zero wherever the path turns gently enough.
        ``w`` ``(M, 1)``: the intervals' weights; default every interval's, in order.
        """
        dense = _apply(self.lam_full, xi) + _apply(self.psi_full, xj)  # (M, K+2, 4)
        a, b = dense[:, :-1], dense[:, 1:]
        va, vb = a[..., 2:], b[..., 2:]
        cross = va[..., 0] * vb[..., 1] - va[..., 1] * vb[..., 0]
        dot = (va * vb).sum(-1)
        turn = np.arctan2(cross, dot)
        chord = b[..., :2] - a[..., :2]
        dist = np.hypot(chord[..., 0], chord[..., 1])
        excess = np.abs(turn) - self.s.max_curvature * dist
        w = self.curv_w[:, None] if w is None else w
        active = excess > 0
        r = np.where(active, excess, 0.0) * w
        coef = np.where(active, np.sign(turn), 0.0) * w  # d r / d |turn|
        unit = chord / np.maximum(dist, 1e-12)[..., None]
        # d heading / d v = perp(v) / |v|^2, perp(v) = (-vy, vx); a near-stop has no heading
        # to speak of, and its floor keeps the Jacobian finite there
        floor = SPEED_FLOOR**2
        perp_a = np.stack([-va[..., 1], va[..., 0]], -1) / np.maximum(
            (va**2).sum(-1), floor)[..., None]
        perp_b = np.stack([-vb[..., 1], vb[..., 0]], -1) / np.maximum(
            (vb**2).sum(-1), floor)[..., None]
        dist_w = np.where(active, self.s.max_curvature, 0.0) * w
        ga = np.concatenate([dist_w[..., None] * unit, -coef[..., None] * perp_a], -1)
        gb = np.concatenate([-dist_w[..., None] * unit, coef[..., None] * perp_b], -1)
        ji = _rows(ga, self.lam_full[:-1]) + _rows(gb, self.lam_full[1:])
        jj = _rows(ga, self.psi_full[:-1]) + _rows(gb, self.psi_full[1:])
        return r, ji, jj

    def residuals(self, x: np.ndarray) -> np.ndarray:
        """All whitened residuals stacked (for the cost)."""
        s = self.s
        prior = (x[1:] - x[:-1] @ self.phi.T) @ self.L.T
        ends = np.concatenate([x[0] - self.start, x[-1] - self.goal]) / s.fix_sigma
        inter = self.obstacle_points(x).reshape(-1, 2)
        r_int, _ = self.hinge(inter, self.eps_int, self.sig_int)
        r_sup, _ = self.hinge(x[:, :2], self.eps_sup, self.sig_sup)
        anchor = (self.anchor_w[:, None] * (x[:, :2] - self.anchor_pos))[:-1].ravel()
        curv = self.curvature(x[:-1], x[1:])[0].ravel() if self.curved else np.zeros(0)
        return np.concatenate([prior.ravel(), ends, r_int, r_sup, anchor, curv])

    def cost(self, x: np.ndarray) -> float:
        r = self.residuals(x)
        return 0.5 * float(r @ r)

    def blocks_cost(self, x: np.ndarray, blocks) -> float:
        """``cost(x)`` from ``linear_blocks(x)``, which hold every residual but the end priors."""
        _, _, res, (r_last, _) = blocks
        w = 1.0 / self.s.fix_sigma
        ends = (((x[0] - self.start) * w) ** 2).sum() + (((x[-1] - self.goal) * w) ** 2).sum()
        return 0.5 * float((res**2).sum() + r_last**2 + ends)

    @property
    def rows(self) -> int:
        """Rows per interval of ``linear_blocks``."""
        k = self.s.check_inter
        return 4 + k + 3 + (k + 1 if self.curved else 0)

    @cached_property
    def _kernel_inputs(self) -> tuple:
        """The problem's fixed arrays and scalars as ``kernels.linearise`` takes them, and
        its scratch space."""
        arr = lambda a: np.array(a, dtype=np.float64, order="C")  # noqa: E731  (a copy)
        return (kernels.read_only(self.sdf.values), float(self.sdf.origin[0]),
                float(self.sdf.origin[1]), float(self.sdf.cell), arr(self.prior_a1),
                arr(self.prior_a2), arr(self.phi), arr(self.L), arr(self.eps_int),
                arr(self.sig_int), arr(self.eps_sup), arr(self.sig_sup), arr(self.anchor_w),
                arr(self.anchor_pos), arr(self.lam_full), arr(self.psi_full), arr(self.curv_w),
                float(self.s.max_curvature), bool(self.curved),
                np.empty((self.s.check_inter + 3, 4)))

    @cached_property
    def damped_buffers(self) -> tuple[np.ndarray, ...]:
        """``_solve_damped``'s arrays, made once per problem (gtsam copies what it is given):
        per interval ``A1, A2 (N-1, m+4, 4)`` and ``b (N-1, m+4)``, the last key's ``A (9, 4)``
        and ``b (9,)``; zero but for the goal prior's rows."""
        rows = self.rows + 4
        w = 1.0 / self.s.fix_sigma
        last = np.zeros((9, 4))
        last[1:5] = w * np.eye(4)
        return (np.zeros((self.n - 1, rows, 4)), np.zeros((self.n - 1, rows, 4)),
                np.zeros((self.n - 1, rows)), last, np.zeros(9))

    def linear_blocks(self, x: np.ndarray):
        """Per-interval Jacobian blocks ``A1, A2 (N-1, m, 4)`` and residuals ``(N-1, m)``,
        compiled (``kernels.linearise``); ``numpy_blocks`` is the same in numpy.

        Rows of interval i: 4 prior, K interpolated obstacle, 1 support obstacle of x_i,
        2 anchor rows of x_i (zero weight where it is not anchored), and with a curvature
        bound K+1 curvature rows.
        The last support's obstacle row and the goal prior come back separately.
        """
        a1, a2, res, last = kernels.linearise(x, self.rows, self._kernel_inputs)
        return a1, a2, res, (last[0], last[1:])

    def numpy_blocks(self, x: np.ndarray):
        """``linear_blocks`` in numpy: the reference the kernel is tested against."""
        n, k = self.n, self.s.check_inter
        prior_r = (x[1:] - x[:-1] @ self.phi.T) @ self.L.T  # (N-1, 4)
        inter = self.obstacle_points(x)  # (N-1, K, 2)
        r_int, g_int = self.hinge(inter.reshape(-1, 2), self.eps_int, self.sig_int)
        r_int = r_int.reshape(n - 1, k)
        g_int = g_int.reshape(n - 1, k, 2)
        r_sup, g_sup = self.hinge(x[:, :2], self.eps_sup, self.sig_sup)
        m = self.rows
        a1 = np.zeros((n - 1, m, 4))
        a2 = np.zeros((n - 1, m, 4))
        a1[:, :4] = self.prior_a1
        a2[:, :4] = self.prior_a2
        if k:
            a1[:, 4 : 4 + k] = _rows(g_int, self.lam)
            a2[:, 4 : 4 + k] = _rows(g_int, self.psi)
        a1[:, 4 + k, :2] = g_sup[:-1]
        w = self.anchor_w[:-1]
        a1[:, 5 + k, 0] = w
        a1[:, 6 + k, 1] = w
        anchor_r = w[:, None] * (x[:-1, :2] - self.anchor_pos[:-1])
        parts = [prior_r, r_int, r_sup[:-1, None], anchor_r]
        if self.curved:
            r_curv, a1[:, 7 + k :], a2[:, 7 + k :] = self.curvature(x[:-1], x[1:])
            parts.append(r_curv)
        res = np.concatenate(parts, axis=1)
        last = (r_sup[-1], g_sup[-1])
        return a1, a2, res, last


# ----------------------------------------------------------------------------- fast path
@lru_cache(maxsize=64)
def _unit(dim: int) -> gtsam.noiseModel.Unit:
    return gtsam.noiseModel.Unit.Create(dim)


@lru_cache(maxsize=64)
def _chain_ordering(n: int) -> gtsam.Ordering:
    """Keys ``0 .. n-1`` in chain order: sequential elimination then has no fill-in."""
    ordering = gtsam.Ordering()
    for i in range(n):
        ordering.push_back(i)
    return ordering


def _solve_damped(problem: _Problem, x: np.ndarray, lam: float, blocks) -> np.ndarray:
    """One damped Gauss-Newton step: gtsam eliminates the linear graph, returns ``dx (N, 4)``.

    The graph has one factor per interval (prior, obstacle and damping rows of its first key),
    one for the last key (its obstacle row, the goal prior, damping) and the start prior.
    """
    a1, a2, res, (r_last, g_last) = blocks
    n, s = problem.n, problem.s
    sq = np.sqrt(lam)
    m = a1.shape[1]
    A1, A2, b, A, b_last = problem.damped_buffers
    A1[:, :m] = a1
    A1[:, m:] = sq * np.eye(4)
    A2[:, :m] = a2
    np.negative(res, out=b[:, :m])
    graph = gtsam.GaussianFactorGraph()
    unit_m = _unit(m + 4)
    add = graph.add  # the graph makes each JacobianFactor itself: one call, not two
    for i in range(n - 1):
        add(i, A1[i], i + 1, A2[i], b[i], unit_m)
    w = 1.0 / s.fix_sigma
    A[0, :2] = g_last
    A[5:] = sq * np.eye(4)
    b_last[0] = -r_last
    b_last[1:5] = -(x[-1] - problem.goal) * w
    add(n - 1, A, b_last, _unit(9))
    add(0, w * np.eye(4), -(x[0] - problem.start) * w, _unit(4))
    bayes_net = graph.eliminateSequential(_chain_ordering(n))
    return np.asarray(bayes_net.optimize().vector()).reshape(n, 4)


def _predicted_decrease(problem: _Problem, x: np.ndarray, dx: np.ndarray, blocks) -> float:
    """Decrease of the linearised cost for step ``dx``: 0.5 (|r|^2 - |r + J dx|^2)."""
    a1, a2, res, (r_last, g_last) = blocks
    lin = res + np.matmul(a1, dx[:-1, :, None])[..., 0] + np.matmul(a2, dx[1:, :, None])[..., 0]
    w = 1.0 / problem.s.fix_sigma
    r_end0 = (x[0] - problem.start) * w
    r_end1 = (x[-1] - problem.goal) * w
    last = r_last + g_last @ dx[-1, :2]
    before = (res**2).sum() + r_last**2 + (r_end0**2).sum() + (r_end1**2).sum()
    after = (lin**2).sum() + last**2 + (((x[0] + dx[0] - problem.start) * w) ** 2).sum() + (
        ((x[-1] + dx[-1] - problem.goal) * w) ** 2
    ).sum()
    return 0.5 * float(before - after)


def _optimise_linear_graph(problem: _Problem, x0: np.ndarray, stop_at: float | None):
    """Levenberg-Marquardt, with the trust region steered by the gain ratio.

    ``lambda`` follows Nielsen's rule (as gtsam's LM with ``useFixedLambdaFactor=false``):
    after an accepted step it shrinks by up to 3x depending on how well the linear model
    predicted the decrease; after a rejected one it grows by a doubling factor. Stops on
    the relative or absolute decrease, like gtsam (with ``undamped_relative_stop``, on the
    relative one only after a step taken without extra damping).
    """
    s = problem.s
    x = x0.copy()
    blocks = problem.linear_blocks(x)
    err = problem.blocks_cost(x, blocks)
    iterates = [x[:, :2].copy()]
    errors = [err]
    lam = s.lambda_initial
    nu = 2.0
    iterations = 0
    timed_out = False
    while iterations < s.max_iterations:
        if stop_at is not None and time.perf_counter() >= stop_at:
            timed_out = True
            break
        iterations += 1
        improved = False
        tries = 0
        while lam <= s.lambda_upper:
            tries += 1
            try:
                dx = _solve_damped(problem, x, lam, blocks)
            except RuntimeError:  # gtsam: nearly indeterminate at this damping
                lam *= nu  # as gtsam's LM does, damp more and try again
                nu *= 2.0
                continue
            x_new = x + dx
            # the new point's linearisation gives its cost, and is the next step's if accepted
            blocks_new = problem.linear_blocks(x_new)
            err_new = problem.blocks_cost(x_new, blocks_new)
            predicted = _predicted_decrease(problem, x, dx, blocks)
            rho = (err - err_new) / predicted if predicted > 0 else -1.0
            if err_new < err and rho > 0:
                improved = True
                lam = max(lam * max(1.0 / 3.0, 1.0 - (2.0 * rho - 1.0) ** 3), 1e-12)
                nu = 2.0
                break
            lam *= nu
            nu *= 2.0
        if not improved:
            break
        decrease = err - err_new
        x, err, blocks = x_new, err_new, blocks_new
        iterates.append(x[:, :2].copy())
        errors.append(err)
        small = decrease <= s.relative_tol * errors[-2]
        if decrease <= s.absolute_tol or (small and (tries == 1 or not s.undamped_relative_stop)):
            break
    return x, iterates, errors, iterations, timed_out


# ----------------------------------------------------------------------------- reference
def _gtsam_factors(problem: _Problem) -> list[tuple[str, gtsam.NonlinearFactor]]:
    """The graph's factors as gtsam ``CustomFactor``s (and the two end priors), each tagged
    ``start``, ``goal``, ``prior`` (the GP prior), ``obstacle`` (a support's or an
    interpolated point's hinge) or ``curvature``: the reference solver's graph, and the one
    an incremental solver (iSAM2) swaps the obstacle factors of when the map changes."""
    s, n = problem.s, problem.n
    unit4, unit1 = _unit(4), _unit(1)
    factors: list[tuple[str, gtsam.NonlinearFactor]] = []

    def prior_factor(this: gtsam.CustomFactor, values: gtsam.Values, H):
        k1, k2 = this.keys()
        xi, xj = values.atVector(k1), values.atVector(k2)
        if H is not None:
            H[0] = problem.prior_a1
            H[1] = problem.prior_a2
        return problem.L @ (xj - problem.phi @ xi)

    def point_factor(lam: np.ndarray, psi: np.ndarray, eps: float, sig: float):
        def error(this: gtsam.CustomFactor, values: gtsam.Values, H):
            keys = this.keys()
            xi = values.atVector(keys[0])
            if len(keys) == 1:
                p = xi[:2]
            else:
                xj = values.atVector(keys[1])
                p = lam @ xi + psi @ xj
            r, g = problem.hinge(p[None, :], eps, sig)
            if H is not None:
                if len(keys) == 1:
                    H[0] = np.concatenate([g[0], [0.0, 0.0]])[None, :]
                else:
                    H[0] = (g[0] @ lam)[None, :]
                    H[1] = (g[0] @ psi)[None, :]
            return r

        return error

    def curvature_factor(this: gtsam.CustomFactor, values: gtsam.Values, H):
        k1, k2 = this.keys()
        r, ji, jj = problem.curvature(values.atVector(k1)[None, :], values.atVector(k2)[None, :],
                                      problem.curv_w[k1 : k1 + 1, None])
        if H is not None:
            H[0] = ji[0]
            H[1] = jj[0]
        return r[0]

    fix = gtsam.noiseModel.Isotropic.Sigma(4, s.fix_sigma)
    factors.append(("start", gtsam.PriorFactorVector(0, problem.start, fix)))
    factors.append(("goal", gtsam.PriorFactorVector(n - 1, problem.goal, fix)))
    support = np.zeros((2, 4))
    support[:, :2] = np.eye(2)
    for i in range(n):
        eps_i, sig_i = float(problem.eps_sup[i]), float(problem.sig_sup[i])
        factors.append(("obstacle", gtsam.CustomFactor(
            unit1, [i], point_factor(support, support, eps_i, sig_i))))
        if i < n - 1:
            factors.append(("prior", gtsam.CustomFactor(unit4, [i, i + 1], prior_factor)))
            eps_ij = min(eps_i, float(problem.eps_sup[i + 1]))
            sig_ij = min(sig_i, float(problem.sig_sup[i + 1]))
            for lam, psi in zip(problem.lam, problem.psi):
                factor = point_factor(lam, psi, eps_ij, sig_ij)
                factors.append(("obstacle", gtsam.CustomFactor(unit1, [i, i + 1], factor)))
            if problem.curved:
                rows = _unit(s.check_inter + 1)
                factors.append(("curvature", gtsam.CustomFactor(rows, [i, i + 1],
                                                                  curvature_factor)))
    return factors


def _optimise_gtsam_lm(problem: _Problem, x0: np.ndarray, stop_at: float | None):
    """gtsam's LevenbergMarquardtOptimizer on CustomFactors (reference, slower)."""
    s, n = problem.s, problem.n
    graph = gtsam.NonlinearFactorGraph()
    for _, factor in _gtsam_factors(problem):
        graph.add(factor)
    values = gtsam.Values()
    for i in range(n):
        values.insert(i, x0[i])
    params = gtsam.LevenbergMarquardtParams()
    params.setMaxIterations(s.max_iterations)
    params.setRelativeErrorTol(s.relative_tol)
    params.setAbsoluteErrorTol(s.absolute_tol)
    params.setlambdaInitial(s.lambda_initial)
    params.setlambdaFactor(s.lambda_factor)
    params.setlambdaUpperBound(s.lambda_upper)
    optimiser = gtsam.LevenbergMarquardtOptimizer(graph, values, params)
    iterates = [x0[:, :2].copy()]
    errors = [problem.cost(x0)]
    timed_out = False
    for _ in range(s.max_iterations):
        if stop_at is not None and time.perf_counter() >= stop_at:
            timed_out = True
            break
        before = optimiser.error()
        optimiser.iterate()
        after = optimiser.error()
        result = optimiser.values()
        x = np.stack([result.atVector(i) for i in range(n)])
        if after < before:
            iterates.append(x[:, :2].copy())
            errors.append(problem.cost(x))
        if before - after <= s.absolute_tol or before - after <= s.relative_tol * before:
            break
    result = optimiser.values()
    x = np.stack([result.atVector(i) for i in range(n)])
    return x, iterates, errors, optimiser.iterations(), timed_out


# ----------------------------------------------------------------------------- front door
_COUNT = threading.local()


def runs() -> int:
    """How many ``optimise`` runs (LM runs) this thread has started: a plan reports the
    difference across it."""
    return getattr(_COUNT, "n", 0)


def optimise(
    sdf: SignedDistanceField,
    initial: np.ndarray,
    settings: GPMP2Settings = GPMP2Settings(),
    *,
    anchors: np.ndarray | None = None,
    epsilons: np.ndarray | None = None,
    sigmas: np.ndarray | None = None,
    curvature_weights: np.ndarray | None = None,
    stop_at: float | None = None,
) -> GPMP2Result:
    """Optimise the trajectory from initial support states ``(N, 4)`` (N >= 2).

    The first and last initial states are the start and goal the priors hold fixed.
    ``anchors`` ``(N,)``: optional weights (1/sigma, 1/m) of priors holding support positions
    at their initial values (0 = free); used to keep a verified path through narrow doors.
    ``epsilons`` ``(N,)``: optional hinge safety distance per support state (interpolated
    checks use the smaller of their interval's two); default ``settings.epsilon`` everywhere.
    ``sigmas`` ``(N,)``: likewise, the obstacle sigma per support state.
    ``curvature_weights`` ``(N-1,)``: per interval, a factor on the curvature factors'
    weight (``1 / curvature_sigma``); 0 lets that interval turn freely.
    ``stop_at``: a ``time.perf_counter()`` time after which no further iteration starts
    (the plan's time limit); the result is the last iterate, with ``timed_out``.
    """
    settings.validate()
    _COUNT.n = runs() + 1
    x0 = np.asarray(initial, dtype=float)
    if x0.ndim != 2 or x0.shape[1] != 4 or len(x0) < 2:
        raise ValueError("initial states must be an (N, 4) array with N >= 2")
    if not np.all(np.isfinite(x0)):
        raise ValueError("initial states must be finite")
    x0 = with_heading(x0, settings.start_heading)
    t0 = time.perf_counter()
    if anchors is not None:
        anchors = np.asarray(anchors, dtype=float)
        if anchors.shape != (len(x0),) or np.any(anchors < 0) or not np.all(np.isfinite(anchors)):
            raise ValueError("anchors must be (N,) finite weights >= 0")
        if settings.solver == "gtsam-lm" and np.any(anchors > 0):
            raise ValueError("anchors are only supported by the linear-graph solver")
    if epsilons is not None:
        epsilons = np.asarray(epsilons, dtype=float)
        if epsilons.shape != (len(x0),) or not np.all(np.isfinite(epsilons)):
            raise ValueError("epsilons must be (N,) finite distances")
    if sigmas is not None:
        sigmas = np.asarray(sigmas, dtype=float)
        if sigmas.shape != (len(x0),) or not np.all(np.isfinite(sigmas)) or np.any(sigmas <= 0):
            raise ValueError("sigmas must be (N,) positive numbers")
    if curvature_weights is not None:
        curvature_weights = np.asarray(curvature_weights, dtype=float)
        if curvature_weights.shape != (len(x0) - 1,) or np.any(curvature_weights < 0) \
                or not np.all(np.isfinite(curvature_weights)):
            raise ValueError("curvature_weights must be (N-1,) finite weights >= 0")
    problem = _Problem(sdf, x0[0].copy(), x0[-1].copy(), len(x0), settings, anchors,
                       x0[:, :2].copy(), epsilons, sigmas, curvature_weights)
    run = _optimise_gtsam_lm if settings.solver == "gtsam-lm" else _optimise_linear_graph
    x, iterates, errors, iterations, timed_out = run(problem, x0, stop_at)
    elapsed = (time.perf_counter() - t0) * 1e3
    return GPMP2Result(
        states=x,
        dt=problem.dt,
        iterates=iterates,
        errors=errors,
        iterations=iterations,
        time_ms=elapsed,
        timed_out=timed_out,
    )


def factor_graph(sdf: SignedDistanceField, states: np.ndarray,
                 settings: GPMP2Settings = GPMP2Settings()
                 ) -> list[tuple[str, gtsam.NonlinearFactor]]:
    """``optimise``'s graph for support states ``(N, 4)`` (the first and last the start
    and goal it holds), as tagged gtsam factors: ``start``, ``goal``, ``prior`` (the GP
    prior), ``obstacle`` (a support's or an interpolated point's hinge on ``sdf``) and
    ``curvature``. For gtsam's own solvers: the reference LM, and iSAM2, which a re-plan
    would hand new ``obstacle`` factors when the map changes (``bench/bench_isam2.py``)."""
    settings.validate()
    x0 = with_heading(np.asarray(states, dtype=float), settings.start_heading)
    problem = _Problem(sdf, x0[0].copy(), x0[-1].copy(), len(x0), settings, None,
                       x0[:, :2].copy())
    return _gtsam_factors(problem)


def with_heading(states: np.ndarray, heading: float | None) -> np.ndarray:
    """``states`` with the start velocity turned to ``heading`` (rad), at the trajectory's
    mean speed: the start prior then holds the robot's heading, and the GP prior bends the
    path out of it as gently as its acceleration cost allows. ``None``: unchanged."""
    if heading is None:
        return states
    out = states.copy()
    speed = float(np.mean(np.hypot(states[:, 2], states[:, 3])))
    out[0, 2:] = speed * np.cos(heading), speed * np.sin(heading)
    return out


def cost(sdf: SignedDistanceField, states: np.ndarray, settings: GPMP2Settings) -> float:
    """Total cost of a trajectory under the graph anchored at its own end states."""
    x = np.asarray(states, dtype=float)
    return _Problem(sdf, x[0], x[-1], len(x), settings).cost(x)
