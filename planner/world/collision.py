"""The independent collision checker: exact clearance from walls, sampled finely.

A point is free when its Euclidean distance to every wall cell (a square) and to the outside
of the map is at least the robot radius. This is exact geometry on the grid, independent of
the interpolated SDF that GPMP2 optimises against. The same model serves the RRT validity
checks and the final verification, so the planner never trusts a looser check than it reports.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cached_property, partial

import numpy as np
from scipy import ndimage
from scipy.spatial import cKDTree

from planner.core.cache import MB, byte_cached
from planner.world import budget
from planner.world.maze import Maze
from planner.world.sdf import _Keyed

SQRT2 = float(np.sqrt(2.0))
FLOAT32_TOL = 1e-6  # relative: bounds from a float32 distance transform keep this much slack
# wall squares (points x window cells) the exact clearance checks window by window before it
# builds the KD-tree instead (500 x 500 cells: the tree takes 3-5 ms, 100 000 squares about
# 3 ms), and how many it takes at a time (their arrays stay in the CPU's cache)
WINDOW_BUDGET = 100_000
WINDOW_CHUNK = 32_768
TABLES_CACHE_BYTES = 256 * MB  # the checkers' own tables, per process


class ClearanceChecker:
    """Exact clearance queries for one maze and robot radius.

    Cells far from any wall (centre-to-centre distance transform minus a cell diagonal already
    exceeds the window) are answered from a table; the rest exactly, against the wall squares
    in a window around the point.
    """

    def __init__(self, maze: Maze, robot_radius: float, *, step: float | None = None,
                 tables: Tables | None = None) -> None:
        if robot_radius < 0 or not np.isfinite(robot_radius):
            raise ValueError("robot_radius must be a finite number >= 0")
        budget.check_tables(maze.width, maze.height, maze.resolution, robot_radius)
        self.maze = maze
        self.radius = float(robot_radius)
        self.res = maze.resolution
        self.step = float(step) if step else self.res / 20.0
        self.k = int(np.ceil(self.radius / self.res)) + 1
        self.reach = self.k * self.res  # clearance is exact up to this distance
        if tables is not None and tables.k != self.k:
            raise ValueError(f"tables padded for k={tables.k}, the radius needs k={self.k}")
        # by default its own tables, from its own distance transform: the verifier owes
        # nothing to the World the planner optimises against
        self._tables = tables if tables is not None else _tables(_Keyed(maze), self.k)
        offs = np.arange(-self.k, self.k + 1)
        ox, oy = np.meshgrid(offs, offs, indexing="xy")
        self._ox = ox.ravel()
        self._oy = oy.ravel()

    def _ensure(self, p: np.ndarray, *, margin: int = 1) -> None:
        """Tiled tables: compute the tiles within ``margin`` cells of points ``(N, 2)``
        before their cells (and nearest lattice points) are read."""
        ensure = self._tables.ensure
        if ensure is None or not len(p):
            return
        ix = np.floor(p[:, 0] / self.res).astype(np.intp)
        iy = np.floor(p[:, 1] / self.res).astype(np.intp)
        ensure(iy, ix, margin)

    @property
    def _lower_rows(self) -> list:
        return self._tables.lower_rows

    @property
    def _upper_rows(self) -> list:
        return self._tables.upper_rows

    # ------------------------------------------------------------------ points
    def clearance(self, points: np.ndarray) -> np.ndarray:
        """Distance ``(N,)`` metres from each point to the nearest wall or the map outside.

        Exact up to ``self.reach``; beyond it a lower bound >= reach. Zero inside walls.
        """
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        self._ensure(p)
        far = self._tables.lower
        k = self.k
        ix = np.floor(p[:, 0] / self.res).astype(np.intp)
        iy = np.floor(p[:, 1] / self.res).astype(np.intp)
        w, h = self.maze.width, self.maze.height
        inside = (ix >= 0) & (ix < w) & (iy >= 0) & (iy < h)
        out = np.zeros(len(p))
        sel_in = np.flatnonzero(inside)
        if len(sel_in):
            lower = far[iy[sel_in] + k, ix[sel_in] + k]
            easy = lower >= self.reach
            out[sel_in[easy]] = lower[easy]
            hard = sel_in[~easy]
            if len(hard):
                out[hard] = self._exact(p[hard], ix[hard], iy[hard])
        return out

    def _exact(self, p: np.ndarray, ix: np.ndarray, iy: np.ndarray) -> np.ndarray:
        """Exact clearance (capped at ``reach``) of points in the map, from the wall squares.

        Only wall cells with an open side can be nearest to a point outside the walls; their
        centres sit in a KD-tree. The distance to a square lies within ``res/sqrt2`` below the
        distance to its centre, so the nearest ``K`` centres decide the answer unless the K-th
        is too close to rule out the rest: those few points get the full window. While the
        tree is unbuilt, up to ``WINDOW_BUDGET`` wall squares' worth of points get their
        windows at once instead (cheaper than building it).
        """
        k, res = self.k, self.res
        occ_pad = self._tables.occ
        out = np.zeros(len(p))
        inside_wall = occ_pad[iy + k, ix + k]
        sel = np.flatnonzero(~inside_wall)
        if not len(sel):
            return out
        if self._tables.windows_only or (not self._tables.has_tree
                                         and len(sel) * len(self._ox) <= WINDOW_BUDGET):
            # a few points and no tree yet: their windows cost less than building it
            out[sel] = self._window(p[sel], ix[sel], iy[sel])
            return out
        tree = self._tables.tree
        q = p[sel]
        n_near = 8
        half = res / SQRT2
        dist, idx = tree.query(q, k=n_near, distance_upper_bound=self.reach + 2 * half)
        centres = tree.data[np.minimum(idx, tree.n - 1)]  # (M, K, 2); inf rows masked below
        lo = centres - 0.5 * res
        dx = np.maximum(np.maximum(lo[..., 0] - q[:, None, 0], q[:, None, 0] - lo[..., 0] - res), 0)
        dy = np.maximum(np.maximum(lo[..., 1] - q[:, None, 1], q[:, None, 1] - lo[..., 1] - res), 0)
        d = np.where(np.isfinite(dist), np.hypot(dx, dy), np.inf).min(axis=1)
        best = np.minimum(d, self.reach)
        undecided = np.isfinite(dist[:, -1]) & (dist[:, -1] - half < best)
        if np.any(undecided):
            u = sel[undecided]
            best[undecided] = self._window(p[u], ix[u], iy[u])
        out[sel] = best
        return out

    def _window(self, p: np.ndarray, ix: np.ndarray, iy: np.ndarray) -> np.ndarray:
        """Exact clearance against every wall square in the ``(2k+1)^2`` window (fallback),
        in chunks of points whose windows fit the CPU's cache (one pass over them all slows
        down several times once its arrays outgrow it)."""
        occ_pad = self._tables.occ
        k, res = self.k, self.res
        out = np.empty(len(p))
        per = max(1, WINDOW_CHUNK // len(self._ox))
        for lo in range(0, len(p), per):
            q, jx, jy = p[lo : lo + per], ix[lo : lo + per], iy[lo : lo + per]
            cx = jx[:, None] + self._ox[None, :]
            cy = jy[:, None] + self._oy[None, :]
            wall = occ_pad[cy + k, cx + k]
            x0 = cx * res
            y0 = cy * res
            dx = np.maximum(np.maximum(x0 - q[:, :1], q[:, :1] - x0 - res), 0.0)
            dy = np.maximum(np.maximum(y0 - q[:, 1:], q[:, 1:] - y0 - res), 0.0)
            d = np.where(wall, np.hypot(dx, dy), np.inf)
            out[lo : lo + per] = np.minimum(d.min(axis=1), self.reach)
        return out

    def points_free(self, points: np.ndarray) -> np.ndarray:
        """Whether each point ``(N, 2)`` keeps the robot radius from every wall.

        Points in cells whose clearance lower bound already reaches the radius are free
        without further work; the others get the exact window computation.
        """
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        self._ensure(p)
        lower = self._tables.lower
        k = self.k
        ix = np.floor(p[:, 0] / self.res).astype(np.intp)
        iy = np.floor(p[:, 1] / self.res).astype(np.intp)
        inside = (ix >= 0) & (ix < self.maze.width) & (iy >= 0) & (iy < self.maze.height)
        free = np.zeros(len(p), dtype=bool)
        sel = np.flatnonzero(inside)
        if len(sel):
            bound = lower[iy[sel] + k, ix[sel] + k]
            sure = (bound >= self.radius) & (bound > 0)  # radius 0: a wall cell is not free
            free[sel[sure]] = True
            rest = sel[~sure]
            if len(rest) and self._tables.lattice is not None:
                low, high = self._lattice_bounds(p[rest])
                sure = (low >= self.radius) & (low > 0)
                free[rest[sure]] = True
                rest = rest[~sure & (high >= self.radius)]  # the rest: certainly too close
            if len(rest):
                c = self._exact(p[rest], ix[rest], iy[rest])
                free[rest] = (c >= self.radius) & (c > 0)
        return free

    def _lattice_bounds(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds on the clearance of points ``(N, 2)`` in the map, from the
        exact clearance of their nearest lattice point (clearance is 1-Lipschitz)."""
        t = self._tables
        h = 0.5 * self.res
        off = 2 * t.lattice_pad
        i = np.rint(p[:, 0] / h).astype(np.intp)
        j = np.rint(p[:, 1] / h).astype(np.intp)
        d = t.lattice[j + off, i + off]
        # the transform works in float32: its values are only that close to exact
        gap = np.hypot(p[:, 0] - i * h, p[:, 1] - j * h) + FLOAT32_TOL * (1.0 + d)
        return d - gap, d + gap

    def point_free(self, x: float, y: float) -> bool:
        """Single-point check for OMPL callbacks (plain ``bool``), table first."""
        ix, iy = int(x // self.res), int(y // self.res)
        if not (0 <= ix < self.maze.width and 0 <= iy < self.maze.height):
            return False
        bound = self._lower_rows[iy + self.k][ix + self.k]
        if bound >= self.radius and bound > 0:
            return True
        return bool(self.points_free(np.array([[x, y]]))[0])

    # ------------------------------------------------------------------ paths
    def densify(self, path: np.ndarray) -> np.ndarray:
        """Samples ``(M, 2)`` along a polyline, at most ``self.step`` apart, vertices kept."""
        return densify(path, self.step)

    def segment_free(self, a, b) -> bool:
        """Whether the straight motion a -> b is free at the checker's resolution.

        A coarse pass certifies most motions: samples ``h`` apart cover the segment within
        ``h/2``, so ``lower_bound(sample) - h/2 >= radius`` everywhere proves it free. Only
        when that fails are the fine samples (``self.step`` apart) checked exactly.
        """
        ax, ay, bx, by = float(a[0]), float(a[1]), float(b[0]), float(b[1])
        if self._tables.ensure is not None:
            self._ensure(densify(np.array([[ax, ay], [bx, by]]), 4.0 * self.res), margin=3)
        length = ((bx - ax) ** 2 + (by - ay) ** 2) ** 0.5
        n = int(length / self.res) + 1
        need = self.radius + 0.5 * length / n
        rows, uppers, k, res = self._lower_rows, self._upper_rows, self.k, self.res
        w, h = self.maze.width, self.maze.height
        radius = self.radius
        certified = True
        for i in range(n + 1):
            t = i / n
            x, y = ax + (bx - ax) * t, ay + (by - ay) * t
            ix, iy = int(x // res), int(y // res)
            if not (0 <= ix < w and 0 <= iy < h) or uppers[iy + k][ix + k] < radius:
                return False  # a sample off the map, or certainly too close to a wall
            if rows[iy + k][ix + k] < need:
                certified = False
        if certified:
            return True
        if self._tables.lattice is not None:
            return self._segment_by_lattice(ax, ay, bx, by, length)
        m = max(int(np.ceil(length / self.step)), 1)
        t = np.linspace(0.0, 1.0, m + 1)[:, None]
        pts = np.array([[ax, ay]]) * (1 - t) + np.array([[bx, by]]) * t
        # in order, in chunks, stopping at the first collision
        chunks = range(0, len(pts), 128)
        return all(self.points_free(pts[lo : lo + 128]).all() for lo in chunks)

    def _segment_by_lattice(self, ax: float, ay: float, bx: float, by: float,
                            length: float) -> bool:
        """``segment_free`` past its coarse pass, on a World's lattice: samples a quarter
        cell apart whose lattice bounds exceed the radius by half that spacing prove the
        stretch between them free; the fine samples (``self.step`` apart) of the others are
        checked point by point, in order, stopping at the first collision."""
        quarter = 0.25 * self.res
        n = max(int(np.ceil(length / quarter)), 1)
        t = np.arange(n + 1) / n
        pts = np.stack([ax + (bx - ax) * t, ay + (by - ay) * t], axis=1)
        low, high = self._lattice_bounds(pts)
        if np.any(high < self.radius):
            return False  # a sample certainly too close
        spacing = length / n
        ok = low >= self.radius + 0.5 * spacing
        pieces = np.flatnonzero(~(ok[:-1] & ok[1:]))  # stretches [i, i+1] left unproven
        if not len(pieces):
            return True
        m = max(int(np.ceil(spacing / self.step)), 1)
        u = np.arange(m + 1) / m
        d = pts[1] - pts[0]
        for lo in range(0, len(pieces), 16):
            starts = pts[pieces[lo : lo + 16]]
            fine = (starts[:, None, :] + u[None, :, None] * d[None, None, :]).reshape(-1, 2)
            if not self.points_free(fine).all():
                return False
        return True

    def _coarse_open(self, pts: np.ndarray, need: float) -> np.ndarray | None:
        """Which samples ``(N, 2)`` keep a clearance of at least ``need`` (over the radius),
        or ``None`` if one keeps less than the radius (or is in a wall, or off the map):
        ``path_free``'s question to its coarse samples. The tables' bounds (and a World's
        lattice) decide most samples; the exact clearance only the ones they leave open,
        so a path that keeps its distance from the walls costs no KD-tree query."""
        k, res = self.k, self.res
        ix = np.floor(pts[:, 0] / res).astype(np.intp)
        iy = np.floor(pts[:, 1] / res).astype(np.intp)
        if not ((ix >= 0) & (ix < self.maze.width) & (iy >= 0) & (iy < self.maze.height)).all():
            return None
        if np.any(self._tables.upper[iy + k, ix + k] < self.radius):
            return None  # certainly too close
        open_ = self._tables.lower[iy + k, ix + k] >= need
        unsure = np.flatnonzero(~open_)
        if len(unsure) and self._tables.lattice is not None:
            low, high = self._lattice_bounds(pts[unsure])
            if np.any(high < self.radius):
                return None
            open_[unsure[low >= need]] = True
            unsure = unsure[low < need]
        if len(unsure):
            c = self._exact(pts[unsure], ix[unsure], iy[unsure])
            if np.any((c < self.radius) | (c <= 0)):
                return None
            open_[unsure] = c >= need
        return open_

    def path_free(self, path: np.ndarray) -> bool:
        """Whether every point of the polyline keeps the radius (every sample ``step`` apart).

        Samples a quarter cell apart whose clearance exceeds the radius by half that spacing
        prove the stretch between them free (clearance is 1-Lipschitz): a stronger answer
        than the fine samples, for a fraction of the work. Only the stretches round the
        samples that prove nothing get the fine samples.
        """
        path = np.asarray(path, dtype=float).reshape(-1, 2)
        coarse = max(0.25 * self.res, self.step)
        pts = densify(path, coarse)
        self._ensure(pts)
        open_ = self._coarse_open(pts, self.radius + 0.5 * coarse)
        if open_ is None:
            return False  # a sample itself collides
        if open_.all():
            return True
        # the fine samples of each stretch next to a sample that proves nothing
        around = np.flatnonzero(~open_)
        lo = np.unique(np.concatenate([np.maximum(around - 1, 0), around]))
        lo = lo[lo < len(pts) - 1]
        seg = pts[lo + 1] - pts[lo]
        n = np.maximum(np.ceil(np.hypot(seg[:, 0], seg[:, 1]) / self.step).astype(int), 1)
        idx = np.repeat(np.arange(len(lo)), n + 1)
        starts = np.concatenate([[0], np.cumsum(n + 1)[:-1]])
        t = (np.arange(idx.size) - starts[idx]) / n[idx]
        fine = pts[lo][idx] + seg[idx] * t[:, None]
        return bool(np.all(self.points_free(fine)))

    def min_clearance(self, path: np.ndarray) -> float:
        """Smallest clearance along the densified path (metres, capped at ``reach``)."""
        pts = self.densify(path)
        self._ensure(pts)
        if self._tables.lattice is None:
            return float(self.clearance(pts).min())
        # exact work only where the lattice's bounds leave the minimum undecided
        inside = self.maze.contains(pts)
        if not inside.all():
            return 0.0
        low, high = self._lattice_bounds(pts)
        near = low <= high.min()
        return float(min(self.clearance(pts[near]).min(), self.reach))


def densify(path: np.ndarray, step: float) -> np.ndarray:
    """Insert points so consecutive samples are at most ``step`` apart; keeps the vertices."""
    path = np.asarray(path, dtype=float).reshape(-1, 2)
    if len(path) < 2:
        return path.copy()
    seg = np.diff(path, axis=0)
    n = np.maximum(np.ceil(np.hypot(seg[:, 0], seg[:, 1]) / step).astype(int), 1)
    idx = np.repeat(np.arange(len(seg)), n)
    start = np.concatenate([[0], np.cumsum(n)[:-1]])
    t = (np.arange(n.sum()) - np.repeat(start, n)) / np.repeat(n, n)
    pts = path[idx] + seg[idx] * t[:, None]
    return np.vstack([pts, path[-1:]])


class Tables:
    """A checker's per-cell tables, padded by ``k`` wall cells: occupancy ``[iy, ix]``
    (outside = wall), clearance lower and upper bounds valid for every point of a cell (-1
    upper in walls), and a KD-tree of the centres of wall cells with an open side (the only
    ones that can be nearest). The bounds as nested lists (fast scalar lookups from Python
    callbacks: RRT's motion checks) are made on first use, and so is the tree when it is
    given as a function that builds it: the exact clearance is needed only for points the
    bounds leave undecided, and a re-plan on an edited World often has none (a tree of a
    500 x 500 maze's wall boundary takes 3 ms).

    Tiled tables (a big map's, ``planner.world.tiles``) are filled where ``ensure`` is asked
    for (``ensure(rows, cols, margin)``: map cells the caller is about to read, and
    how many cells round them), and have no
    tree (``tree`` None): the exact clearance takes the window round each point."""

    def __init__(self, occ: np.ndarray, lower: np.ndarray, upper: np.ndarray,
                 tree: cKDTree | Callable[[], cKDTree] | None, k: int,
                 lattice: np.ndarray | None = None, lattice_pad: int = 0,
                 centre: np.ndarray | None = None,
                 ensure: Callable[[np.ndarray, np.ndarray, int], None] | None = None) -> None:
        if ensure is None:
            for a in (occ, lower, upper):
                a.setflags(write=False)
        self.occ, self.lower, self.upper, self.k = occ, lower, upper, k
        self.ensure = ensure
        self._tree, self._make_tree = (tree, None) if isinstance(tree, cKDTree) else (None, tree)
        # optional: exact clearance at every half-cell lattice point (``planner.world.lattice``),
        # padded by ``lattice_pad`` cells; it decides most points near walls without the
        # exact computation (a point is within res/(2 sqrt2) of a lattice point)
        self.lattice = lattice
        self.lattice_pad = lattice_pad
        # optional: the centre distances the bounds came from (``patched_tables`` reads them)
        self.centre = centre

    @property
    def has_tree(self) -> bool:
        """Whether the boundary KD-tree is built."""
        return self._tree is not None

    @property
    def windows_only(self) -> bool:
        """Whether the exact clearance always takes the windows (tiled tables: no tree)."""
        return self._tree is None and self._make_tree is None

    def refresh_rows(self, r0: int, r1: int) -> None:
        """Forget the Python rows ``r0:r1`` (padded frame) made so far: a tile wrote them."""
        for name in ("lower_rows", "upper_rows"):
            rows = self.__dict__.get(name)
            if rows is not None:
                rows.forget(r0, r1)

    @property
    def tree(self) -> cKDTree:
        """The boundary KD-tree (built now if it was given as a function)."""
        if self._tree is None:
            self._tree = self._make_tree()  # a race builds it twice: the same tree
            self._make_tree = None
        return self._tree

    @cached_property
    def lower_rows(self) -> Rows:
        return Rows(self.lower)

    @cached_property
    def upper_rows(self) -> Rows:
        return Rows(self.upper)


class Rows:
    """``table[iy][ix]`` as Python floats, each row converted on first use: RRT's motion
    checks look up single cells from Python, where list indexing is fast, and touch few
    rows (converting a 512 x 512 table whole took 8 ms per new World)."""

    __slots__ = ("_table", "_rows")

    def __init__(self, table: np.ndarray) -> None:
        self._table = table
        self._rows: list[list | None] = [None] * len(table)

    def __getitem__(self, iy: int) -> list:
        row = self._rows[iy]
        if row is None:
            row = self._rows[iy] = self._table[iy].tolist()
        return row

    def forget(self, r0: int, r1: int) -> None:
        """Rows ``r0:r1`` are converted again on their next use (their table changed)."""
        self._rows[max(r0, 0) : max(r1, 0)] = [None] * len(self._rows[max(r0, 0) : max(r1, 0)])


def boundary_tree(blocked_yx: np.ndarray, res: float) -> cKDTree:
    """A KD-tree of the world centres of the wall cells ``[iy, ix]`` with an open side."""
    occ = blocked_yx
    free = ~occ
    near_free = np.zeros_like(occ)
    near_free[1:] |= free[:-1]
    near_free[:-1] |= free[1:]
    near_free[:, 1:] |= free[:, :-1]
    near_free[:, :-1] |= free[:, 1:]
    iy, ix = np.nonzero(occ & near_free)
    centres = np.stack([(ix + 0.5) * res, (iy + 0.5) * res], 1)
    return cKDTree(centres if len(centres) else np.full((1, 2), np.inf))


def shifted_boundary_tree(blocked_yx: np.ndarray, res: float, k: int, pad: int = 0
                          ) -> cKDTree:
    """``boundary_tree`` of ``blocked_yx`` (padded by ``pad`` wall cells first) with its
    centres moved ``k`` cells back: the tree of a table padded by ``k`` cells, in world
    metres of the unpadded map."""
    occ = np.pad(blocked_yx, pad, constant_values=True) if pad else blocked_yx
    tree = boundary_tree(occ, res)
    return cKDTree(tree.data - k * res) if np.isfinite(tree.data).all() else tree


def tables_from_clearance(occ_yx: np.ndarray, clearance_yx: np.ndarray, res: float, k: int,
                          tree: cKDTree | None = None, lattice: np.ndarray | None = None,
                          lattice_pad: int = 0) -> Tables:
    """Tables from the exact clearance of every cell centre (``[iy, ix]``, m): clearance is
    1-Lipschitz, so every point of a cell is within ``res/sqrt2`` of its centre's."""
    occ = np.pad(occ_yx, k, constant_values=True)
    centre = np.pad(clearance_yx, k, constant_values=0.0)
    lower, upper = bounds_from_clearance(occ, centre, res)
    if tree is None:
        return Tables(occ, lower, upper, partial(shifted_boundary_tree, occ_yx, res, 1, 1),
                      k, lattice, lattice_pad)
    return Tables(occ, lower, upper, tree, k, lattice, lattice_pad)


def bounds_from_clearance(occ: np.ndarray, centre: np.ndarray, res: float
                          ) -> tuple[np.ndarray, np.ndarray]:
    """Clearance lower and upper bounds for every point of each cell, from the exact
    clearance of its centre (a World's tables): within ``res/sqrt2`` of it, plus the
    float32 transform's slack."""
    slack = res / SQRT2 + FLOAT32_TOL * (1.0 + centre)
    return np.where(occ, 0.0, np.maximum(centre - slack, 0.0)), np.where(occ, -1.0, centre + slack)


def bounds_from_centres(occ: np.ndarray, centre: np.ndarray, res: float
                        ) -> tuple[np.ndarray, np.ndarray]:
    """Clearance lower and upper bounds for every point of each cell, from the distance
    between its centre and the nearest wall cell's centre (the independent checker's
    tables). Any point of the cell is within res/sqrt2 of the centre, and any wall square
    within res/sqrt2 of its centre: clearance >= centre distance - res*sqrt2; and the wall
    square nearest the centre is within centre distance + res/sqrt2 of any point in the
    cell: an upper bound that proves collisions without exact work."""
    lower = np.where(occ, 0.0, np.maximum(centre - res * SQRT2, 0.0))
    return lower, np.where(occ, -1.0, centre + res / SQRT2)


@byte_cached(TABLES_CACHE_BYTES)
def _tables(keyed: _Keyed, k: int) -> Tables:
    """The checker's own tables, from scipy's distance transform between cell centres."""
    maze = keyed.maze
    occ = np.pad(maze.occupancy.T, k + 1, constant_values=True)
    centre = ndimage.distance_transform_edt(~occ) * maze.resolution
    lower, upper = bounds_from_centres(occ, centre, maze.resolution)
    occ = occ[1:-1, 1:-1]
    lower = lower[1:-1, 1:-1]
    upper = upper[1:-1, 1:-1]
    return Tables(occ, lower, upper, partial(shifted_boundary_tree, occ, maze.resolution, k),
                  k, centre=centre[1:-1, 1:-1])


def patched_tables(old: Tables, maze: Maze, box: tuple[int, int, int, int]) -> Tables:
    """The checker's own tables (``_tables``) for ``maze``, which differs from the maze of
    ``old`` only in the cells ``[iy, ix]`` of ``box`` (``x0, y0, x1, y1``, map cells), with
    scipy's transform run only in a window round the box.

    A cell's centre distance changes only if the box is nearer to it than its old distance,
    so cells farther from the box than the largest old distance keep theirs; within that
    reach of the box, every nearest wall (old or new) lies inside a window twice as wide, so
    the window's transform is exact there. An erased box can raise distances beyond the old
    largest: the window grows until every new value written back is within its reach. Equal
    to a rebuild (tested); the World's own fields take no part in it.
    """
    k, res = old.k, maze.resolution
    occ = np.pad(maze.occupancy.T, k + 1, constant_values=True)
    if old.centre is None:
        raise ValueError("the old tables keep no centre distances (a checker's own tables do)")
    centre = np.pad(old.centre, 1, constant_values=0.0)
    height, width = occ.shape
    x0, y0, x1, y1 = (v + k + 1 for v in box)
    reach = int(np.ceil(centre.max() / res)) + 2
    while True:
        wx0, wx1 = max(x0 - 2 * reach, 0), min(x1 + 2 * reach, width)
        wy0, wy1 = max(y0 - 2 * reach, 0), min(y1 + 2 * reach, height)
        whole = (wx0, wy0, wx1, wy1) == (0, 0, width, height)
        window = occ[wy0:wy1, wx0:wx1]
        dist = ndimage.distance_transform_edt(~window) * res if window.any() else None
        ix0, ix1 = (wx0, wx1) if whole else (max(x0 - reach, 0), min(x1 + reach, width))
        iy0, iy1 = (wy0, wy1) if whole else (max(y0 - reach, 0), min(y1 + reach, height))
        if dist is not None:
            new = dist[iy0 - wy0 : iy1 - wy0, ix0 - wx0 : ix1 - wx0]
            if whole or new.max(initial=0.0) <= reach * res:
                break
        reach *= 2
    centre[iy0:iy1, ix0:ix1] = new
    # the bounds change only where the centre distances did: the old ones elsewhere
    lower = np.pad(old.lower, 1, constant_values=0.0)
    upper = np.pad(old.upper, 1, constant_values=-1.0)
    lower[iy0:iy1, ix0:ix1], upper[iy0:iy1, ix0:ix1] = bounds_from_centres(
        occ[iy0:iy1, ix0:ix1], centre[iy0:iy1, ix0:ix1], res)
    occ, lower, upper = occ[1:-1, 1:-1], lower[1:-1, 1:-1], upper[1:-1, 1:-1]
    return Tables(occ, lower, upper, partial(shifted_boundary_tree, occ, res, k), k,
                  centre=centre[1:-1, 1:-1])


def path_mask(checker: ClearanceChecker, path: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per-waypoint and per-segment freedom ``((N,), (N-1,))`` at the checker's resolution."""
    path = np.asarray(path, dtype=float).reshape(-1, 2)
    point_free = checker.points_free(path)
    if len(path) < 2:
        return point_free, np.zeros(0, dtype=bool)
    seg = np.diff(path, axis=0)
    n = np.maximum(np.ceil(np.hypot(seg[:, 0], seg[:, 1]) / checker.step).astype(int), 1)
    samples = densify(path, checker.step)[:-1]  # each segment's samples, start included
    free = checker.points_free(samples)
    starts = np.concatenate([[0], np.cumsum(n)[:-1]])
    segment_free = np.logical_and.reduceat(free, starts) & point_free[1:]
    return point_free, segment_free
