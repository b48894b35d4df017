"""Hazard geometries to an occupancy grid with rasterio, conservatively.

``rasterio.features.rasterize`` with ``all_touched=True`` marks every cell a geometry
touches (a polygon's interior and every cell its outline passes through, every cell along a
line, the cell holding a point), so the blocked cells hold every hazard: a disc that keeps
clear of the blocked cells keeps clear of the hazards. Row 0 is the north edge, as in
:class:`planner.world.maze.Maze`.

A window too large to rasterise whole is rasterised where it is needed: ``TileRaster``
burns any box of the grid on demand (the hazards that meet it, found with an STRtree, with
the box's own transform: the same cells as the whole grid's raster, tested bit for bit), and
``coarse_classes`` grades the whole window in blocks straight from the vectors: ``FREE``
(no hazard touches the block), ``MAYBE`` (an outline, a line or a point crosses it) or
``BLOCKED`` (inside a polygon: touched, and no outline crosses it).
"""

from __future__ import annotations

import numpy as np
import shapely
from affine import Affine
from rasterio import features

BLOCKED, MAYBE, FREE = 0, 1, 2  # as planner.world.coarse

Box = tuple[int, int, int, int]  # r0, r1, c0, c1: text-order rows (0 north), end exclusive


def grid_transform(height: int, resolution: float, box: Box | None = None):
    """The affine transform of a grid whose south-west corner is the local ``(0, 0)``; with
    ``box``, of that box of its cells."""
    r0, c0 = (0, 0) if box is None else (box[0], box[2])
    return Affine(resolution, 0.0, c0 * resolution, 0.0, -resolution,
                  (height - r0) * resolution)


def _parts(geoms: np.ndarray) -> np.ndarray:
    """The non-empty single parts of ``geoms`` (GeometryCollections from clipping burn
    part by part)."""
    geoms = np.asarray(geoms, dtype=object).reshape(-1)
    geoms = geoms[~(shapely.is_missing(geoms) | shapely.is_empty(geoms))]
    parts = shapely.get_parts(geoms)
    return parts[~shapely.is_empty(parts)]


def _burn(parts, shape: tuple[int, int], transform) -> np.ndarray:
    parts = list(parts)
    if not parts:
        return np.zeros(shape, dtype=bool)
    return features.rasterize(((g, 1) for g in parts), out_shape=shape, transform=transform,
                              all_touched=True, fill=0, dtype="uint8").astype(bool)


def rasterise(geoms: np.ndarray, width: int, height: int, resolution: float) -> np.ndarray:
    """``(height, width)`` bool grid, text order, true in every cell a geometry touches."""
    return _burn(_parts(geoms), (height, width), grid_transform(height, resolution))


class TileRaster:
    """The conservative raster of a ``width`` x ``height`` grid of ``resolution`` (m) cells,
    burned box by box on demand (``grid``); nothing of the whole grid is ever allocated."""

    def __init__(self, geoms: np.ndarray, width: int, height: int, resolution: float) -> None:
        self.parts = _parts(geoms)
        self.width, self.height, self.resolution = int(width), int(height), float(resolution)
        self.tree = shapely.STRtree(self.parts)

    def grid(self, box: Box) -> np.ndarray:
        """``(r1 - r0, c1 - c0)`` bool cells ``box`` (text-order rows) of the raster."""
        r0, r1, c0, c1 = box
        if not (0 <= r0 < r1 <= self.height and 0 <= c0 < c1 <= self.width):
            raise ValueError(f"box {box} is not inside the {self.width} x {self.height} grid")
        res = self.resolution
        eps = 1e-6 * res  # a hazard that only touches the box's edge burns its edge cells
        rect = shapely.box(c0 * res - eps, (self.height - r1) * res - eps,
                           c1 * res + eps, (self.height - r0) * res + eps)
        hits = self.tree.query(rect, predicate="intersects")
        return _burn(self.parts[np.sort(hits)], (r1 - r0, c1 - c0),
                     grid_transform(self.height, res, box))

    def whole(self) -> np.ndarray:
        """The whole grid (as :func:`rasterise`)."""
        return self.grid((0, self.height, 0, self.width))


def _outlines(parts: np.ndarray) -> np.ndarray:
    """Every polygon's rings as lines, with the lines and points as they are."""
    polygon = shapely.get_type_id(parts) == 3
    rings = shapely.get_rings(parts[polygon]) if polygon.any() else np.empty(0, dtype=object)
    return np.concatenate([rings, parts[~polygon]])


def coarse_classes(geoms: np.ndarray, width: int, height: int, resolution: float,
                   factor: int) -> np.ndarray:
    """``[row, col]`` (text order, row 0 north) uint8 class of each ``factor`` x ``factor``
    block of a ``width`` x ``height`` grid, from the vectors at the block's size: ``FREE``
    where no hazard touches the block, ``BLOCKED`` where one does and no outline, line or
    point crosses it (the block lies inside a polygon: every fine cell is blocked), else
    ``MAYBE``. The blocks run from the grid's south-west corner (the local ``(0, 0)``); the
    north row and east column may reach beyond the grid."""
    parts = _parts(geoms)
    hc, wc = -(-height // factor), -(-width // factor)
    cell = factor * resolution
    transform = Affine(cell, 0.0, 0.0, 0.0, -cell, hc * cell)
    touched = _burn(parts, (hc, wc), transform)
    crossed = _burn(_outlines(parts), (hc, wc), transform)
    return np.where(~touched, FREE, np.where(crossed, MAYBE, BLOCKED)).astype(np.uint8)


def cell_polygons(mask: np.ndarray, resolution: float) -> np.ndarray:
    """The true cells of a text-order mask as polygons in the local frame (runs of cells
    merged by rasterio's ``shapes``)."""
    mask = np.ascontiguousarray(mask, dtype=np.uint8)
    if not mask.any():
        return np.empty(0, dtype=object)
    shapes = features.shapes(mask, mask=mask.astype(bool),
                             transform=grid_transform(mask.shape[0], resolution))
    out = np.empty(0, dtype=object)
    geoms = [shapely.geometry.shape(s) for s, _ in shapes]
    if geoms:
        out = np.empty(len(geoms), dtype=object)
        out[:] = geoms
    return out
