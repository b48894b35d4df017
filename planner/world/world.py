"""The World: everything one maze and one robot radius imply, built once, shared by every stage.

Like OMPL's ``SimpleSetup`` (set up once, solve many times, clear), a ``World`` is built per
maze and radius and then serves every plan on it:

- ``sdf``: the exact signed distance field at half-cell spacing (``lattice``), which GPMP2's
  obstacle factors read;
- ``clearance``: the exact clearance of every cell centre, so the traversable mask for any
  clearance is a threshold (``traversable``), never an exact check per cell;
- ``checker`` / ``checker_at``: clearance checkers for the planning stages (RRT's motion
  checks, the taut pull, the repairs) on tables made from that clearance;
- ``verifier``: the independent check every returned path passes, on tables of its own
  (scipy's transform between cell centres: nothing of the lattice);
- ``route``: the geodesic route's grid path, from a fast march out of the goal that is cached
  (a moved start re-plans without a new march) and stops once it has reached the start.

``update`` paints or erases a rectangle of cells and returns the new World, recomputing the
fields only in a window round the rectangle. ``world_for`` keeps recent Worlds per maze
content and radius, so every request and the scene share them.

**Coarse to fine** (maps of ``TILED_CELLS`` or more, ``World.tiled``): nothing is computed
over the whole map but the exact traversable masks (``coarse.clear_mask``, a dilation of
the walls) and a coarse level of blocks over them. The route's fine march runs in the
corridor of blocks the coarse level bounds (``_tiled_field``: widened until the bound
holds), and the fine fields (lattice distance, SDF, centre clearance, checker tables) and
the verifier's own tables are computed in tiles where they are read, capped at ``cap``
(``planner.world.tiles``). Smaller maps are built whole, as before.
"""

from __future__ import annotations

import threading
import time
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np
from scipy import ndimage
from skimage.graph import MCP_Geometric

from planner.core.cache import MB, ByteLRU
from planner.world import budget, lattice, tiles
from planner.world.coarse import clear_mask, coarse_route
from planner.world.collision import (
    SQRT2,
    ClearanceChecker,
    Tables,
    patched_tables,
    tables_from_clearance,
)
from planner.world.geodesic import (
    GeodesicError,
    bounding_box,
    descend,
    descent_steps,
    follow_steps,
    march,
)
from planner.world.maze import Maze
from planner.world.sdf import SignedDistanceField, maze_key

PAD = 4  # wall cells round the map in the SDF: GPMP2 reads a wall beyond the border
CORRIDOR_CELLS = 40_000  # maps this large march a coarse corridor first (``World._corridor``)
# maps this large are coarse to fine: fields in tiles, the route in a bounded corridor (a
# 1000 x 1000 map built whole took 0.4 s; every bundled and Moving AI map is smaller)
TILED_CELLS = 1_000_000
COARSE_BLOCKS = 65_536  # the coarse level's blocks, about (a march of them: ~10 ms)
# the corridor holds every route within this of the optimum (the optimum itself is proved
# inside for any slack, docs/architecture.md); each candidate route marches a corridor of
# its own. The regression's cap of 1.05 x costs the 2000 x 2000 march 0.25 s, not 0.14 s
CORRIDOR_SLACK = 0.01


def field_cap(radius: float, res: float) -> float:
    """How far (m) a tiled World's distances are exact (beyond: the cap): every distance the
    planner compares with, GPMP2's safety distance and the corridor room it probes (about
    twice it) and the support spacing's room (up to 8 cells), with room to spare."""
    return float(np.ceil(max(8.0 * res, 4.0 * radius + 2.0 * res) / res) * res)


@dataclass
class WorldStats:
    """What a World cost to make: build or update time and how often its fields were
    reused (a plan reports the builds it caused and the marches it ran)."""

    build_ms: float = 0.0
    updates: int = 0
    marches: int = 0
    march_ms: float = 0.0


@dataclass
class _Field:
    """A fast-marching field out of a goal cell for one clearance; ``reach`` (m) is how far
    the march went (``inf``: the whole component)."""

    dist: np.ndarray
    reach: float


class World:
    """One maze and one robot radius, with every field the planners need (see the module)."""

    def __init__(self, maze: Maze, robot_radius: float, *,
                 _fields: tuple[np.ndarray, np.ndarray] | None = None) -> None:
        t = time.perf_counter()
        self.maze = maze
        self.radius = float(robot_radius)
        self.res = maze.resolution
        self.key = maze_key(maze)
        self.blocked = maze.occupancy.T  # [iy, ix], iy = 0 south
        self.tiled = _fields is None and self.blocked.size >= TILED_CELLS
        self.cap = field_cap(self.radius, self.res) if self.tiled else np.inf
        self._grid_tiles: tiles.TileGrid | None = None
        if self.tiled:
            outside, signed = self._tiled_fields()
        elif _fields is None:
            outside = lattice.wall_distance(self.blocked, self.res, PAD)
            signed = lattice.signed_distance(self.blocked, self.res, PAD, outside)
        else:
            outside, signed = _fields
        if not self.tiled:
            for a in (outside, signed):
                a.setflags(write=False)
        self._outside = outside
        self._signed = signed
        h = 0.5 * self.res
        self.sdf = SignedDistanceField(values=signed, origin=(-PAD * self.res - 0.5 * h,) * 2,
                                       cell=h, ensure=self._ensure_points if self.tiled else None)
        self.clearance = lattice.centres(outside, PAD)  # [iy, ix], exact, m
        self._tables: dict[int, Tables] = {}
        self._checkers: dict[float, ClearanceChecker] = {}
        self._masks: dict[float, np.ndarray] = {}
        self._fields: OrderedDict[tuple, _Field] = OrderedDict()
        self._verifier: ClearanceChecker | None = None
        self._memo: OrderedDict[tuple, object] = OrderedDict()
        self._descents: OrderedDict[int, list] = OrderedDict()  # id(field) -> [field, steps, uses]
        self._lock = threading.Lock()
        self.stats = WorldStats(build_ms=(time.perf_counter() - t) * 1e3)

    # ------------------------------------------------------------------ tiles
    def _tiled_fields(self) -> tuple[np.ndarray, np.ndarray]:
        """The lattice fields of a tiled World: whole-map arrays no tile has written yet."""
        grid = np.pad(self.blocked, PAD, constant_values=True)
        self._grid = grid
        self._halo = int(round(self.cap / self.res)) + 1
        shape = (2 * grid.shape[0] + 1, 2 * grid.shape[1] + 1)
        outside = np.zeros(shape, dtype=np.float32)
        signed = np.zeros(shape, dtype=np.float32)
        self._grid_tiles = tiles.TileGrid(grid.shape, self._fill_tile)
        return outside, signed

    def _fill_tile(self, box: tiles.Box) -> None:
        """Compute one tile (``box``: cells of the map padded by ``PAD``) of the lattice
        fields, and of the checker tables made so far."""
        where, out, signed = tiles.lattice_tile(self._grid, self.res, box, self._halo)
        self._outside[where] = out
        self._signed[where] = signed
        for t in self._tables.values():
            tiles.fill_world_table(t, self._outside, self.res, box, PAD)

    def _ensure_cells(self, rows: np.ndarray, cols: np.ndarray, margin: int = 1) -> None:
        """The tiles within ``margin`` of map cells ``[rows, cols]``, computed now."""
        self._grid_tiles.ensure_cells(np.asarray(rows) + PAD, np.asarray(cols) + PAD, margin)

    def _ensure_points(self, p: np.ndarray) -> None:
        """The tiles round world points ``(N, 2)`` (the SDF reads the lattice round them)."""
        p = np.asarray(p, dtype=float).reshape(-1, 2)
        self._ensure_cells(np.floor(p[:, 1] / self.res).astype(np.intp),
                           np.floor(p[:, 0] / self.res).astype(np.intp), 2)

    @property
    def tiles_done(self) -> int:
        """How many fine tiles a tiled World has computed (0 when built whole)."""
        return 0 if self._grid_tiles is None else self._grid_tiles.filled

    # ------------------------------------------------------------------ checks
    @property
    def max_clearance(self) -> float:
        """The largest clearance of any cell centre (m); a tiled World's clearances are
        known up to its ``cap``, which it answers."""
        if self.tiled:
            return float(self.cap)
        return float(self.clearance.max(initial=0.0))

    def tables(self, k: int) -> Tables:
        """Checker tables padded by ``k`` cells, from the exact centre clearance (a tiled
        World's: filled with its tiles)."""
        with self._lock:
            if k not in self._tables:
                if self.tiled:
                    t = tiles.world_tables(self.blocked, self.res, k, self._outside, PAD,
                                           self._ensure_cells)
                    with self._grid_tiles.lock:  # no tile is filled meanwhile
                        for box in self._grid_tiles.tiles():
                            tiles.fill_world_table(t, self._outside, self.res, box, PAD)
                        self._tables[k] = t
                else:
                    self._tables[k] = tables_from_clearance(
                        self.blocked, self.clearance, self.res, k, lattice=self._outside,
                        lattice_pad=PAD)
            return self._tables[k]

    def checker_at(self, radius: float, *, step: float | None = None) -> ClearanceChecker:
        """A clearance checker for ``radius`` on the World's tables (planning stages)."""
        key = (float(radius), step)
        if key not in self._checkers:
            budget.check_tables(self.maze.width, self.maze.height, self.res, radius)
            if float(radius) + self.res > self.cap:
                raise ValueError(f"a clearance of {radius:g} m is beyond what this World's "
                                 f"tiles know ({self.cap:g} m)")
            k = int(np.ceil(float(radius) / self.res)) + 1
            self._checkers[key] = ClearanceChecker(self.maze, radius, step=step,
                                                   tables=self.tables(k))
        return self._checkers[key]

    @property
    def checker(self) -> ClearanceChecker:
        """The planning stages' checker at the robot radius."""
        return self.checker_at(self.radius)

    @property
    def verifier(self) -> ClearanceChecker:
        """The independent checker at the robot radius: its own tables, nothing of the
        World's fields (made on first use)."""
        if self._verifier is None:
            tables = tiles.own_tables(self.maze, self.radius) if self.tiled else None
            self._verifier = ClearanceChecker(self.maze, self.radius, tables=tables)
        return self._verifier

    def traversable(self, clearance: float) -> np.ndarray:
        """``[iy, ix]`` mask of cell centres at least ``clearance`` (m) from every wall and
        the map's outside (a wall cell's centre is never traversable)."""
        c = float(clearance)
        if c not in self._masks:
            if self.tiled:  # the same mask, exact, without the distances
                mask = clear_mask(self.blocked, self.res, c)
            else:
                mask = (self.clearance >= c) & (self.clearance > 0)
            mask.setflags(write=False)
            self._masks[c] = mask
        return self._masks[c]

    def memo(self, key: tuple, make):
        """``make()``, remembered under ``key`` for this World (the last 16): a pure
        function of the World and the key, such as a taut route between two points."""
        with self._lock:
            if key in self._memo:
                self._memo.move_to_end(key)
                return self._memo[key]
        value = make()
        with self._lock:
            self._memo[key] = value
            while len(self._memo) > 16:
                self._memo.popitem(last=False)
        return value

    # ------------------------------------------------------------------ routes
    def goal_field(self, goal: np.ndarray, clearance: float, *, reach_start: np.ndarray | None
                   = None, blocked: np.ndarray | None = None) -> np.ndarray:
        """Fast-marching distance (m) ``[iy, ix]`` from ``goal``'s cell through the cells
        traversable at ``clearance``; ``inf`` where unreached.

        The march stops once it has passed ``reach_start``'s cell (a band that widens by
        doubling until it does, or the component ends), and the field is cached per goal
        cell and clearance: a later start the band already covers costs no new march.
        ``blocked``: extra closed cells (a detour's disks), never cached.
        """
        g = self.cell(goal)
        key = (g, float(clearance))
        s = None if reach_start is None else self.cell(reach_start)
        if blocked is None and key in self._fields:
            f = self._fields[key]
            if s is None and f.reach == np.inf or s is not None and np.isfinite(f.dist[s]):
                self._fields.move_to_end(key)
                return f.dist
        mask = self.traversable(clearance).copy()
        if blocked is not None:
            mask &= ~blocked
        mask[g] = True
        if s is not None:
            mask[s] = True
        if self.tiled:
            dist = self._tiled_field(mask, g, s)
            if blocked is None:
                self._keep(key, _Field(dist, np.inf if s is None else 0.0))
            return dist
        if s is not None and mask.size >= CORRIDOR_CELLS:
            corridor = self._corridor(mask, g, s)
            if corridor is not None:
                t = time.perf_counter()
                dist = _cropped_march(mask & corridor, self.res, g)
                self.stats.marches += 1
                self.stats.march_ms += (time.perf_counter() - t) * 1e3
                if np.isfinite(dist[s]):
                    if blocked is None:
                        self._keep(key, _Field(dist, 0.0))  # a corridor's: not the whole
                    return dist
        if s is None:
            reach = np.inf
        else:
            gap = float(np.hypot(*(np.asarray(s) - np.asarray(g)))) * self.res
            reach = 2.5 * gap + 8.0 * self.res
            if np.pi * reach**2 > 0.25 * mask.size * self.res**2:
                reach = np.inf  # a band that large costs about a whole march: march it all
        while True:
            t = time.perf_counter()
            dist = march(mask, self.res, g, reach)
            self.stats.marches += 1
            self.stats.march_ms += (time.perf_counter() - t) * 1e3
            done = s is None or np.isfinite(dist[s]) or not np.isfinite(reach)
            if not done and not _touches_band(dist, reach - self.res * SQRT2):
                reach = np.inf  # the band is closed: the component ended inside it
                done = True
            if done:
                break
            reach *= 2.0
        if blocked is None:
            self._keep(key, _Field(dist, reach))
        return dist

    def _keep(self, key: tuple, f: _Field) -> None:
        self._fields[key] = f
        while len(self._fields) > 8:
            self._fields.popitem(last=False)

    def _corridor(self, mask: np.ndarray, g: tuple[int, int], s: tuple[int, int],
                  factor: int = 4, slack: float = 0.15) -> np.ndarray | None:
        """The cells worth a fine march from ``g`` to ``s``: those of the coarse cells
        (``factor`` x ``factor``, open where any of their cells is) whose coarse distances
        from the goal and from the start add up to within ``slack`` of the coarse route's
        length, plus a coarse cell round them: every route near the shortest, whatever way
        round the obstacles it goes. ``None`` when the coarse grid finds no route."""
        t = time.perf_counter()
        coarse = coarse_route(mask, self.res, g, s, factor)
        self.stats.march_ms += (time.perf_counter() - t) * 1e3
        if coarse is None:
            return None
        return coarse.corridor((1.0 + slack) * coarse.optimum + 2.0 * coarse.cell)

    def _tiled_field(self, mask: np.ndarray, g: tuple[int, int],
                     s: tuple[int, int] | None) -> np.ndarray:
        """A tiled World's goal field: the fine march inside the corridor of blocks whose
        coarse distances from the goal and the start add up to at most a bound ``B``,
        widened until the route found proves it held the optimum (docs/architecture.md):
        with ``L`` the fine route's length inside it and ``m`` the blocks' offsets, every
        path within ``CORRIDOR_SLACK`` of the optimum lies inside once
        ``(1 + CORRIDOR_SLACK) L + m <= B``. The coarse level never says "no path": the
        march then runs over every block it reaches (all the fine cells that can be)."""
        t = time.perf_counter()
        if s is None:
            dist = march(mask, self.res, g, np.inf)
            self.stats.marches += 1
            self.stats.march_ms += (time.perf_counter() - t) * 1e3
            return dist
        factor = max(2, int(np.ceil(np.sqrt(mask.size / COARSE_BLOCKS))))
        coarse = coarse_route(mask, self.res, g, s, factor)
        if coarse is None:  # not even the blocks connect them: the fine march says so
            dist = march(mask, self.res, g, np.inf)
            self.stats.marches += 1
            self.stats.march_ms += (time.perf_counter() - t) * 1e3
            return dist
        margin = 4.0 * coarse.cell  # two blocks' offsets at each end
        bound = (1.0 + CORRIDOR_SLACK) * coarse.optimum + margin
        rounds = 0
        while True:
            rounds += 1
            dist = _cropped_march(mask & coarse.corridor(bound), self.res, g)
            self.stats.marches += 1
            length = float(dist[s])
            if np.isfinite(length) and (1.0 + CORRIDOR_SLACK) * length + margin <= bound:
                break
            if coarse.covers_all(bound):
                break  # the whole component: nothing left outside
            bound = max(bound * (1.0 + 4.0 * CORRIDOR_SLACK),
                        (1.0 + CORRIDOR_SLACK) * length + margin if np.isfinite(length) else 0.0)
        self.stats.march_ms += (time.perf_counter() - t) * 1e3
        self.corridor_log = (coarse.optimum, bound, rounds)
        return dist

    def route(self, start: np.ndarray, goal: np.ndarray, clearance: float, *,
              blocked: np.ndarray | None = None) -> np.ndarray:
        """The grid route ``(K, 2)`` world points from ``start`` to ``goal`` through cells
        traversable at ``clearance`` (start and goal cells always open): steepest descent
        of the goal's field. ``GeodesicError`` if none connects them."""
        start = np.asarray(start, dtype=float)
        goal = np.asarray(goal, dtype=float)
        dist = self.goal_field(goal, clearance, reach_start=start, blocked=blocked)
        s = self.cell(start)
        if not np.isfinite(dist[s]):
            raise GeodesicError(f"no path between start and goal for a clearance of "
                                f"{clearance:g} m")
        cells = self._descend(dist, s)
        if len(cells) == 1:
            return np.array([start, goal])
        idx = np.asarray(cells, dtype=float)
        pts = np.stack([(idx[:, 1] + 0.5) * self.res, (idx[:, 0] + 0.5) * self.res], axis=1)
        pts[0], pts[-1] = start, goal
        return pts

    def _descend(self, dist: np.ndarray, s: tuple[int, int]) -> list[tuple[int, int]]:
        """``descend``; from the third start on a (cached) field, along its descent steps
        computed once for all cells (a dragged start re-plans in a millisecond here). The
        last start's descent is kept: a re-plan's check and its plan descend from the same
        start, and the second costs nothing."""
        entry = self._descents.get(id(dist))
        if entry is None or entry[0] is not dist:
            entry = [dist, None, 0, None]
            self._descents[id(dist)] = entry
            while len(self._descents) > 8:
                self._descents.popitem(last=False)
        if entry[3] is not None and entry[3][0] == s:
            return list(entry[3][1])
        entry[2] += 1
        if entry[2] <= 2:  # a re-plan's check and its plan: two descents, no table yet
            cells = descend(dist, s)
        else:
            if entry[1] is None:
                entry[1] = descent_steps(dist)
            cells = follow_steps(entry[1], dist, s)
        entry[3] = (s, list(cells))
        return cells

    def lattice_route(self, start: np.ndarray, goal: np.ndarray, radius: float,
                      slack: float = 0.0, *, blocked: np.ndarray | None = None) -> np.ndarray:
        """A route ``(K, 2)`` through the points of the half-cell lattice at least
        ``radius + slack`` from every wall: it finds the passages whose free line runs
        between cell centres (a gap two cells wide at a robot radius of one cell), which no
        cell-centre route can take. A march on four times the cells: only when the cell
        route finds none.

        ``GeodesicError`` when this finds none either, saying what is known: a path keeping
        ``radius`` maps onto a chain of neighbouring lattice points each within
        ``res / (2 sqrt2)`` of it, so if the points at ``radius - res / (2 sqrt2)`` do not
        connect start and goal, no path exists; otherwise it names the widest route's
        narrowest passage and how much it leaves beyond the radius.
        """
        h = 0.5 * self.res
        if self.tiled:  # (rare: no cell route) every tile
            self._grid_tiles.ensure_all()
        lat = self._outside[2 * PAD : self._outside.shape[0] - 2 * PAD,
                            2 * PAD : self._outside.shape[1] - 2 * PAD]
        closed = np.zeros(lat.shape, dtype=bool)
        if blocked is not None:
            up = np.repeat(np.repeat(np.pad(blocked, ((0, 1), (0, 1)), mode="edge"), 2, axis=0),
                           2, axis=1)
            closed = up[: lat.shape[0], : lat.shape[1]]
        start = np.asarray(start, dtype=float)
        goal = np.asarray(goal, dtype=float)
        s = (int(round(start[1] / h)), int(round(start[0] / h)))
        g = (int(round(goal[1] / h)), int(round(goal[0] / h)))

        def mask_at(c: float) -> np.ndarray:
            m = (lat >= c) & (lat > 0) & ~closed
            m[s] = m[g] = True
            return m

        t = time.perf_counter()
        idx = lattice_chain(mask_at(radius + slack), g, s)
        self.stats.marches += 1
        self.stats.march_ms += (time.perf_counter() - t) * 1e3
        if idx is not None:
            pts = np.stack([idx[:, 1] * h, idx[:, 0] * h], axis=1).astype(float)
            pts[0], pts[-1] = start, goal
            return pts
        structure = np.ones((3, 3), dtype=bool)

        def connected(c: float) -> bool:
            labels, _ = ndimage.label(mask_at(c), structure=structure)
            return bool(labels[s] == labels[g])

        loose = radius - h / SQRT2
        if not connected(loose):
            raise GeodesicError(f"no path exists for a robot radius of {radius:g} m: start "
                                "and goal are not connected")
        # the widest route's bottleneck, by bisection over the clearance
        lo, hi = loose, radius + slack
        for _ in range(14):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if connected(mid) else (lo, mid)
        idx = lattice_chain(mask_at(lo), g, s)
        j, i = idx[np.argmin(lat[idx[:, 0], idx[:, 1]])] if idx is not None else s
        spare = lo - radius
        where = f"the narrowest passage, near ({i * h:.1f}, {j * h:.1f})"
        if spare >= 0:
            raise GeodesicError(f"no path with {100 * slack:.1f} cm to spare beyond the robot "
                                f"radius of {radius:g} m: {where}, leaves "
                                f"{100 * spare:.2f} cm")
        raise GeodesicError(f"no path found for a robot radius of {radius:g} m: {where}, is "
                            f"{100 * -spare:.1f} cm too narrow at the lattice's points; one "
                            f"may exist that passes between them")

    def cell(self, point: np.ndarray) -> tuple[int, int]:
        """``(iy, ix)`` of the cell holding a world point, clipped to the map."""
        h, w = self.blocked.shape
        x, y = float(point[0]), float(point[1])
        return (min(max(int(y // self.res), 0), h - 1), min(max(int(x // self.res), 0), w - 1))

    # ------------------------------------------------------------------ edits
    def update(self, x0: int, y0: int, x1: int, y1: int, value: bool) -> World:
        """The World after setting cells ``[iy, ix]`` with ``y0 <= iy < y1``, ``x0 <= ix < x1``
        to wall (``value`` True) or free, its fields recomputed only in a window round them.

        A point's distance changes only if the rectangle is nearer to it than its old
        distance, so points farther from the rectangle than the largest old distance keep
        theirs; in a window that reaches that far again beyond, every changed point's
        nearest wall (old or new) lies inside the window, so the window's transform is exact
        there. An erased rectangle can raise distances beyond the old largest: the window
        grows until the new values inside it are all within reach.
        """
        return self.updated([(x0, y0, x1, y1, value)])

    def updated(self, edits, *, maze: Maze | None = None) -> World:
        """The World after ``edits`` (``(x0, y0, x1, y1, value)`` each, in order; see
        ``update``), the arrays copied once for all of them. ``maze``: the maze they make,
        when the caller has it (it must be exactly that grid)."""
        t = time.perf_counter()
        h, w = self.blocked.shape
        blocked = self.blocked.copy()
        if self.tiled:  # the tiles are copied, not the whole arrays
            outside = signed = self._outside
        else:
            outside = self._outside.copy()
            signed = self._signed.copy()
        done = 0
        box = [w, h, 0, 0]  # the changed cells' bounding box: one window round all of them
        for x0, y0, x1, y1, value in edits:
            x0, x1 = max(int(x0), 0), min(int(x1), w)
            y0, y1 = max(int(y0), 0), min(int(y1), h)
            if x0 >= x1 or y0 >= y1:
                continue
            blocked[y0:y1, x0:x1] = bool(value)
            box = [min(box[0], x0), min(box[1], y0), max(box[2], x1), max(box[3], y1)]
            done += 1
        if done and self.tiled:
            if maze is None:
                maze = self.maze.with_blocked(blocked[::-1].copy())
            elif not np.array_equal(maze.occupancy.T, blocked):
                raise ValueError("the edits do not make the maze given")
            new = World(maze, self.radius)
            new._adopt(self, tuple(box))
            new.stats = WorldStats(build_ms=(time.perf_counter() - t) * 1e3,
                                   updates=self.stats.updates + done)
            return new
        if done:
            # cells: no distance of either sign changes farther from the changes than this
            reach = int(np.ceil(np.abs(signed).max() / self.res)) + 2
            while not _patch(blocked, self.res, tuple(box), reach, outside, signed):
                reach *= 2
        if not done:
            return self
        if maze is None:
            maze = self.maze.with_blocked(blocked[::-1].copy())
        elif not np.array_equal(maze.occupancy.T, blocked):
            raise ValueError("the edits do not make the maze given")
        new = World(maze, self.radius, _fields=(outside, signed))
        if self._verifier is not None:  # its own tables, patched by its own transform
            new._verifier = ClearanceChecker(maze, self.radius, tables=patched_tables(
                self._verifier._tables, maze, tuple(box)))
        new.stats = WorldStats(build_ms=(time.perf_counter() - t) * 1e3,
                               updates=self.stats.updates + done)
        return new

    def _adopt(self, old: World, box: tuple[int, int, int, int]) -> None:
        """Take the tiles of ``old`` (a tiled World of the same map before edits within
        ``box``: cells ``x0, y0, x1, y1``) that no edit can change: a tile's capped values
        change only if a changed cell lies within its halo, the window it was computed in."""
        x0, y0, x1, y1 = box
        r0, r1, c0, c1 = y0 + PAD, y1 + PAD, x0 + PAD, x1 + PAD
        for tile in old._grid_tiles.tiles():
            wr0, wr1, wc0, wc1 = tiles.window(tile, self._halo, self._grid.shape)
            if wr0 < r1 and r0 < wr1 and wc0 < c1 and c0 < wc1:
                continue  # recomputed when read
            rows, cols = tiles.lattice_slices(tile, self._grid.shape)
            self._outside[rows, cols] = old._outside[rows, cols]
            self._signed[rows, cols] = old._signed[rows, cols]
            th, tw = self._grid_tiles.tile
            self._grid_tiles.done[tile[0] // th, tile[2] // tw] = True

    def clear(self) -> None:
        """Drop the cached fields, checkers and masks (the grids stay)."""
        with self._lock:
            self._tables.clear()
            self._checkers.clear()
            self._masks.clear()
            self._fields.clear()
            self._memo.clear()
            self._descents.clear()
            self._verifier = None


def _cropped_march(mask: np.ndarray, res: float, g: tuple[int, int]) -> np.ndarray:
    """``march`` over the bounding box of ``mask``'s open cells only (a corridor's), the
    rest ``inf``: the same field, as everything outside the box is closed anyway, for the
    cost of the box instead of the map."""
    r0, r1, c0, c1 = bounding_box(mask)
    out = np.full(mask.shape, np.inf)
    out[r0:r1, c0:c1] = march(mask[r0:r1, c0:c1], res, (g[0] - r0, g[1] - c0), np.inf)
    return out


def _touches_band(dist: np.ndarray, level: float) -> bool:
    """Whether the march reached ``level`` anywhere (so it may go on beyond the band)."""
    finite = dist[np.isfinite(dist)]
    return bool(finite.size and finite.max() >= level)


def lattice_chain(mask: np.ndarray, source: tuple[int, int],
                  target: tuple[int, int]) -> np.ndarray | None:
    """The shortest 8-connected chain ``(K, 2)`` of ``[j, i]`` indices through ``mask`` from
    ``target`` to ``source`` (scikit-image's minimum-cost path, stopped once it reaches the
    target), or ``None``. A fast march would miss the diagonal-only links through which the
    lattice's narrowest passages run."""
    costs = np.where(mask, 1.0, np.inf)
    mcp = MCP_Geometric(costs, fully_connected=True)
    cum, _ = mcp.find_costs([source], [target], find_all_ends=True)
    if not np.isfinite(cum[target]):
        return None
    return np.asarray(mcp.traceback(target), dtype=int)[::-1]  # it runs source -> target


def _patch(blocked: np.ndarray, res: float, rect: tuple[int, int, int, int], reach: int,
           outside: np.ndarray, signed: np.ndarray) -> bool:
    """Recompute the padded lattice fields in a window ``reach`` cells round ``rect`` (the
    window's own transform, written back ``reach`` cells inside its edges). False when some
    new distance there reaches past what the window can see (the caller widens it)."""
    x0, y0, x1, y1 = rect
    h, w = blocked.shape
    # the window in map cells, twice the reach round the rectangle
    wx0, wx1 = max(x0 - 2 * reach, -PAD), min(x1 + 2 * reach, w + PAD)
    wy0, wy1 = max(y0 - 2 * reach, -PAD), min(y1 + 2 * reach, h + PAD)
    grid = np.pad(blocked, PAD, constant_values=True)[wy0 + PAD : wy1 + PAD, wx0 + PAD : wx1 + PAD]
    whole = (wx0, wy0, wx1, wy1) == (-PAD, -PAD, w + PAD, h + PAD)
    # the window's edges: beyond them the world goes on, so no border counts as a wall
    out_w = lattice.distance(lattice.cover(grid), 0.5 * res)
    signed_w = lattice.signed_distance(grid, res, 0, out_w)
    # the part to write back: ``reach`` cells round the rectangle (all of it if whole)
    ix0, ix1 = (wx0, wx1) if whole else (max(x0 - reach, -PAD), min(x1 + reach, w + PAD))
    iy0, iy1 = (wy0, wy1) if whole else (max(y0 - reach, -PAD), min(y1 + reach, h + PAD))
    # lattice indices, in the window and in the padded whole
    a = (2 * (iy0 - wy0), 2 * (iy1 - wy0) + 1, 2 * (ix0 - wx0), 2 * (ix1 - wx0) + 1)
    b = (2 * (iy0 + PAD), 2 * (iy1 + PAD) + 1, 2 * (ix0 + PAD), 2 * (ix1 + PAD) + 1)
    new_out = out_w[a[0] : a[1], a[2] : a[3]]
    new_signed = signed_w[a[0] : a[1], a[2] : a[3]]
    if not whole:
        # every value written back must be decided inside the window: a distance (either
        # sign) no larger than the way to the window's nearer edge
        limit = reach * res
        if np.abs(new_signed).max(initial=0.0) > limit or not np.isfinite(new_out).all():
            return False
    outside[b[0] : b[1], b[2] : b[3]] = new_out
    signed[b[0] : b[1], b[2] : b[3]] = new_signed
    return True


# --------------------------------------------------------------------------- sharing
CACHE_BYTES = 1024 * MB  # the Worlds kept per process, measured as their fields grow
_CACHE: ByteLRU = ByteLRU(CACHE_BYTES)  # (maze key, radius) -> World
_CACHE_LOCK = threading.Lock()


Edit = tuple[int, int, int, int, bool]  # cells x0, y0, x1, y1 ([iy, ix], iy = 0 south), wall


def world_for(maze: Maze, robot_radius: float, *,
              since: tuple[str, tuple[Edit, ...]] | None = None) -> tuple[World, bool]:
    """The World for ``maze`` (by content) and ``robot_radius``, and whether it was built
    now (``False``: a recent one reused, or updated).

    ``since``: the content key of a maze this one was edited from, and the edits (painted
    or erased rectangles, in order): if that maze's World is at hand, the edits update it
    in windows instead of a new build (the scene after a stroke of the brush).
    """
    key = (maze_key(maze), float(robot_radius))
    with _CACHE_LOCK:
        if key in _CACHE:  # (not re-measured here: walking every World took 7 ms a plan)
            return _CACHE[key], False
        base = _CACHE.peek((since[0], float(robot_radius))) if since else None
    if base is not None and since[1]:
        try:
            world = base.updated(since[1], maze=maze)
        except ValueError:  # the edits do not make this maze: build it anew
            world = None
        if world is not None and world is not base:
            remember(world)
            return world, False
    world = World(maze, robot_radius)
    remember(world)
    return world, True


def edits_between(old: Maze, new: Maze) -> tuple[Edit, ...] | None:
    """The edits that turn ``old`` into ``new`` (same shape and resolution), as rectangles:
    each row's runs of changed cells, merged down the rows while they repeat (a painted
    rectangle is one edit). ``None`` when the two cannot be compared."""
    if old.shape != new.shape or old.resolution != new.resolution:
        return None
    a, b = old.occupancy.T, new.occupancy.T  # [iy, ix]
    changed = a != b
    open_: dict[tuple[int, int, bool], int] = {}  # run (x0, x1, value) -> first row
    out: list[Edit] = []

    def close(runs: set, iy: int) -> None:
        for run in list(open_):
            if run not in runs:
                out.append((run[0], open_.pop(run), run[1], iy, run[2]))

    last = -2
    for iy in np.flatnonzero(changed.any(axis=1)).tolist():
        if iy > last + 1:
            close(set(), last + 1)  # a row without changes ends every open run
        runs: set[tuple[int, int, bool]] = set()
        row = np.flatnonzero(changed[iy])
        splits = np.flatnonzero(np.diff(row) != 1) + 1
        for seg in np.split(row, splits):
            values = b[iy, seg]
            for v in (True, False):
                cols = seg[values == v]
                if len(cols):
                    runs.add((int(cols[0]), int(cols[-1]) + 1, v))
        close(runs, iy)
        for run in runs:
            open_.setdefault(run, iy)
        last = iy
    close(set(), last + 1)
    return tuple(out)


def remember(world: World) -> None:
    """Keep ``world`` for ``world_for`` (an updated World replaces nothing: its maze is new).
    The kept Worlds are measured again first, as their fields grew since they were stored:
    the byte bound holds from each new World on, and a cache hit walks nothing."""
    with _CACHE_LOCK:
        _CACHE.remeasure()
        _CACHE[(world.key, world.radius)] = world


