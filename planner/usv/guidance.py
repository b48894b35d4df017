"""Line-of-sight (LOS) guidance along a polyline path.

The boat's position is projected on the path, searching only forward from the active segment
within an arc-length window (so the progress never jumps back, nor across a wall to a far part
of the path). The desired heading points at the path point ``lookahead`` metres of arc length
ahead of the progress: on a straight segment this is the classical lookahead LOS law
``psi_d = alpha - atan(e / lookahead)``, and it rounds corners smoothly on dense paths. Near the
end the aim point runs on along the extended last leg, so the boat arrives on the line instead
of orbiting the goal; once past the goal it turns back to it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

STRAIGHT_COS = math.cos(math.radians(10.0))


@dataclass(frozen=True, eq=False)
class PolylinePath:
    """A polyline ``points`` ``(N, 2)`` (m) without repeated vertices, with its arc lengths."""

    points: np.ndarray
    cumulative: np.ndarray = field(init=False)  # (N,) arc length at each vertex, m
    directions: np.ndarray = field(init=False)  # (N-1, 2) unit segment directions
    lengths: np.ndarray = field(init=False)  # (N-1,) segment lengths, m
    _fast: tuple = field(init=False, repr=False)  # plain-float copies for the hot loop

    def __post_init__(self) -> None:
        p = np.asarray(self.points, dtype=float)
        if p.ndim != 2 or p.shape[1] != 2 or len(p) < 2:
            raise ValueError(f"path must be (N >= 2, 2), got shape {p.shape}")
        if not np.isfinite(p).all():
            raise ValueError("path has non-finite points")
        keep = np.ones(len(p), dtype=bool)
        keep[1:] = np.hypot(*np.diff(p, axis=0).T) > 1e-9
        p = p[keep]
        if len(p) < 2:
            raise ValueError("path has fewer than two distinct points")
        d = np.diff(p, axis=0)
        lengths = np.hypot(d[:, 0], d[:, 1])
        cum = np.concatenate([[0.0], np.cumsum(lengths)])
        for name, value in (
            ("points", p),
            ("cumulative", cum),
            ("directions", d / lengths[:, None]),
            ("lengths", lengths),
        ):
            value.setflags(write=False)
            object.__setattr__(self, name, value)
        fast = (
            p[:, 0].tolist(),
            p[:, 1].tolist(),
            self.directions[:, 0].tolist(),
            self.directions[:, 1].tolist(),
            lengths.tolist(),
            cum.tolist(),
        )
        object.__setattr__(self, "_fast", fast)

    @property
    def length(self) -> float:
        """Total arc length, m."""
        return float(self.cumulative[-1])

    @property
    def segments(self) -> int:
        return len(self.lengths)

    def point_at(self, s: np.ndarray | float) -> np.ndarray:
        """Points ``(..., 2)`` at arc lengths ``s`` (m), clipped to the path."""
        s = np.clip(np.asarray(s, dtype=float), 0.0, self.length)
        k = np.clip(np.searchsorted(self.cumulative, s, side="right") - 1, 0, self.segments - 1)
        t = s - self.cumulative[k]
        return self.points[k] + t[..., None] * self.directions[k]

    def heading_at(self, s: np.ndarray | float) -> np.ndarray:
        """Path direction (rad) at arc lengths ``s``; at a vertex, the outgoing segment's."""
        s = np.clip(np.asarray(s, dtype=float), 0.0, self.length)
        k = np.clip(np.searchsorted(self.cumulative, s, side="right") - 1, 0, self.segments - 1)
        return np.arctan2(self.directions[k, 1], self.directions[k, 0])


@dataclass(frozen=True)
class LOSState:
    """Guidance memory: active segment index, progress (arc length, m, non-decreasing) and the
    integral-LOS state, a world-frame vector (m s) whose component normal to the active segment
    is the classical ILOS integral (so it carries over sensibly when the path turns)."""

    segment: int = 0
    progress: float = 0.0
    integral: tuple[float, float] = (0.0, 0.0)


@dataclass(frozen=True)
class LOSOutput:
    """One guidance step: desired heading (rad), signed cross-track error (m, + = left of the
    path), distance to the final point (m), and the updated state."""

    heading: float
    cross_track: float
    distance_to_goal: float
    state: LOSState


def _los(
    fast: tuple,
    k: int,
    progress: float,
    ix: float,
    iy: float,
    x: float,
    y: float,
    lookahead: float,
    window: float,
    sigma: float,
    dt: float,
    off_now: float = 0.0,
    off_aim: float = 0.0,
) -> tuple[float, float, int, float, float, float]:
    """Float core of :func:`los_step`: ``(psi_d, cross_track, segment, progress, ix, iy,
    turn_cos)``, ``turn_cos`` the cosine of the turn between the active segment and the aim
    point's segment. ``off_now`` / ``off_aim`` (m, + = left) shift the line sailed sideways at
    the boat and at the aim point; the cross-track error returned is still to the path."""
    px, py, dx, dy, ln, cum = fast
    last = len(ln) - 1
    horizon = progress + window
    best_j, best_d2, best_a, best_e, best_raw = k, math.inf, 0.0, 0.0, 0.0
    j = k
    while True:
        rx = x - px[j]
        ry = y - py[j]
        a = rx * dx[j] + ry * dy[j]
        e = dx[j] * ry - dy[j] * rx
        ac = 0.0 if a < 0.0 else (ln[j] if a > ln[j] else a)
        d2 = e * e + (a - ac) * (a - ac)
        if d2 <= best_d2:
            best_j, best_d2, best_a, best_e, best_raw = j, d2, ac, e, a
        j += 1
        if j > last or cum[j] > horizon:
            break
    k = best_j
    s = cum[k] + best_a
    if s > progress:
        progress = s
    cross = math.sqrt(best_d2)
    if best_e < 0.0:
        cross = -cross
    target = progress + lookahead
    j = k
    while j < last and cum[j + 1] < target:
        j += 1
    if k == last and best_raw > ln[last]:
        tx, ty = px[last + 1], py[last + 1]  # past the end: turn back to the goal
    else:
        t = target - cum[j]  # <= ln[j] except on the last leg, which runs on past the goal
        tx = px[j] + t * dx[j] - off_aim * dy[j]
        ty = py[j] + t * dy[j] + off_aim * dx[j]
    if (tx - x) ** 2 + (ty - y) ** 2 > 1e-18:
        heading = math.atan2(ty - y, tx - x)
    else:
        heading = math.atan2(dy[last], dx[last])
    turn = dx[k] * dx[j] + dy[k] * dy[j]
    if sigma > 0.0:
        nx, ny = -dy[k], dx[k]  # left normal of the active segment
        e = cross - off_now
        z = e + sigma * (ix * nx + iy * ny)
        heading += math.atan(e / lookahead) - math.atan(z / lookahead)
        if turn > STRAIGHT_COS:  # integrate on straight stretches only: no wind-up in corners
            g = dt * lookahead * e / (lookahead * lookahead + z * z)
            ix += g * nx
            iy += g * ny
            norm = math.sqrt(ix * ix + iy * iy) * sigma
            if norm > lookahead:
                ix *= lookahead / norm
                iy *= lookahead / norm
    return heading, cross, k, progress, ix, iy, turn


def los_step(
    path: PolylinePath,
    state: LOSState,
    position: tuple[float, float],
    lookahead: float,
    window: float | None = None,
    integral_gain: float = 0.0,
    dt: float = 0.0,
) -> LOSOutput:
    """Guidance for the boat at ``position`` (m).

    ``lookahead`` (m) is the arc length between the projection and the aim point; ``window``
    (m, default ``2 * lookahead``) bounds how far ahead along the path the projection may jump.
    ``integral_gain`` > 0 adds integral LOS (Borhaug et al.) so a steady current or wind leaves
    no cross-track offset: ``psi_d += atan(e / D) - atan((e + g y) / D)`` with
    ``dy/dt = D e / (D^2 + (e + g y)^2)`` integrated over ``dt`` (s), ``|g y| <= D`` (``y`` the
    integral's component normal to the active segment), and
    frozen while the path turns by more than 10 degrees within the lookahead.
    """
    if not lookahead > 0:
        raise ValueError(f"lookahead must be > 0, got {lookahead!r}")
    window = 2.0 * lookahead if window is None else float(window)
    x, y = float(position[0]), float(position[1])
    ix, iy = state.integral
    heading, cross, k, progress, ix, iy, _ = _los(
        path._fast,
        state.segment,
        state.progress,
        float(ix),
        float(iy),
        x,
        y,
        float(lookahead),
        window,
        float(integral_gain),
        float(dt),
    )
    end = path.points[-1]
    return LOSOutput(
        heading, cross, math.hypot(end[0] - x, end[1] - y), LOSState(k, progress, (ix, iy))
    )


def cross_track_error(path: PolylinePath, points: np.ndarray) -> np.ndarray:
    """Unsigned distance (m) from each point ``(N, 2)`` to the nearest point of the whole path."""
    p = np.atleast_2d(np.asarray(points, dtype=float))
    rel = p[:, None, :] - path.points[None, :-1, :]
    a = np.clip(np.einsum("nkd,kd->nk", rel, path.directions), 0.0, path.lengths)
    foot = path.points[None, :-1, :] + a[..., None] * path.directions[None]
    return np.sqrt(((p[:, None, :] - foot) ** 2).sum(-1)).min(axis=1)


def nearest_ahead(path: PolylinePath, point: tuple[float, float], reach: float
                  ) -> tuple[int, float, float]:
    """Where a boat at ``point`` (m) joins ``path``: the nearest point of its first ``reach``
    m (the stretch the boat can have sailed past since the path began where it was, so the
    join never jumps to a far part of the path that happens to lie close by). Returns
    ``(segment, arc length s, distance)`` (m)."""
    p = np.asarray(point, dtype=float)
    last = int(np.searchsorted(path.cumulative, max(float(reach), 0.0), side="right"))
    k = np.arange(min(max(last, 1), path.segments))
    rel = p - path.points[k]
    a = np.clip(np.einsum("kd,kd->k", rel, path.directions[k]), 0.0, path.lengths[k])
    d = np.hypot(*(rel - a[:, None] * path.directions[k]).T)
    j = int(np.argmin(d))
    return int(k[j]), float(path.cumulative[k[j]] + a[j]), float(d[j])
