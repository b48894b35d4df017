"""A chart drawn as a chart is drawn, as one RGB picture of a world's window (not for
navigation): land tan, depth areas in bands of their ``DRVAL1`` - ``DRVAL2`` from shallow
(light blue) to deep (darker blue), drying areas green, the depths too shallow for the
vessel hatched red, hazard areas and lines (obstructions, wrecks, shoreline constructions,
bridges, overhead cables...) in their colours, and the area outside the cell's coverage
grey; plus the hazard points (rocks, wrecks, obstructions, piles...) and the coverage edge as
plain arrays, for a viewer to draw over the picture. A GIS layer (``gis_picture``) has no
depths and no coverage: its areas are land, its lines and points obstacles, the rest water.

Pure numpy and rasterio in the window's local metric frame (``Window``: x east, y north,
metres from its south-west corner); it knows nothing of any viewer. Image row 0 is the north
edge, as in :class:`planner.world.maze.Maze`.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np
import shapely
from rasterio import features

from planner.world.charts import hazards as hz
from planner.world.charts.frame import Window
from planner.world.charts.hazards import ChartVessel
from planner.world.charts.raster import grid_transform
from planner.world.charts.records import Record

Rgb = tuple[int, int, int]

MAX_PX = 2048  # the picture's longer side at most (pixels)
LAND: Rgb = (222, 200, 150)  # tan
DRYING: Rgb = (163, 196, 140)  # intertidal: DRVAL1 < 0
SHALLOW: Rgb = (214, 236, 252)  # the shallowest band ...
DEEP: Rgb = (66, 122, 186)  # ... to the deepest
DEEP_FROM_M = 30.0  # depths from here on are DEEP
NO_DEPTH: Rgb = (236, 239, 242)  # covered water without a depth area
OUTSIDE: Rgb = (190, 190, 190)  # outside the cell's coverage
UNSAFE: Rgb = (205, 45, 45)  # the hatch over depths too shallow for the vessel
HATCH_PX = 9  # the hatch's least period (pixels), one in three of them red ...
HATCH_PER_SIDE = 90  # ... and at most this many periods across the picture's longer side
HATCH_KEEP = 0.7  # of the red in a stripe (the rest: the band under it)
HAZARD_AREA: Rgb = (120, 40, 130)  # obstruction and wreck areas, pontoons, hulks...
CONSTRUCTION: Rgb = (95, 80, 70)  # shoreline constructions, dykes, causeways
OVERHEAD: Rgb = (220, 0, 150)  # bridges and overhead cables
COVERAGE_EDGE: Rgb = (60, 60, 60)
WATER: Rgb = (200, 224, 244)  # a GIS layer's water: no depths known

# hazard points: class -> (legend label, colour)
POINT_CLASSES: dict[str, tuple[str, Rgb]] = {
    "UWTROC": ("rock", (150, 75, 0)),
    "WRECKS": ("wreck", (20, 20, 20)),
    "OBSTRN": ("obstruction", (170, 0, 170)),
    "PILPNT": ("pile", (90, 90, 90)),
}
OTHER_POINT = ("other hazard point", (110, 80, 40))  # moorings, pylons, land points...
SAFE_POINT_KEEP = 0.35  # a sounded point deep enough for the vessel: faded this much


@dataclass(frozen=True)
class LegendEntry:
    """One legend line: what it is, its colour and how it is drawn (``area``, ``hatch``,
    ``line``, ``point``)."""

    label: str
    colour: Rgb
    kind: str = "area"


@dataclass(frozen=True)
class ChartPicture:
    """``image``: ``(H, W, 3)`` uint8, row 0 north, covering ``extent`` (``(width_m,
    height_m)`` from the local ``(0, 0)``) at ``pixel`` metres per pixel; ``points``:
    ``(N, 2)`` metres, the hazard points with their ``point_colours`` ``(N, 3)`` uint8 and
    ``point_classes``; ``edge``: ``(M, 2, 2)`` metres, the coverage edge as segments;
    ``legend``: what the colours mean (only what the window shows)."""

    image: np.ndarray
    extent: tuple[float, float]
    pixel: float
    points: np.ndarray
    point_colours: np.ndarray
    point_classes: np.ndarray
    edge: np.ndarray
    legend: tuple[LegendEntry, ...]

    def colour_at(self, xy: Sequence[float]) -> Rgb:
        """The picture's colour at a local point (metres)."""
        h, w = self.image.shape[:2]
        col = int(np.clip(math.floor(xy[0] / self.pixel), 0, w - 1))
        row = int(np.clip(h - 1 - math.floor(xy[1] / self.pixel), 0, h - 1))
        return tuple(int(c) for c in self.image[row, col])  # type: ignore[return-value]


def hatch_colour(base: np.ndarray) -> np.ndarray:
    """The unsafe hatch's stripes over ``base`` colours (``(..., 3)`` uint8): mostly
    :data:`UNSAFE`, the band below showing through."""
    return np.round(HATCH_KEEP * np.asarray(UNSAFE, float)
                    + (1 - HATCH_KEEP) * np.asarray(base, float)).astype(np.uint8)


def depth_colour(depth: float) -> Rgb:
    """The blue of a depth band starting at ``depth`` m: :data:`SHALLOW` at 0 m to
    :data:`DEEP` from :data:`DEEP_FROM_M` (log scale), the same in every window."""
    t = min(1.0, math.log1p(max(depth, 0.0)) / math.log1p(DEEP_FROM_M))
    lo, hi = np.array(SHALLOW, float), np.array(DEEP, float)
    return tuple(int(round(v)) for v in lo + (hi - lo) * t)  # type: ignore[return-value]


@dataclass(frozen=True)
class DepthBand:
    """The depth areas from ``lo`` m (their ``DRVAL1``; a dredged area's falls in the band
    of the depth area contour below it) to ``hi`` m (the next band's, ``None``: deepest)."""

    lo: float
    hi: float | None

    @property
    def label(self) -> str:
        return f"{self.lo:g} - {self.hi:g} m" if self.hi is not None else f"over {self.lo:g} m"

    @property
    def colour(self) -> Rgb:
        return depth_colour(self.lo)

    def holds(self, record: Record) -> bool:
        d = record.value("DRVAL1")
        return d is not None and d >= self.lo and (self.hi is None or d < self.hi)


def depth_bands(records: Iterable[Record]) -> list[DepthBand]:
    """The bands of the depth areas (``DEPARE``'s ``DRVAL1`` values, 0 m and deeper),
    shallowest first."""
    records = list(records)
    starts = sorted({r.value("DRVAL1") for r in records if r.cls == "DEPARE"
                     and r.value("DRVAL1") is not None and r.value("DRVAL1") >= 0})
    if not starts and any((r.value("DRVAL1") or -1) >= 0 for r in records):
        starts = [0.0]  # dredged areas alone
    return [DepthBand(lo, starts[i + 1] if i + 1 < len(starts) else None)
            for i, lo in enumerate(starts)]


def _pixel(window: Window, max_px: int) -> float:
    w, h = window.extent
    return max(window.resolution / 4.0, max(w, h) / max_px)


def _local(records: list[Record], window: Window, margin: float) -> list[tuple[Record, object]]:
    """The records near the window with their geometry in its local frame, clipped."""
    box = shapely.box(*window.geo_bounds(margin))
    near = [r for r in records if r.geometry.intersects(box)]
    if not near:
        return []
    geoms = window.project(np.array([r.geometry for r in near], dtype=object))
    bad = ~shapely.is_valid(geoms)
    if bad.any():
        geoms[bad] = shapely.make_valid(geoms[bad])
    geoms = shapely.intersection(geoms, window.clip_rect(margin))
    return [(r, g) for r, g in zip(near, geoms) if not g.is_empty]


def _is_area(g) -> bool:
    return g.geom_type in ("Polygon", "MultiPolygon") or (
        g.geom_type == "GeometryCollection"
        and any(p.geom_type == "Polygon" for p in shapely.get_parts(g)))


def _is_point(g) -> bool:
    return g.geom_type in ("Point", "MultiPoint")


def _burn(shapes: Iterable[tuple[object, int]], shape: tuple[int, int], pixel: float,
          out: np.ndarray, *, all_touched: bool = False) -> None:
    shapes = [(g, v) for g, v in shapes if not g.is_empty]
    if shapes:
        features.rasterize(shapes, out=out, transform=grid_transform(shape[0], pixel),
                           all_touched=all_touched)


class _Canvas:
    """A picture being painted in palette codes, in painter's order (each :meth:`paint`
    overwrites what was painted before it), with the legend of what was painted."""

    def __init__(self, window: Window, max_px: int, background: Rgb) -> None:
        self.pixel = _pixel(window, max_px)
        self.extent = window.extent
        w_m, h_m = self.extent
        self.shape = (max(1, math.ceil(h_m / self.pixel)), max(1, math.ceil(w_m / self.pixel)))
        self.palette: list[Rgb] = [background]
        self.legend: list[LegendEntry] = []
        self.codes = np.zeros(self.shape, dtype=np.uint16)

    def paint(self, label: str, colour: Rgb, geoms: list, *, kind: str = "area",
              all_touched: bool = False) -> int:
        """Paint ``geoms`` (local metres) in ``colour`` under the legend's ``label``; its
        palette code (``-1``: nothing to paint)."""
        if not geoms:
            return -1
        self.palette.append(colour)
        self.legend.append(LegendEntry(label, colour, kind))
        _burn(((g, len(self.palette) - 1) for g in geoms), self.shape, self.pixel, self.codes,
              all_touched=all_touched)
        return len(self.palette) - 1

    def image(self) -> np.ndarray:
        return np.array(self.palette, dtype=np.uint8)[self.codes]


def chart_picture(records: Sequence[Record], window: Window, vessel: ChartVessel, *,
                  max_px: int = MAX_PX) -> ChartPicture:
    """Draw ``records`` (a cell's, WGS84: ``planner.world.charts.s57.read_s57(...).records``)
    over ``window`` for ``vessel`` at a display resolution (the longer side at most
    ``max_px`` pixels, never finer than a quarter of the window's cell). Classes the chart
    rules do not know (a GIS layer's) are drawn as land."""
    canvas = _Canvas(window, max_px, NO_DEPTH)
    pixel, shape, paint, legend = canvas.pixel, canvas.shape, canvas.paint, canvas.legend
    w_m, h_m = canvas.extent
    local = _local(list(records), window, margin=2 * pixel)

    depth = [(r, g) for r, g in local if r.cls in hz.DEPTH_AREAS and _is_area(g)]
    water = {0}  # the codes the hatch may cover: depths, not what is drawn over them
    water.add(paint("depth unknown", NO_DEPTH,
                    [g for r, g in depth if r.value("DRVAL1") is None]))
    water.add(paint("drying (below 0 m)", DRYING,
                    [g for r, g in depth if (r.value("DRVAL1") or 0) < 0]))
    for band in depth_bands([r for r, _ in depth]):
        water.add(paint(band.label, band.colour, [g for r, g in depth if band.holds(r)]))
    unsafe = np.zeros(shape, dtype=np.uint8)
    _burn(((g, 1) for r, g in depth if hz.is_hazard(r, vessel)), shape, pixel, unsafe)

    known = set(hz.HAZARD_CLASSES)
    land = [g for r, g in local if r.cls == "LNDARE" or r.cls not in known]
    paint("land", LAND, [g for g in land if _is_area(g)])
    areas = [g for r, g in local if r.cls in hz.ALWAYS + hz.SOUNDED and r.cls != "LNDARE"
             and _is_area(g) and r.cls not in ("SLCONS", "DYKCON", "CAUSWY")]
    paint("obstruction, wreck, pontoon... (area)", HAZARD_AREA, areas)
    built = [g for r, g in local if r.cls in ("SLCONS", "DYKCON", "CAUSWY", "DAMCON", "GATCON")
             and not _is_point(g)]
    paint("shoreline construction", CONSTRUCTION, built, kind="line", all_touched=True)
    overhead = [g for r, g in local if r.cls in hz.OVERHEAD and not _is_point(g)]
    paint("bridge, overhead cable", OVERHEAD, overhead, kind="line", all_touched=True)

    covered = shapely.union_all(np.array(
        [g for r, g in local if r.cls == hz.COVERAGE and r.value("CATCOV") == 1
         and _is_area(g)] or [shapely.Polygon()], dtype=object))
    rect = shapely.box(0.0, 0.0, w_m, h_m)
    outside = shapely.difference(rect, covered)
    paint("outside the chart's coverage", OUTSIDE,
          [] if outside.is_empty or outside.area < pixel * pixel else [outside])

    codes = canvas.codes
    image = canvas.image()
    if unsafe.any():
        rows, cols = np.indices(shape)
        period = max(HATCH_PX, max(shape) // HATCH_PER_SIDE)  # seen whole in a fitted view
        stripe = ((rows + cols) % period) < max(1, period // 3)
        mark = stripe & unsafe.astype(bool) & np.isin(codes, sorted(water))
        image[mark] = hatch_colour(image[mark])
        legend.append(LegendEntry(f"too shallow for the vessel (under {vessel.min_depth:g} "
                                  f"m: draft + under-keel clearance)", UNSAFE, "hatch"))

    points, colours, classes = _points(local, vessel, legend)
    edge = _edge(covered, rect)
    if len(edge):
        legend.append(LegendEntry("coverage edge", COVERAGE_EDGE, "line"))
    return ChartPicture(image, (w_m, h_m), pixel, points, colours, classes, edge,
                        tuple(legend))


def gis_picture(records: Sequence[Record], window: Window, *,
                max_px: int = MAX_PX) -> ChartPicture:
    """Draw a GIS layer's ``records`` (``planner.world.charts.gis.read_gis(...).records``,
    WGS84; every feature a hazard) over ``window``: areas as land, lines as obstacle lines,
    points as hazard points, the rest as water. The layer has no depths (no bands, no hatch)
    and no coverage (no grey, no edge): the legend says so."""
    canvas = _Canvas(window, max_px, WATER)
    canvas.legend.append(LegendEntry("water (no depths: a GIS layer has none)", WATER))
    local = _local(list(records), window, margin=2 * canvas.pixel)
    layers = ", ".join(dict.fromkeys(r.cls for r, _ in local)) or "none"
    canvas.paint(f"land (layer {layers})", LAND, [g for _, g in local if _is_area(g)])
    canvas.paint("obstacle line", CONSTRUCTION,
                 [g for _, g in local if not _is_area(g) and not _is_point(g)], kind="line",
                 all_touched=True)
    points = [(p.x, p.y, r.cls) for r, g in local if _is_point(g)
              for p in shapely.get_parts(g)]
    if points:
        canvas.legend.append(LegendEntry("obstacle point", OTHER_POINT[1], "point"))
    return ChartPicture(canvas.image(), canvas.extent, canvas.pixel,
                        np.asarray([p[:2] for p in points], dtype=float).reshape(-1, 2),
                        np.tile(np.asarray(OTHER_POINT[1], np.uint8), (len(points), 1)),
                        np.asarray([p[2] for p in points], dtype=str), np.zeros((0, 2, 2)),
                        tuple(canvas.legend))


def _points(local: list[tuple[Record, object]], vessel: ChartVessel,
            legend: list[LegendEntry]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The hazard points: each class in its colour, a sounded one deep enough for the vessel
    faded."""
    xy, colours, classes = [], [], []
    for r, g in local:
        if r.cls not in hz.ALWAYS + hz.SOUNDED or not _is_point(g):
            continue
        label, colour = POINT_CLASSES.get(r.cls, OTHER_POINT)
        if not hz.is_hazard(r, vessel):
            colour = tuple(int(round(SAFE_POINT_KEEP * c + (1 - SAFE_POINT_KEEP) * 255))
                           for c in colour)  # type: ignore[assignment]
        for p in shapely.get_parts(g):
            xy.append((p.x, p.y))
            colours.append(colour)
            classes.append(r.cls)
    seen = {c for c in classes}
    for cls, (label, colour) in POINT_CLASSES.items():
        if cls in seen:
            legend.append(LegendEntry(label, colour, "point"))
    if seen - set(POINT_CLASSES):
        legend.append(LegendEntry(*OTHER_POINT, "point"))
    if any(c in hz.SOUNDED for c in seen):
        legend.append(LegendEntry("(faded: deep enough for the vessel)", (200, 200, 200),
                                  "point"))
    return (np.asarray(xy, dtype=float).reshape(-1, 2),
            np.asarray(colours, dtype=np.uint8).reshape(-1, 3),
            np.asarray(classes, dtype=str))


def _edge(covered, rect) -> np.ndarray:
    """The coverage boundary inside the window as ``(M, 2, 2)`` segments (metres)."""
    if covered.is_empty:
        return np.zeros((0, 2, 2))
    inside = shapely.intersection(shapely.boundary(covered), rect.buffer(-1e-6))
    segs = []
    for line in shapely.get_parts(inside):
        if line.geom_type != "LineString" or line.is_empty:
            continue
        c = np.asarray(line.coords)[:, :2]
        segs.append(np.stack([c[:-1], c[1:]], axis=1))
    return np.concatenate(segs) if segs else np.zeros((0, 2, 2))
