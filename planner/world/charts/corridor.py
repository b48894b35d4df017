"""The window a route needs on a chart window too large to rasterise whole.

The window's blocks (``ChartWorld.coarse``: ``FREE`` / ``MAYBE`` / ``BLOCKED`` from the
vectors) are open unless ``BLOCKED`` (inside a polygon, so every fine cell in it is a
hazard): every fine path runs through open blocks, and no gap narrower than a block is lost.
As the tiled World's corridor (docs/architecture.md), with ``d`` the coarse marches'
distances from the goal's and the start's blocks and ``m`` four blocks (the offsets at each
end), the corridor ``C(B)`` is the blocks with ``d(goal, b) + d(b, start) <= B`` and one
block round them: every path no longer than ``B - m`` lies inside it. The fine plan runs in
the window holding ``C(B)`` (``ChartWorld.cut``); its path of length ``L`` proves the
optimum inside once ``L + m <= B`` (:meth:`Corridor.holds`); otherwise ``B`` grows
(:meth:`Corridor.widened`) until it holds or takes every block the march reaches. The
coarse level never says "no path": without a coarse route the window is the whole one.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from planner.world.charts.raster import BLOCKED
from planner.world.coarse import CoarseRoute, coarse_route
from planner.world.geodesic import bounding_box

# the first corridor holds every path within this of the coarse optimum (the optimum
# itself is proved inside, or the corridor widened, whatever it is)
CHART_SLACK = 0.005
GROWTH = 0.02  # a corridor whose path did not prove it held the optimum grows by this
NO_PATH_GROWTH = 1.0  # one in which no path was found, by this (the answer is far off)


@dataclass(frozen=True)
class Corridor:
    """A corridor of blocks of side ``cell`` (m) round a coarse route (``None``: the blocks
    do not connect the endpoints, the corridor is the whole window) within ``bound`` (m)."""

    route: CoarseRoute | None
    cell: float
    bound: float

    @property
    def margin(self) -> float:
        """Four blocks: the blocks' offsets from the points at each end (m)."""
        return 4.0 * self.cell

    def rect(self, extent: tuple[float, float]) -> tuple[float, float, float, float]:
        """``x0, y0, x1, y1`` (m): the local rectangle holding the corridor, inside the
        window of ``extent`` (m)."""
        w, h = extent
        if self.route is None:
            return 0.0, 0.0, w, h
        r0, r1, c0, c1 = bounding_box(self.route.corridor(self.bound))
        return (c0 * self.cell, r0 * self.cell, min(c1 * self.cell, w), min(r1 * self.cell, h))

    @property
    def whole(self) -> bool:
        """Whether the corridor takes every block the coarse march reached."""
        return self.route is None or self.route.covers_all(self.bound)

    def holds(self, length: float | None) -> bool:
        """Whether a path of ``length`` (m; ``None``: none found) inside proves the optimum
        inside (or nothing is left outside)."""
        return self.whole or (length is not None and length + self.margin <= self.bound)

    def widened(self, length: float | None) -> Corridor:
        """The next corridor after a path of ``length`` (``None``: none found) that did not
        prove it held the optimum."""
        if length is None:
            return replace(self, bound=self.bound * (1.0 + NO_PATH_GROWTH))
        grown = max(self.bound * (1.0 + GROWTH), (1.0 + CHART_SLACK) * length + self.margin)
        return replace(self, bound=grown)


def chart_corridor(classes: np.ndarray, cell: float, start: np.ndarray,
                   goal: np.ndarray) -> Corridor:
    """The first corridor from ``start`` to ``goal`` (local m) over blocks ``classes``
    ``[iy, ix]`` (iy = 0 south) of side ``cell`` (m)."""
    h, w = classes.shape

    def block(p: np.ndarray) -> tuple[int, int]:
        return (min(max(int(p[1] // cell), 0), h - 1), min(max(int(p[0] // cell), 0), w - 1))

    mask = classes != BLOCKED
    g, s = block(goal), block(start)
    mask[g] = mask[s] = True
    route = coarse_route(mask, cell, g, s, 1)
    if route is None:
        return Corridor(None, cell, np.inf)
    first = Corridor(route, cell, 0.0)
    return replace(first, bound=(1.0 + CHART_SLACK) * route.optimum + first.margin)
