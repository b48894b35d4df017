"""The maze seen from above: walls as image tiles on the z = 0 plane, a metre grid and a scale
bar, plus the pointer plumbing that turns clicks and drags on the maze into world points.

The texture is cut into tiles of ``TILE_PX`` pixels (``tile_cells``) so an edit re-encodes
only the tiles it touched: a 256 px tile encodes in ~2 ms, a 1024 px one in ~50 ms, and a
live re-plan waits for the stroke's tiles (the texture is at most 2048 px, so at most 64
tiles). Cells are upscaled by a small integer factor so walls stay crisp under the texture
filter.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import viser

from . import style

log = logging.getLogger(__name__)

TILE_PX = 256  # a tile's side in texture pixels
MAX_TEXTURE_SIDE = 2048
_LUT = np.array([style.FREE, style.WALL], dtype=np.uint8)

XY = tuple[float, float]


def texture_factor(shape: tuple[int, int]) -> int:
    """Pixels per cell: the largest integer (1..8) keeping the texture within 2048 px."""
    return int(max(1, min(8, MAX_TEXTURE_SIDE // max(shape))))


def tile_texture(blocked: np.ndarray, factor: int) -> np.ndarray:
    """``(h, w)`` bool cells (text order) to an ``(h*f, w*f, 3)`` uint8 image, walls dark.

    viser draws image row 0 at the node's -y edge, so the rows are flipped: text row 0 (north)
    ends up at +y.
    """
    img = _LUT[np.asarray(blocked, dtype=np.uint8)[::-1]]
    if factor > 1:
        img = np.repeat(np.repeat(img, factor, axis=0), factor, axis=1)
    return img


@dataclass(frozen=True)
class Tile:
    row0: int
    row1: int
    col0: int
    col1: int

    @property
    def key(self) -> str:
        return f"r{self.row0}c{self.col0}"


def tile_cells(shape: tuple[int, int]) -> int:
    """A tile's side in cells: ``TILE_PX`` pixels at the maze's texture factor (a texture
    within twice that is one tile: it encodes in a few ms)."""
    factor = texture_factor(shape)
    if max(shape) * factor <= 2 * TILE_PX:
        return max(shape)
    return max(1, TILE_PX // factor)


def tiles_for(shape: tuple[int, int], tile: int | None = None) -> list[Tile]:
    h, w = shape
    tile = tile_cells(shape) if tile is None else tile
    return [
        Tile(r, min(r + tile, h), c, min(c + tile, w))
        for r in range(0, h, tile)
        for c in range(0, w, tile)
    ]


def ray_to_ground(origin: tuple[float, float, float], direction: tuple[float, float, float]):
    """Where a ray meets the z = 0 plane, or ``None`` if it never does."""
    oz, dz = float(origin[2]), float(direction[2])
    if abs(dz) < 1e-12:
        return None
    t = -oz / dz
    if t < 0:
        return None
    return (float(origin[0]) + t * float(direction[0]), float(origin[1]) + t * float(direction[1]))


def nice_length(span: float) -> float:
    """A round length (1, 2 or 5 times a power of ten) near a fifth of ``span``."""
    target = max(span / 5.0, 1e-9)
    base = 10 ** math.floor(math.log10(target))
    for m in (1, 2, 5, 10):
        if m * base >= target * 0.7:
            return m * base
    return 10 * base


class MazeView:
    """Draws a grid of cells and reports pointer gestures on it as world points.

    ``on_click(xy)``, ``on_stroke(phase, xy)`` (plain drag) and ``on_rect(phase, a, b)``
    (shift-drag) are called from viser's event loop; keep them cheap.
    """

    def __init__(
        self,
        scene: viser.SceneApi,
        *,
        camera: Callable[[], np.ndarray | None] | None = None,
        on_click: Callable[[XY], None] | None = None,
        on_stroke: Callable[[str, XY], None] | None = None,
        on_rect: Callable[[str, XY, XY], None] | None = None,
    ) -> None:
        self.scene = scene
        self.camera = camera
        self.on_click = on_click
        self.on_stroke = on_stroke
        self.on_rect = on_rect
        self.shape: tuple[int, int] = (0, 0)
        self.resolution = 1.0
        self.factor = 1
        self.tiles: dict[str, viser.ImageHandle] = {}
        self._tile_list: list[Tile] = []
        self._rect_start: XY | None = None
        self.grid: viser.GridHandle | None = None
        self.scale_bar: viser.LineSegmentsHandle | None = None
        self.scale_label: viser.LabelHandle | None = None
        # a scene-wide click, not a per-tile one: clickable nodes get a hover outline
        scene.on_click()(self._clicked)
        self.rect_preview = scene.add_line_segments(
            "/maze_rect", style.EMPTY_SEGMENTS, style.BRUSH, thickness=2.0,
            thickness_units="screen", visible=False,
        )

    # ---------------------------------------------------------------- drawing
    @property
    def extent(self) -> tuple[float, float]:
        return self.shape[1] * self.resolution, self.shape[0] * self.resolution

    def show(self, blocked: np.ndarray, resolution: float) -> None:
        """Draw a new grid (any shape), replacing the old tiles."""
        for handle in self.tiles.values():
            handle.remove()
        self.tiles.clear()
        self.shape = tuple(blocked.shape)  # type: ignore[assignment]
        self.resolution = float(resolution)
        self.factor = texture_factor(self.shape)
        self._tile_list = tiles_for(self.shape)
        for tile in self._tile_list:
            self.tiles[tile.key] = self._add_tile(tile, blocked)
        self._draw_grid()

    def set_cells_visible(self, visible: bool) -> None:
        """Show or hide the cells' tiles and the metre grid (a chart's picture covers them);
        the scale bar stays."""
        for handle in (*self.tiles.values(), self.grid):
            if handle is not None:
                handle.visible = visible

    def refresh(self, blocked: np.ndarray, rows: slice, cols: slice) -> int:
        """Re-encode the tiles overlapping ``blocked[rows, cols]``; returns how many."""
        r0, r1 = rows.start or 0, rows.stop if rows.stop is not None else self.shape[0]
        c0, c1 = cols.start or 0, cols.stop if cols.stop is not None else self.shape[1]
        n = 0
        for tile in self._tile_list:
            if tile.row0 < r1 and r0 < tile.row1 and tile.col0 < c1 and c0 < tile.col1:
                sub = blocked[tile.row0 : tile.row1, tile.col0 : tile.col1]
                self.tiles[tile.key].image = tile_texture(sub, self.factor)
                n += 1
        return n

    def _add_tile(self, tile: Tile, blocked: np.ndarray) -> viser.ImageHandle:
        res, h = self.resolution, self.shape[0]
        width = (tile.col1 - tile.col0) * res
        height = (tile.row1 - tile.row0) * res
        cx = tile.col0 * res + width / 2
        cy = (h - tile.row1) * res + height / 2
        sub = blocked[tile.row0 : tile.row1, tile.col0 : tile.col1]
        handle = self.scene.add_image(
            f"/maze/{tile.key}", tile_texture(sub, self.factor), width, height,
            format="png", cast_shadow=False, receive_shadow=False, position=(cx, cy, 0.0),
        )
        handle.on_drag("left")(self._dragged)
        handle.on_drag("left", modifier="shift")(self._rect_dragged)
        return handle

    def _draw_grid(self) -> None:
        w, h = self.extent
        span = max(w, h)
        cell = nice_length(span) / 2
        if self.grid is not None:
            self.grid.remove()
        self.grid = self.scene.add_grid(
            "/maze_grid", width=w, height=h, plane="xy", cell_size=cell,
            section_size=cell * 2, cell_color=style.GRID, section_color=(170, 178, 192),
            cell_thickness=0.6, section_thickness=1.0, fade_distance=10 * span,
            shadow_opacity=0.0, position=(w / 2, h / 2, style.Z_GRID),
        )
        bar = nice_length(span)
        y = -0.04 * span
        pts = np.array(
            [[[0, y, 0], [bar, y, 0]], [[0, y - 0.01 * span, 0], [0, y + 0.01 * span, 0]],
             [[bar, y - 0.01 * span, 0], [bar, y + 0.01 * span, 0]]],
            dtype=np.float32,
        )  # fmt: skip
        if self.scale_bar is None:
            self.scale_bar = self.scene.add_line_segments(
                "/scale_bar", pts, (30, 30, 30), thickness=3.0, thickness_units="screen"
            )
            self.scale_label = self.scene.add_label(
                "/scale_bar/label", "", position=(0, 0, 0), anchor="top-center"
            )
        self.scale_bar.points = pts
        assert self.scale_label is not None
        self.scale_label.text = f"{bar:g} m   (grid {cell:g} m)"
        self.scale_label.position = (bar / 2, y - 0.015 * span, 0.0)

    # ---------------------------------------------------------------- pointer
    def world_point(self, point: tuple[float, float, float]) -> XY:
        """A drag point (on the camera-aligned plane) projected to the ground along the
        camera ray, so a tilted view still paints under the cursor."""
        cam = self.camera() if self.camera is not None else None
        if cam is not None and cam[2] > point[2] + 1e-6:
            hit = ray_to_ground(tuple(cam), tuple(np.asarray(point) - cam))
            if hit is not None:
                return hit
        return float(point[0]), float(point[1])

    def _clicked(self, event: viser.SceneClickEvent) -> None:
        hit = ray_to_ground(event.ray_origin, event.ray_direction)
        if hit is not None and self.on_click is not None:
            self.on_click(hit)

    async def _dragged(self, event: viser.SceneNodeDragEvent) -> None:
        if self.on_stroke is not None:
            self.on_stroke(event.phase, self.world_point(event.end_position))

    async def _rect_dragged(self, event: viser.SceneNodeDragEvent) -> None:
        if event.phase == "start" or self._rect_start is None:
            self._rect_start = self.world_point(event.start_position)
        a, b = self._rect_start, self.world_point(event.end_position)
        if event.phase == "end":
            self._rect_start = None
            self.rect_preview.visible = False
        else:
            self.show_rect(a, b)
        if self.on_rect is not None:
            self.on_rect(event.phase, a, b)

    def show_rect(self, a: XY, b: XY) -> None:
        x0, x1 = sorted((a[0], b[0]))
        y0, y1 = sorted((a[1], b[1]))
        z = style.Z_MARKER
        corners = [(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)]
        self.rect_preview.points = style.polyline_segments(np.array(corners), z)
        self.rect_preview.visible = True
