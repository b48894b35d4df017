"""Fine fields of a big map, computed tile by tile on demand and kept.

A field here is a whole-map numpy array allocated with ``np.zeros``: the pages no tile has
written are never resident (the kernel maps them on first write), so a World pays memory
and time only for the tiles its plans touch, and every reader indexes a plain array. An
unwritten value reads as zero, which every reader takes as "in a wall": a plan that strays
outside the computed tiles sees walls there, never free space. The readers that can stray
(the clearance checkers, the SDF) ask for the tiles round the points they read first
(``ensure``), so in practice they never see an unwritten value.

**Truncated, exact within the cap.** Each tile is computed from the occupancy in a window
``halo`` cells round it, and its distances are capped at ``cap = (halo - 1)`` cells. A
distance of at most ``cap`` has its nearest wall (or free square) inside the window, so the
window's transform gives it exactly; a larger one is at least ``cap``, and is stored as
``cap``. The capped field equals the whole map's transform capped (tested); the planner
reads nothing beyond the cap (``World.cap``).
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Iterable

import numpy as np
from scipy import ndimage

from planner.world import lattice
from planner.world.collision import Tables, bounds_from_centres, bounds_from_clearance
from planner.world.maze import Maze

# a tile's rows and columns: a row of a tile touches one page of each whole-map array (the
# tables' 8-byte cells, the lattice's two 4-byte points a cell), so a wide tile holds more
# cells for the pages it makes resident (64 x 64: 2 MB a tile; 32 x 128: 1 MB)
TILE = (32, 128)

Box = tuple[int, int, int, int]  # r0, r1, c0, c1: cells of a tile grid's frame, end exclusive


class TileGrid:
    """Which tiles of a ``shape`` grid of cells are done; ``fill(box)`` computes one."""

    def __init__(self, shape: tuple[int, int], fill: Callable[[Box], None],
                 tile: tuple[int, int] | None = None) -> None:
        self.shape = shape
        self.tile = tile or TILE
        th, tw = self.tile
        self.done = np.zeros((-(-shape[0] // th), -(-shape[1] // tw)), dtype=bool)
        self._fill = fill
        self.lock = threading.Lock()  # held while a tile is filled
        self.filled = 0  # tiles computed

    def ensure(self, r0: int, r1: int, c0: int, c1: int) -> None:
        """Compute every tile not yet done that holds a cell of rows ``r0:r1``, columns
        ``c0:c1`` (clipped to the grid)."""
        th, tw = self.tile
        ty0, ty1 = max(r0, 0) // th, min(max(r1, 1), self.shape[0]) - 1
        tx0, tx1 = max(c0, 0) // tw, min(max(c1, 1), self.shape[1]) - 1
        if ty1 < 0 or tx1 < 0:
            return
        ty1, tx1 = ty1 // th + 1, tx1 // tw + 1
        if self.done[ty0:ty1, tx0:tx1].all():
            return
        with self.lock:
            for ty, tx in zip(*np.nonzero(~self.done[ty0:ty1, tx0:tx1])):
                self._one(int(ty) + ty0, int(tx) + tx0)

    def ensure_cells(self, rows: np.ndarray, cols: np.ndarray, margin: int = 1) -> None:
        """``ensure`` every tile within ``margin`` cells of the cells ``(rows, cols)``."""
        if not len(rows):
            return
        (th, tw), (nty, ntx) = self.tile, self.done.shape
        rows, cols = np.asarray(rows), np.asarray(cols)
        r_lo = np.maximum((rows - margin) // th, 0)
        r_hi = np.minimum((rows + margin) // th, nty - 1)
        c_lo = np.maximum((cols - margin) // tw, 0)
        c_hi = np.minimum((cols + margin) // tw, ntx - 1)
        r_lo, c_lo = np.minimum(r_lo, nty - 1), np.minimum(c_lo, ntx - 1)
        r_hi, c_hi = np.maximum(r_hi, 0), np.maximum(c_hi, 0)
        done = self.done
        todo = ~(done[r_lo, c_lo] & done[r_lo, c_hi] & done[r_hi, c_lo] & done[r_hi, c_hi])
        if not todo.any():
            return
        keys = set()
        for r in (r_lo[todo], r_hi[todo]):
            for c in (c_lo[todo], c_hi[todo]):
                keys.update(zip(r.tolist(), c.tolist()))
        with self.lock:
            for ty, tx in sorted(keys):
                self._one(ty, tx)

    def ensure_all(self) -> None:
        """Every tile (a whole-map question, such as the lattice route's)."""
        self.ensure(0, self.shape[0], 0, self.shape[1])

    def tiles(self) -> Iterable[Box]:
        """The boxes of the tiles done."""
        for ty, tx in zip(*np.nonzero(self.done)):
            yield self.box(int(ty), int(tx))

    def box(self, ty: int, tx: int) -> Box:
        th, tw = self.tile
        return (ty * th, min((ty + 1) * th, self.shape[0]), tx * tw,
                min((tx + 1) * tw, self.shape[1]))

    def _one(self, ty: int, tx: int) -> None:
        if not self.done[ty, tx]:  # (under the lock)
            self._fill(self.box(ty, tx))
            self.done[ty, tx] = True
            self.filled += 1


def window(box: Box, halo: int, shape: tuple[int, int]) -> Box:
    """``box`` grown by ``halo`` cells, clipped to ``shape``."""
    r0, r1, c0, c1 = box
    return (max(r0 - halo, 0), min(r1 + halo, shape[0]), max(c0 - halo, 0),
            min(c1 + halo, shape[1]))


def lattice_tile(grid: np.ndarray, res: float, box: Box, halo: int
                 ) -> tuple[tuple[slice, slice], np.ndarray, np.ndarray]:
    """The lattice fields of the cells ``box`` of a padded grid ``grid`` ``[iy, ix]``
    (``lattice.wall_distance`` and ``lattice.signed_distance`` of the whole grid, capped at
    ``(halo - 1) * res``), from the window ``halo`` cells round it: the lattice slices they
    fill (the tile's lattice rows ``2 r0 : 2 r1``, and the last row at the grid's edge) and
    the wall distance and signed distance there (float32)."""
    cap = np.float32((halo - 1) * res)
    wr0, wr1, wc0, wc1 = window(box, halo, grid.shape)
    g = grid[wr0:wr1, wc0:wc1]
    out = lattice.distance(lattice.cover(g), 0.5 * res)
    signed = lattice.signed_distance(g, res, 0, out)
    # deep in a wall the window may hold no free cell: the signed transform reads 0 there
    deep = (signed == 0) & (out == 0) & ~lattice.cover(~g)
    signed = np.clip(np.where(deep, -cap, signed), -cap, cap)
    rows, cols = lattice_slices(box, grid.shape)
    local = (slice(rows.start - 2 * wr0, rows.stop - 2 * wr0),
             slice(cols.start - 2 * wc0, cols.stop - 2 * wc0))
    return (rows, cols), np.minimum(out[local], cap), signed[local]


def lattice_slices(box: Box, shape: tuple[int, int]) -> tuple[slice, slice]:
    """The lattice points a tile of cells ``box`` owns in a grid of ``shape`` cells: rows
    ``2 r0 : 2 r1`` and columns ``2 c0 : 2 c1``, and the last row or column at the edge."""
    r0, r1, c0, c1 = box
    return (slice(2 * r0, 2 * r1 + (r1 == shape[0])), slice(2 * c0, 2 * c1 + (c1 == shape[1])))


def centre_tile(occ: np.ndarray, res: float, box: Box, halo: int) -> np.ndarray:
    """scipy's distance (m) from each cell centre of ``box`` to the nearest wall cell's
    centre of ``occ`` ``[iy, ix]`` (the independent checker's transform), capped at
    ``(halo - 1) * res``, from the window ``halo`` cells round the box."""
    cap = (halo - 1) * res
    wr0, wr1, wc0, wc1 = window(box, halo, occ.shape)
    win = occ[wr0:wr1, wc0:wc1]
    r0, r1, c0, c1 = box
    if not win.any():
        return np.full((r1 - r0, c1 - c0), cap)
    d = ndimage.distance_transform_edt(~win) * res
    return np.minimum(d[r0 - wr0 : r1 - wr0, c0 - wc0 : c1 - wc0], cap)


# --------------------------------------------------------------------------- tables
def world_tables(blocked: np.ndarray, res: float, k: int, outside: np.ndarray, pad: int,
                 ensure: Callable[[np.ndarray, np.ndarray, int], None]) -> Tables:
    """A tiled World's checker tables padded by ``k`` cells (``tables_from_clearance``'s),
    empty: ``fill_world_table`` writes each tile of the World's lattice ``outside``
    (padded by ``pad`` cells) into them, and ``ensure`` asks for tiles."""
    occ = np.pad(blocked, k, constant_values=True)
    lower = np.zeros(occ.shape)
    upper = np.zeros(occ.shape)
    return Tables(occ, lower, upper, None, k, lattice=outside, lattice_pad=pad, ensure=ensure)


def fill_world_table(t: Tables, outside: np.ndarray, res: float, box: Box, pad: int) -> None:
    """Write the bounds of the cells of ``box`` (cells of the map padded by ``pad``) into
    tiled tables ``t``, from the centre clearance of the lattice tile just computed."""
    r0, r1, c0, c1 = box
    shift = t.k - pad  # table index = padded cell index + shift
    h, w = t.occ.shape
    tr0, tr1 = max(r0 + shift, 0), min(r1 + shift, h)
    tc0, tc1 = max(c0 + shift, 0), min(c1 + shift, w)
    if tr0 >= tr1 or tc0 >= tc1:
        return
    centre = outside[2 * (tr0 - shift) + 1 : 2 * (tr1 - shift) : 2,
                     2 * (tc0 - shift) + 1 : 2 * (tc1 - shift) : 2]
    lower, upper = bounds_from_clearance(t.occ[tr0:tr1, tc0:tc1], centre, res)
    t.lower[tr0:tr1, tc0:tc1] = lower
    t.upper[tr0:tr1, tc0:tc1] = upper
    t.refresh_rows(tr0, tr1)


def own_tables(maze: Maze, radius: float) -> Tables:
    """The independent checker's own tables (``collision._tables``) for a big map, in
    tiles: each from scipy's transform in a window ``k + 3`` cells round it, capped at
    ``(k + 2)`` cells, beyond everything the checker reads (it certifies from a lower
    bound of ``cap - res sqrt2 >= k res``, the exact reach). Nothing of the World's."""
    res = maze.resolution
    k = int(np.ceil(float(radius) / res)) + 1
    occ1 = np.pad(maze.occupancy.T, k + 1, constant_values=True)
    occ = occ1[1:-1, 1:-1]
    lower = np.zeros(occ.shape)
    upper = np.zeros(occ.shape)
    holder: list[Tables] = []

    def fill(box: Box) -> None:
        r0, r1, c0, c1 = box
        centre = centre_tile(occ1, res, (r0 + 1, r1 + 1, c0 + 1, c1 + 1), k + 3)
        lower[r0:r1, c0:c1], upper[r0:r1, c0:c1] = bounds_from_centres(
            occ[r0:r1, c0:c1], centre, res)
        holder[0].refresh_rows(r0, r1)

    grid = TileGrid(occ.shape, fill)

    def ensure(rows: np.ndarray, cols: np.ndarray, margin: int = 1) -> None:
        grid.ensure_cells(np.asarray(rows) + k, np.asarray(cols) + k, margin)

    t = Tables(occ, lower, upper, None, k, ensure=ensure)
    t.grid = grid
    holder.append(t)
    return t
