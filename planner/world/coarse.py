"""The coarse level of a big map: where a route may go, found without the fine fields.

Three pieces, each a small pure function over numpy arrays:

- ``clear_mask``: the exact traversable mask for a clearance, by dilating the walls with
  the offsets of the wall squares nearer than the clearance to a cell centre (no distance
  transform: a cell centre keeps ``c`` from every wall square iff no wall cell lies at such
  an offset).
- ``coarse_any`` / ``coarse_classes``: ``factor`` x ``factor`` blocks of it, open where any
  fine cell is (``MAYBE`` or ``FREE``: no gap narrower than a block is lost) and ``FREE``
  where all are. A coarse route is never trusted: the fine march inside the corridor
  resolves every ``MAYBE`` block.
- ``CoarseRoute``: the coarse marches out of the goal and the start, and the corridor of
  blocks whose two distances add up to within a bound (the A*-style bound of
  docs/architecture.md: it holds every path no longer than the bound less the cells'
  offsets).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from planner.world.geodesic import march

BLOCKED, MAYBE, FREE = 0, 1, 2


def square_offsets(clearance: float, res: float) -> dict[int, int]:
    """``{|dy|: largest |dx|}`` of the wall cells whose square comes nearer than
    ``clearance`` (m) to a cell centre (the centre's own cell, ``0: 0``, always: a wall
    cell's centre is never traversable)."""
    c = float(clearance) / res
    out: dict[int, int] = {}
    dy = 0
    while dy == 0 or dy - 0.5 < c:
        ry = max(dy - 0.5, 0.0)
        dx = 0
        while np.hypot(max(dx + 0.5, 0.0), ry) < c:  # the next column's square is near too
            dx += 1
        out[dy] = dx
        dy += 1
    return out


def clear_mask(blocked: np.ndarray, res: float, clearance: float) -> np.ndarray:
    """``[iy, ix]`` mask of the cell centres at least ``clearance`` (m) from every wall
    square and the map's outside: exact, as ``World.traversable`` from the lattice is."""
    offs = square_offsets(clearance, res)
    m = max(max(offs), max(offs.values()))
    walls = np.pad(blocked, m, constant_values=True)
    h, w = blocked.shape
    # runs[r]: the walls dilated by r cells along the rows (shifted ORs: faster than a filter)
    runs = {0: walls[:, m : m + w]}
    for r in range(1, max(offs.values()) + 1):
        runs[r] = runs[r - 1] | walls[:, m - r : m - r + w] | walls[:, m + r : m + r + w]
    near = np.zeros((h, w), dtype=bool)
    for dy, r in offs.items():
        for sy in {dy, -dy}:
            near |= runs[r][m + sy : m + sy + h]
    return ~near


def coarse_any(mask: np.ndarray, factor: int) -> np.ndarray:
    """``[iy, ix]`` of the ``factor`` x ``factor`` blocks of ``mask`` (padded with closed
    cells) that hold an open cell. A block row of 2, 4 or 8 bools is read as one unsigned
    integer, non-zero when any is open: 40 x faster than numpy's ``any`` over two axes
    (1.1 ms on 500 x 500 cells)."""
    h, w = mask.shape
    hc, wc = -(-h // factor), -(-w // factor)
    padded = np.zeros((hc * factor, wc * factor), dtype=bool)
    padded[:h, :w] = mask
    word = {2: np.uint16, 4: np.uint32, 8: np.uint64}.get(factor)
    if word is None:
        return padded.reshape(hc, factor, wc, factor).any(axis=(1, 3))
    cols = padded.view(word) != 0  # (hc * factor, wc)
    return np.logical_or.reduce(cols.reshape(hc, factor, wc), axis=1)


def coarse_classes(mask: np.ndarray, factor: int) -> np.ndarray:
    """``[iy, ix]`` uint8 class of each block: ``FREE`` (every fine cell open; cells beyond
    the map count as closed), ``MAYBE`` (some), ``BLOCKED`` (none)."""
    some = coarse_any(mask, factor)
    every = ~coarse_any(~mask, factor)
    h, w = mask.shape
    if h % factor or w % factor:  # a partial block at the edge is never all open
        every[-1, :] &= h % factor == 0
        every[:, -1] &= w % factor == 0
    return np.where(every, FREE, np.where(some, MAYBE, BLOCKED)).astype(np.uint8)


@dataclass(frozen=True)
class CoarseRoute:
    """Coarse fast marches ``[iy, ix]`` (m) out of the goal's and the start's blocks, on
    blocks of ``factor`` cells of side ``cell`` (m); ``optimum``: the coarse route's length."""

    factor: int
    cell: float
    shape: tuple[int, int]  # the fine mask's
    from_goal: np.ndarray
    from_start: np.ndarray
    optimum: float

    def corridor(self, bound: float) -> np.ndarray:
        """``[iy, ix]`` fine mask of the blocks whose distances from the goal and the start
        add up to at most ``bound`` (m), and one block round them."""
        near = self.from_goal + self.from_start <= bound
        near = ndimage.binary_dilation(near, structure=np.ones((3, 3), dtype=bool))
        h, w = self.shape
        return np.repeat(np.repeat(near, self.factor, axis=0), self.factor, axis=1)[:h, :w]

    def covers_all(self, bound: float) -> bool:
        """Whether the bound takes every block the goal's coarse march reached."""
        reached = np.isfinite(self.from_goal)
        return bool(np.all(self.from_goal[reached] + self.from_start[reached] <= bound))


def coarse_route(mask: np.ndarray, res: float, g: tuple[int, int], s: tuple[int, int],
                 factor: int) -> CoarseRoute | None:
    """The coarse marches between the blocks of fine cells ``g`` and ``s`` over
    ``coarse_any(mask, factor)``; ``None`` when the coarse grid does not connect them."""
    coarse = coarse_any(mask, factor)
    cg, cs = (g[0] // factor, g[1] // factor), (s[0] // factor, s[1] // factor)
    cell = factor * res
    from_g = march(coarse, cell, cg, np.inf)
    if not np.isfinite(from_g[cs]):
        return None
    from_s = march(coarse, cell, cs, np.inf)
    return CoarseRoute(factor, cell, mask.shape, from_g, from_s, float(from_g[cs]))
