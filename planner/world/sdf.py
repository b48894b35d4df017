"""Signed distance field of a maze, bilinear with gradient (as gpmp2's PlanarSDF).

Positive in free space, negative inside walls, metres. The grid is padded with wall cells so
the map border reads as a wall, and points beyond the padded field keep getting more negative:
nothing outside the map ever reads as free space.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy import ndimage

from planner.core.cache import MB, byte_cached
from planner.world.maze import Maze

SDF_CACHE_BYTES = 256 * MB  # signed distance fields kept per process


@dataclass(frozen=True, eq=False)
class SignedDistanceField:
    """Signed distance sampled at cell centres of a (padded, optionally refined) grid.

    ``values[iy, ix]`` is the signed distance at world point
    ``origin + ((ix + 0.5) * cell, (iy + 0.5) * cell)`` (iy = 0 is the southmost row).
    """

    values: np.ndarray
    origin: tuple[float, float]
    cell: float
    # a big map's field is computed in tiles (``planner.world.tiles``): the tiles round
    # world points ``(N, 2)``, computed before they are read
    ensure: Callable[[np.ndarray], None] | None = None

    def query(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Signed distance ``(N,)`` and gradient ``(N, 2)`` at world points ``(N, 2)``."""
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        if self.ensure is not None:
            self.ensure(p)
        h, w = self.values.shape
        # continuous index of the point relative to cell centres
        fx = (p[:, 0] - self.origin[0]) / self.cell - 0.5
        fy = (p[:, 1] - self.origin[1]) / self.cell - 0.5
        cx = np.clip(fx, 0.0, w - 1.0)
        cy = np.clip(fy, 0.0, h - 1.0)
        x0 = np.minimum(np.floor(cx).astype(np.intp), w - 2)
        y0 = np.minimum(np.floor(cy).astype(np.intp), h - 2)
        tx = cx - x0
        ty = cy - y0
        v = self.values
        v00 = v[y0, x0]
        v10 = v[y0, x0 + 1]
        v01 = v[y0 + 1, x0]
        v11 = v[y0 + 1, x0 + 1]
        a = v00 + (v10 - v00) * tx
        b = v01 + (v11 - v01) * tx
        dist = a + (b - a) * ty
        gx = ((v10 - v00) * (1 - ty) + (v11 - v01) * ty) / self.cell
        gy = (b - a) / self.cell
        # beyond the padded field: keep decreasing with the distance outside it
        ox = (fx - cx) * self.cell
        oy = (fy - cy) * self.cell
        outside = np.hypot(ox, oy)
        out = outside > 0
        if np.any(out):
            dist = dist - outside
            nrm = np.where(out, outside, 1.0)
            gx = np.where(out, gx * 0 - ox / nrm, gx)
            gy = np.where(out, gy * 0 - oy / nrm, gy)
        return dist, np.stack([gx, gy], axis=1)

    def distance(self, points: np.ndarray) -> np.ndarray:
        """Signed distance only, ``(N,)`` metres."""
        return self.query(points)[0]

    @cached_property
    def max_distance(self) -> float:
        """The largest signed distance sampled (m): no point of the map is much farther
        from a wall (computed once per field; the fields are cached per maze)."""
        return float(self.values.max())


def signed_distance_grid(blocked: np.ndarray, cell: float) -> np.ndarray:
    """Signed distance at cell centres of a bool grid ``[iy, ix]``, boundary at cell faces.

    The Euclidean distance transform measures centre to centre; half a cell is taken off so
    the zero level set lies on the wall faces (free neighbour +cell/2, wall neighbour -cell/2).
    """
    outside = ndimage.distance_transform_edt(~blocked) * cell  # free cells: to nearest wall
    inside = ndimage.distance_transform_edt(blocked) * cell  # wall cells: to nearest free
    return np.where(blocked, -(inside - 0.5 * cell), outside - 0.5 * cell)


def build_sdf(maze: Maze, *, refine: int = 1, pad_cells: int = 4) -> SignedDistanceField:
    """The maze's signed distance field, optionally on a grid ``refine`` times finer."""
    if refine < 1:
        raise ValueError("refine must be >= 1")
    occ = maze.occupancy.T  # [iy, ix], iy = 0 south
    occ = np.pad(occ, pad_cells, constant_values=True)
    if refine > 1:
        occ = np.repeat(np.repeat(occ, refine, axis=0), refine, axis=1)
    cell = maze.resolution / refine
    values = signed_distance_grid(occ, cell)
    origin = (-pad_cells * maze.resolution, -pad_cells * maze.resolution)
    values.setflags(write=False)
    return SignedDistanceField(values=values, origin=origin, cell=cell)


def maze_key(maze: Maze) -> str:
    """A content hash of the grid and resolution, for per-maze caches."""
    digest = hashlib.blake2b(np.packbits(maze.blocked).tobytes(), digest_size=16)
    digest.update(repr((maze.shape, maze.resolution)).encode())
    return digest.hexdigest()


class _Keyed:
    """Wraps a maze so a cache keys on its content hash, not its identity."""

    def __init__(self, maze: Maze) -> None:
        self.maze = maze
        self.key = maze_key(maze)

    def __hash__(self) -> int:
        return hash(self.key)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, _Keyed) and other.key == self.key


@byte_cached(SDF_CACHE_BYTES)
def _cached_sdf(keyed: _Keyed, refine: int) -> SignedDistanceField:
    return build_sdf(keyed.maze, refine=refine)


def cached_sdf(maze: Maze, *, refine: int = 1) -> SignedDistanceField:
    """``build_sdf`` with a per-maze cache (a field costs tens to hundreds of ms)."""
    return _cached_sdf(_Keyed(maze), refine)
