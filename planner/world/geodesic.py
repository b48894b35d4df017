"""Shortest grid paths for a robot radius: fast marching on the inflated free space.

Used twice: as GPMP2's geodesic initialisation (a path pulled taut, in the right corridor
from the start) and as the benchmark's reference optimum (the geodesic length on a fine grid).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import skfmm

from planner.core.cache import MB, byte_cached
from planner.world.collision import ClearanceChecker
from planner.world.maze import Maze
from planner.world.sdf import _Keyed

MASK_CACHE_BYTES = 128 * MB  # traversable masks kept per process (each cache)


class GeodesicError(RuntimeError):
    """No grid path connects start and goal for this radius."""


@byte_cached(MASK_CACHE_BYTES)
def _traversable(keyed: _Keyed, radius: float, refine: int) -> np.ndarray:
    """``[iy, ix]`` mask of (sub)cell centres whose exact clearance is at least ``radius``."""
    maze = keyed.maze
    checker = ClearanceChecker(maze, radius)
    h, w = maze.height * refine, maze.width * refine
    cell = maze.resolution / refine
    xs = (np.arange(w) + 0.5) * cell
    ys = (np.arange(h) + 0.5) * cell
    gx, gy = np.meshgrid(xs, ys)
    free = checker.points_free(np.stack([gx.ravel(), gy.ravel()], axis=1)).reshape(h, w)
    free.setflags(write=False)
    return free


def traversable(maze: Maze, radius: float, refine: int = 1) -> np.ndarray:
    """Cached ``[iy, ix]`` bool mask of centres the robot may occupy (``refine``x finer grid)."""
    return _traversable(_Keyed(maze), float(radius), int(refine))


@byte_cached(MASK_CACHE_BYTES)
def _coarse_traversable(keyed: _Keyed, radius: float, factor: int) -> np.ndarray:
    """Cached ``_pool_min`` of the traversable mask: per maze, like the mask itself."""
    mask = _pool_min(_traversable(keyed, radius, 1), factor)
    mask.setflags(write=False)
    return mask


def _pool_min(mask: np.ndarray, factor: int) -> np.ndarray:
    """A coarse mask true where all ``factor x factor`` fine cells are true."""
    if factor == 1:
        return mask
    h, w = mask.shape
    hc, wc = -(-h // factor), -(-w // factor)
    padded = np.zeros((hc * factor, wc * factor), dtype=bool)
    padded[:h, :w] = mask
    return padded.reshape(hc, factor, wc, factor).all(axis=(1, 3))


def march(mask: np.ndarray, cell: float, target: tuple[int, int], reach: float = np.inf,
          order: int = 1) -> np.ndarray:
    """Fast-marching distance ``[iy, ix]`` (m) from ``target`` through ``mask`` out to
    ``reach`` (m; ``inf``: everywhere reachable); ``inf`` beyond it and in closed cells.
    ``order`` 2 marches more accurately along diagonals (skfmm's second order)."""
    phi = np.ones(mask.shape)
    phi[target] = -1.0
    closed = ~mask
    closed[target] = False
    narrow = 0.0 if not np.isfinite(reach) else float(reach)
    try:
        dist = skfmm.distance(np.ma.MaskedArray(phi, closed), dx=cell, order=order,
                              narrow=narrow)
    except ValueError:  # the target is walled in: no zero contour to march from
        out = np.full(mask.shape, np.inf)
        out[target] = 0.0
        return out
    out = np.ma.filled(dist.astype(float, copy=False), np.inf)
    if narrow:
        out[np.abs(out) >= narrow] = np.inf  # skfmm marks points beyond the band with it
    out[target] = 0.0
    return out


def distance_to(mask: np.ndarray, cell: float, target: tuple[int, int],
                order: int = 1) -> np.ndarray:
    """``march`` without a band: the distance everywhere reachable."""
    return march(mask, cell, target, np.inf, order)


_NEIGHBOURS = [(-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)]


def descend(dist: np.ndarray, source: tuple[int, int]) -> list[tuple[int, int]]:
    """Steepest descent over 8-neighbours from ``source`` to the field's zero.

    A diagonal step is taken only when both cells beside it are open (finite), so the path
    never cuts a wall corner.
    """
    h, w = dist.shape
    cells = [source]
    cur = source
    limit = h * w
    for _ in range(limit):
        if dist[cur] == 0.0:
            return cells
        best, best_val = None, dist[cur]
        for dy, dx in _NEIGHBOURS:
            y, x = cur[0] + dy, cur[1] + dx
            if not (0 <= y < h and 0 <= x < w) or dist[y, x] >= best_val:
                continue
            if dy and dx and not (
                np.isfinite(dist[cur[0] + dy, cur[1]]) and np.isfinite(dist[cur[0], cur[1] + dx])
            ):
                continue
            best, best_val = (y, x), dist[y, x]
        if best is None:
            raise GeodesicError("fast-marching descent stalled")
        cur = best
        cells.append(cur)
    raise GeodesicError("fast-marching descent did not reach the goal")


def bounding_box(mask: np.ndarray) -> tuple[int, int, int, int] | None:
    """``(r0, r1, c0, c1)``: the rows ``r0:r1`` and columns ``c0:c1`` holding every true cell
    of ``mask`` (``None`` if it has none)."""
    rows, cols = np.flatnonzero(mask.any(axis=1)), np.flatnonzero(mask.any(axis=0))
    if not len(rows):
        return None
    return int(rows[0]), int(rows[-1]) + 1, int(cols[0]), int(cols[-1]) + 1


def descent_steps(dist: np.ndarray) -> np.ndarray:
    """For every cell, the flat index of the cell ``descend`` steps to from it (``-1``: none,
    at the field's zero or where it stalls): the same rule, for all cells at once, so a
    field that many starts descend (a cached goal field) pays for it once. Only the box of
    the field's finite cells is worked (a corridor's field is finite in the corridor)."""
    box = bounding_box(np.isfinite(dist))
    if box is not None and box != (0, dist.shape[0], 0, dist.shape[1]):
        r0, r1, c0, c1 = box
        inner = descent_steps(dist[r0:r1, c0:c1])
        iy, ix = np.divmod(inner, c1 - c0)
        out = np.full(dist.shape, -1, dtype=np.intp)
        out[r0:r1, c0:c1] = np.where(inner >= 0, (iy + r0) * dist.shape[1] + ix + c0, -1)
        return out
    h, w = dist.shape
    pad = np.pad(dist, 1, constant_values=np.inf)
    best = dist.copy()
    step = np.full(dist.shape, -1, dtype=np.intp)
    iy, ix = np.mgrid[0:h, 0:w]
    for dy, dx in _NEIGHBOURS:
        cand = pad[1 + dy : 1 + dy + h, 1 + dx : 1 + dx + w]
        ok = cand < best
        if dy and dx:
            ok &= (np.isfinite(pad[1 + dy : 1 + dy + h, 1 : 1 + w])
                   & np.isfinite(pad[1 : 1 + h, 1 + dx : 1 + dx + w]))
        best = np.where(ok, cand, best)
        step = np.where(ok, (iy + dy) * w + (ix + dx), step)
    step[dist == 0.0] = -1
    return step


def follow_steps(steps: np.ndarray, dist: np.ndarray,
                 source: tuple[int, int]) -> list[tuple[int, int]]:
    """``descend`` from ``source`` along precomputed ``descent_steps``."""
    h, w = dist.shape
    flat = dist.ravel()
    nxt = steps.ravel()
    cur = source[0] * w + source[1]
    cells = [source]
    for _ in range(h * w):
        if flat[cur] == 0.0:
            return cells
        cur = int(nxt[cur])
        if cur < 0:
            raise GeodesicError("fast-marching descent stalled")
        cells.append(divmod(cur, w))
    raise GeodesicError("fast-marching descent did not reach the goal")


@dataclass(frozen=True)
class Avoid:
    """Places a route must keep away from: disks of ``radius`` (m) round ``points`` ``(K, 2)``.

    A detour round closes the places where the previous path turned too sharply, so the fast
    march finds another way round (``pipeline``'s detour rounds).
    """

    points: np.ndarray
    radius: float

    def cells(self, shape: tuple[int, int], cell: float) -> np.ndarray:
        """``[iy, ix]`` mask of grid cells (side ``cell``) that touch any of the disks."""
        h, w = shape
        out = np.zeros(shape, dtype=bool)
        reach = self.radius + cell / np.sqrt(2.0)  # centre distance at which a cell can touch
        span = int(np.ceil(reach / cell))
        for x, y in np.asarray(self.points, dtype=float).reshape(-1, 2):
            cx, cy = int(x // cell), int(y // cell)
            ys = np.arange(max(cy - span, 0), min(cy + span + 1, h))
            xs = np.arange(max(cx - span, 0), min(cx + span + 1, w))
            if not len(ys) or not len(xs):
                continue
            gx, gy = np.meshgrid((xs + 0.5) * cell, (ys + 0.5) * cell)
            near = np.hypot(gx - x, gy - y) <= reach
            out[ys[0] : ys[-1] + 1, xs[0] : xs[-1] + 1] |= near
        return out

    def segment_clear(self, a, b) -> bool:
        """The segment ``a``-``b`` stays farther than ``radius`` from every point."""
        pts = np.asarray(self.points, dtype=float).reshape(-1, 2)
        if not len(pts):
            return True
        a = np.asarray(a, dtype=float)
        d = np.asarray(b, dtype=float) - a
        t = np.clip((pts - a) @ d / max(float(d @ d), 1e-18), 0.0, 1.0)
        gap = pts - (a[None, :] + t[:, None] * d[None, :])
        return bool(np.all(np.hypot(gap[:, 0], gap[:, 1]) > self.radius))


class Avoiding:
    """A visibility check (``segment_free``) that also keeps out of an ``Avoid``'s disks."""

    def __init__(self, visibility, avoid: Avoid) -> None:
        self.visibility = visibility
        self.avoid = avoid

    def segment_free(self, a, b) -> bool:
        return self.avoid.segment_clear(a, b) and self.visibility.segment_free(a, b)


def grid_path(
    maze: Maze,
    start: np.ndarray,
    goal: np.ndarray,
    radius: float,
    *,
    max_cells: int = 70_000,
    step: float | None = None,
    avoid: Avoid | None = None,
) -> np.ndarray:
    """A shortest grid path ``(K, 2)`` world points from start to goal for ``radius``.

    Marches on a grid coarsened to at most ``max_cells`` cells first (conservative: a coarse
    cell is open only if all its cells are), and on the full grid if that finds no path.
    Cells touching ``avoid``'s disks are closed. Start and goal cells are always unmasked.
    A coarse path that fails the clearance check (a coarse cell centre sits on a corner of
    the fine grid) falls back to the full grid; ``step`` is that check's sampling (default:
    the checker's fine step).
    """
    checker = ClearanceChecker(maze, radius, step=step)
    keyed = _Keyed(maze)
    total = maze.width * maze.height
    factors = [1]
    coarse = int(np.ceil(np.sqrt(total / max_cells)))
    if coarse > 1:
        factors.insert(0, coarse)
    for factor in factors:
        mask = _coarse_traversable(keyed, float(radius), factor).copy()
        cell = maze.resolution * factor
        if avoid is not None:
            mask &= ~avoid.cells(mask.shape, cell)
        s = (int(start[1] // cell), int(start[0] // cell))
        g = (int(goal[1] // cell), int(goal[0] // cell))
        hc, wc = mask.shape
        if not (0 <= s[0] < hc and 0 <= s[1] < wc and 0 <= g[0] < hc and 0 <= g[1] < wc):
            raise GeodesicError("start or goal outside the map")
        mask[s] = True
        mask[g] = True
        dist = distance_to(mask, cell, g)
        if not np.isfinite(dist[s]):
            continue
        try:
            cells = descend(dist, s)
        except GeodesicError:
            continue
        if len(cells) == 1:  # start and goal share a cell
            return np.array([start, goal], dtype=float)
        idx = np.asarray(cells, dtype=float)
        pts = np.stack([(idx[:, 1] + 0.5) * cell, (idx[:, 0] + 0.5) * cell], axis=1)
        pts[0] = start
        pts[-1] = goal
        if factor == 1 or checker.path_free(pts):
            return pts
    raise GeodesicError(f"no path between start and goal for a robot radius of {radius:g} m")


class LatticeVisibility:
    """A fast, conservative ``segment_free`` from a checker's exact lattice clearance: a
    segment is visible when samples ``step`` apart have lattice lower bounds of at least
    ``clearance - step / 2``, so the whole segment keeps ``bound = clearance - step``. For
    the initial route's taut pull at GPMP2's safety distance; the caller checks the result
    exactly at the robot radius."""

    def __init__(self, checker: ClearanceChecker, clearance: float, step: float) -> None:
        tables = checker._tables
        if tables.lattice is None:
            raise ValueError("the checker has no lattice (a World's checkers have)")
        self.lattice = tables.lattice
        self.ensure = tables.ensure  # tiled tables: the tiles a segment reads, first
        self.off = 2 * tables.lattice_pad
        self.h = 0.5 * checker.res
        self.step = float(step)
        self.need = float(clearance) - 0.5 * self.step
        self.bound = float(clearance) - self.step
        self.w, self.hgt = checker.maze.extent

    def segment_free(self, a, b) -> bool:
        ax, ay, bx, by = float(a[0]), float(a[1]), float(b[0]), float(b[1])
        # the map is convex: a segment between points in it stays in it
        if not (0 <= ax <= self.w and 0 <= bx <= self.w and 0 <= ay <= self.hgt
                and 0 <= by <= self.hgt):
            return False
        n = int(((bx - ax) ** 2 + (by - ay) ** 2) ** 0.5 / self.step) + 1
        t = np.arange(n + 1) * (1.0 / n)
        x = (ax + (bx - ax) * t) / self.h
        y = (ay + (by - ay) * t) / self.h
        i = np.rint(x)
        j = np.rint(y)
        if self.ensure is not None:  # samples 4 cells apart, and the cells round them
            pick = np.r_[0 : n + 1 : max(int(8.0 * self.h / self.step), 1), n]
            self.ensure((j[pick] // 2).astype(np.intp), (i[pick] // 2).astype(np.intp), 3)
        d = self.lattice[j.astype(np.intp) + self.off, i.astype(np.intp) + self.off]
        gap = np.hypot(x - i, y - j) * self.h
        return bool((d - gap).min() >= self.need)


def pull_taut(path: np.ndarray, checker: ClearanceChecker) -> np.ndarray:
    """Shortcut a free polyline: from each anchor jump to the farthest visible vertex.

    Visibility is the checker's ``segment_free`` (a ``ClearanceChecker`` or a
    ``LatticeVisibility``); a neighbour is always accepted, so the result
    is never less free than the input. The search doubles then bisects (few segment checks).
    """
    path = np.asarray(path, dtype=float)
    out = [path[0]]
    i, n = 0, len(path)
    while i < n - 1:
        step = 1
        good = i + 1
        while i + step < n and checker.segment_free(path[i], path[i + step]):
            good = i + step
            step *= 2
        lo, hi = good, min(i + step, n - 1)
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if checker.segment_free(path[i], path[mid]):
                lo = mid
            else:
                hi = mid
        if hi != lo and hi > good and checker.segment_free(path[i], path[hi]):
            lo = hi
        i = max(lo, good)
        out.append(path[i])
    return np.asarray(out)


def geodesic_length(
    maze: Maze, start: np.ndarray, goal: np.ndarray, radius: float, *, refine: int = 3
) -> float:
    """Reference optimum: fast-marching geodesic distance (metres) on a ``refine``x grid.

    ``refine`` is odd so a sub-cell centre lies on every cell centre line: a one-cell door
    stays open for any radius below half a cell.

    First-order fast marching overestimates slightly along diagonals; on a refined grid the
    error is a fraction of a percent, which is what the benchmark ratios need.
    """
    mask = traversable(maze, radius, refine).copy()
    cell = maze.resolution / refine
    s = (int(start[1] // cell), int(start[0] // cell))
    g = (int(goal[1] // cell), int(goal[0] // cell))
    mask[s] = True
    mask[g] = True
    phi = np.ones(mask.shape)
    phi[g] = -1.0
    blocked = ~mask
    try:
        dist = skfmm.distance(np.ma.MaskedArray(phi, blocked), dx=cell, order=2)
    except ValueError:
        raise GeodesicError("no path for the reference optimum: the goal is walled in") from None
    value = dist[s]
    if np.ma.is_masked(value) or not np.isfinite(value):
        raise GeodesicError("no path for the reference optimum")
    # the zero level set lies half a cell from the goal centre
    return float(value) + 0.5 * cell
