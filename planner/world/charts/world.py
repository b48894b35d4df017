"""A chart as a world to plan in: the raster :class:`Maze` (with its geo ``origin``), the
hazards as vectors in the same metric frame, the provenance, and the checks on them.

A window of more than ``WHOLE_CELLS`` cells is never rasterised whole: its world keeps the
coarse classes of its blocks (``raster.coarse_classes``, from the vectors) and burns fine
cells on demand (``raster.TileRaster``: the endpoint checks read a patch round each point);
a plan cuts the corridor's window out of it (:meth:`ChartWorld.cut`, a world of its own
frame, within the work budget) as ``planner.charts_mission.chart_problem`` decides.

``load_chart(path, vessel=..., bbox=..., resolution=...)`` reads an S-57 cell (``.000``), a
GIS layer (``.geojson``, ``.json``, ``.gpkg``, ``.shp``... anything OGR reads) or a nav2 map
(``.yaml``), selects the hazards for the vessel, projects them to the window's local frame,
clips them to the window (plus a margin, so every distance under it is exact) and rasterises
them conservatively. Not for navigation.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import ClassVar

import numpy as np
import shapely

from planner.core.errors import BudgetError
from planner.world import budget
from planner.world.charts import hazards as hz
from planner.world.charts.errors import ChartError
from planner.world.charts.frame import DEFAULT_RESOLUTION, Window
from planner.world.charts.hazards import ChartVessel, Hazards
from planner.world.charts.raster import TileRaster, cell_polygons, coarse_classes, rasterise
from planner.world.charts.records import Record
from planner.world.charts.verify import VectorVerifier
from planner.world.maze import MAX_CELLS, Maze

NOT_FOR_NAVIGATION = "NOT FOR NAVIGATION"
NAV2_SUFFIXES = (".yaml", ".yml")
WHOLE_CELLS = MAX_CELLS  # windows up to this are rasterised whole, as any maze of this size
COARSE_BLOCKS = 262_144  # a large window's coarse blocks, about (a march of them: ~0.1 s)
CHECKER_CELLS = 1_000_000  # rasters up to this are checked whole (its tables: ~50 ms)
PATCH_HALF = 1024  # cells: how far round a point a large window looks for navigable water


@dataclass(frozen=True, eq=False)
class CorridorMaze(Maze):
    """The raster of a corridor's window: a maze of up to the work budget's cells (the
    engine's tables over it stay within ``budget.MAX_WORK_CELLS``)."""

    max_cells: ClassVar[int] = budget.MAX_WORK_CELLS


@dataclass(frozen=True, eq=False)
class Source:
    """What a window is cut from: the source's records, name and provenance, and how its
    hazards are chosen (``coverage``: the gaps in an ENC cell's coverage are hazards;
    ``gis``: every feature is one)."""

    name: str
    records: tuple[Record, ...]
    provenance: dict
    coverage: bool
    gis: bool


@dataclass(frozen=True)
class Coarse:
    """A large window's blocks of ``factor`` x ``factor`` fine cells from its south-west
    corner: ``classes`` ``[iy, ix]`` (iy = 0 south; ``raster.FREE`` / ``MAYBE`` /
    ``BLOCKED``), blocks of side ``cell`` (m)."""

    factor: int
    cell: float
    classes: np.ndarray


@dataclass(frozen=True)
class Water:
    """The nearest navigable water to a point: where (local metres, and lat/lon when the
    world is geo-referenced) and how far."""

    point: tuple[float, float]
    distance: float
    lat_lon: tuple[float, float] | None


@dataclass(frozen=True, eq=False)
class ChartWorld:
    """A chart cut to a window. ``grid``: the conservative raster (blocked wherever a hazard
    touches a cell; ``origin`` set for geo sources, so every export works), ``None`` for a
    window too large to rasterise whole (``coarse`` then grades its blocks); ``hazards``:
    the vector hazards in the window's metric frame; ``provenance``: where the chart comes
    from (cell, edition, update, issue date, scale...); ``window``: the bbox and frame
    (``None`` for a nav2 map, which is not geo-referenced); ``timings``: seconds per stage;
    ``source``: what sub-windows are cut from (geo sources)."""

    grid: Maze | None
    hazards: Hazards
    provenance: dict
    vessel: ChartVessel
    window: Window | None
    timings: dict = field(default_factory=dict)
    source: Source | None = field(default=None, repr=False)
    coarse: Coarse | None = field(default=None, repr=False)

    @property
    def radius(self) -> float:
        return self.vessel.radius

    @property
    def whole(self) -> bool:
        """Whether the window's raster exists whole (``maze``)."""
        return self.grid is not None

    @property
    def maze(self) -> Maze:
        """The whole raster; for a window too large to rasterise whole a ``BudgetError`` at
        ``bbox`` (what needs the whole raster, such as the API's simulate and export on the
        window, is refused; ``planner.charts_mission`` plans in the corridor's window)."""
        if self.grid is None:
            w = self.window
            raise BudgetError("bbox", f"the window is {w.width} x {w.height} cells at "
                              f"{w.resolution:g} m, over the {WHOLE_CELLS / 1e6:g} M cells "
                              "rasterised whole: only a plan runs on it (in the window of "
                              "the route's corridor)")
        return self.grid

    @property
    def size(self) -> tuple[int, int]:
        """``(width, height)`` of the raster in cells."""
        if self.grid is not None:
            return self.grid.width, self.grid.height
        return self.window.width, self.window.height

    @property
    def resolution(self) -> float:
        return self.grid.resolution if self.grid is not None else self.window.resolution

    @property
    def extent(self) -> tuple[float, float]:
        """``(width_m, height_m)`` of the raster."""
        w, h = self.size
        return w * self.resolution, h * self.resolution

    @cached_property
    def raster(self) -> TileRaster:
        """The fine raster, burned on demand."""
        w, h = self.size
        return TileRaster(self.hazards.geoms, w, h, self.resolution)

    def load_seconds(self) -> float:
        """What loading this world took (s: read, hazards, raster), once: the first mission
        planned on it counts them in its total, a later one (a cached world) does not."""
        if self.timings.get("counted"):
            return 0.0
        self.timings["counted"] = True
        return sum(self.timings.get(k, 0.0) for k in ("read_s", "hazards_s", "rasterise_s"))

    def cut(self, x0: float, y0: float, x1: float, y1: float) -> ChartWorld:
        """The world of the window (a frame of its own) holding this one's local rectangle
        ``x0, y0, x1, y1`` (m), rasterised whole: a ``BudgetError`` at ``bbox`` when the
        engine's tables over it would be over the work budget."""
        if self.source is None or self.window is None:
            raise ChartError(f"{self.provenance.get('source', 'this chart')} has no "
                             "geo-referenced source to cut a window from")
        sub = self.window.sub(x0, y0, x1, y1)
        cells = budget.padded_cells(sub.width, sub.height, sub.resolution, self.radius)
        if cells > budget.MAX_WORK_CELLS:
            raise BudgetError("bbox", f"the route's corridor needs a window of "
                              f"{sub.width * sub.resolution / 1e3:.1f} x "
                              f"{sub.height * sub.resolution / 1e3:.1f} km: at "
                              f"{sub.resolution:g} m per cell its tables are {cells / 1e6:.1f} "
                              f"M cells, over the limit of {budget.MAX_WORK_CELLS / 1e6:g} M; "
                              "cut a smaller bbox, nearer endpoints or a coarser resolution")
        return _cut(self.source, self.vessel, sub, whole=True)

    # ------------------------------------------------------------------ frames
    def _geo(self) -> Window:
        if self.window is None:
            raise ChartError(f"{self.maze.name} is not geo-referenced (a nav2 map): it has no "
                             "latitude and longitude")
        return self.window

    def to_local(self, lat_lon: np.ndarray) -> np.ndarray:
        """``(N, 2)`` ``[lat, lon]`` degrees to local ``(N, 2)`` metres."""
        return self._geo().to_local(lat_lon)

    def to_lat_lon(self, points: np.ndarray) -> np.ndarray:
        """Local ``(N, 2)`` metres to ``(N, 2)`` ``[lat, lon]`` degrees."""
        return self._geo().to_lat_lon(points)

    def describe_point(self, point: np.ndarray) -> str:
        """``(38.95123 N, 76.41234 W)``, or ``(x, y) m`` without a geo-reference."""
        p = np.asarray(point, dtype=float).reshape(2)
        if self.window is None:
            return f"({p[0]:.1f}, {p[1]:.1f}) m"
        lat, lon = self.to_lat_lon(p[None, :])[0]
        return (f"({abs(lat):.5f} {'N' if lat >= 0 else 'S'}, "
                f"{abs(lon):.5f} {'E' if lon >= 0 else 'W'})")

    # ------------------------------------------------------------------ checks
    @cached_property
    def verifier(self) -> VectorVerifier:
        """The vector clearance checker for the vessel's radius."""
        return VectorVerifier(self.hazards, self.radius)

    @cached_property
    def _raster_checker(self):
        from planner.world.collision import ClearanceChecker

        return ClearanceChecker(self.maze, self.radius)

    def _checker_for(self, points: np.ndarray):
        """``(checker, offset)``: a raster clearance checker that sees every cell within the
        radius of ``points`` ``(N, 2)`` and the offset (m) of its frame in this one: the
        whole raster's up to ``CHECKER_CELLS``, else a patch round the points (cut from the
        raster, or burned where there is none; its own edges lie beyond the radius, except
        where the window's are)."""
        if self.grid is not None and self.grid.blocked.size <= CHECKER_CELLS:
            return self._raster_checker, np.zeros(2)
        from planner.world.collision import ClearanceChecker

        (w, h), res = self.size, self.resolution
        k = int(math.ceil(self.radius / res)) + 2
        ix = np.clip(np.floor(points[:, 0] / res).astype(int), 0, w - 1)
        iy = np.clip(np.floor(points[:, 1] / res).astype(int), 0, h - 1)
        c0, c1 = max(int(ix.min()) - k, 0), min(int(ix.max()) + k + 1, w)
        s0, s1 = max(int(iy.min()) - k, 0), min(int(iy.max()) + k + 1, h)
        box = (h - s1, h - s0, c0, c1)
        cells = (self.grid.blocked[box[0] : box[1], box[2] : box[3]] if self.grid is not None
                 else self.raster.grid(box))
        patch = Maze(blocked=cells, resolution=res)
        return ClearanceChecker(patch, self.radius), np.array([c0 * res, s0 * res])

    def inside(self, points: np.ndarray) -> np.ndarray:
        """Whether local points ``(N, 2)`` lie in the window."""
        w, h = self.extent
        return ((points[:, 0] >= 0) & (points[:, 0] <= w) & (points[:, 1] >= 0)
                & (points[:, 1] <= h))

    def navigable(self, points: np.ndarray) -> np.ndarray:
        """Where the planner may put the vessel's centre: inside the map and at least the
        radius from every blocked cell and the map's edge (so from every hazard)."""
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        inside = self.inside(p)
        if not inside.any():
            return inside
        checker, offset = self._checker_for(p[inside])
        out = np.zeros(len(p), dtype=bool)
        out[inside] = checker.points_free(p[inside] - offset)
        return out

    def nearest_water(self, point: np.ndarray, *, max_distance: float | None = None
                      ) -> Water | None:
        """The nearest cell centre the planner may use (:meth:`navigable`), searched in
        growing squares round ``point``; ``None`` when there is none (within
        ``max_distance``, default the whole map)."""
        p = np.asarray(point, dtype=float).reshape(2)
        (width, height), res = self.size, self.resolution
        col = int(np.clip(math.floor(p[0] / res), 0, width - 1))
        iy = int(np.clip(math.floor(p[1] / res), 0, height - 1))
        limit = max(width, height) if self.whole else PATCH_HALF
        if max_distance is not None:
            limit = min(limit, int(math.ceil(max_distance / res)) + 1)
        half = 16
        while True:
            x0, x1 = max(0, col - half), min(width, col + half + 1)
            y0, y1 = max(0, iy - half), min(height, iy + half + 1)
            gx, gy = np.meshgrid((np.arange(x0, x1) + 0.5) * res, (np.arange(y0, y1) + 0.5) * res)
            centres = np.stack([gx.ravel(), gy.ravel()], axis=1)
            ok = self.navigable(centres)
            if ok.any():
                d = np.hypot(*(centres[ok] - p).T)
                k = int(np.argmin(d))
                whole = x0 == 0 and y0 == 0 and x1 == width and y1 == height
                # a centre outside the square may be nearer only beyond its inscribed circle
                if d[k] <= (half - 1) * res or whole:
                    if max_distance is not None and d[k] > max_distance:
                        return None
                    q = centres[ok][k]
                    ll = None
                    if self.window is not None:
                        lat, lon = self.to_lat_lon(q[None, :])[0]
                        ll = (float(lat), float(lon))
                    return Water((float(q[0]), float(q[1])), float(d[k]), ll)
            if (x0 == 0 and y0 == 0 and x1 == width and y1 == height) or half > limit:
                return None
            half *= 2

    def why_not_navigable(self, point: np.ndarray) -> str | None:
        """Why the vessel cannot be at ``point`` (``None`` when it can): on land, in water
        too shallow for the draft, outside the coverage, on or near a hazard, or off the
        map; named by what the vector hazards say first, the raster second."""
        p = np.asarray(point, dtype=float).reshape(2)
        w, h = self.extent
        if not (0 <= p[0] <= w and 0 <= p[1] <= h):
            return "is outside the world's window"
        inside = self.verifier.containing(p)
        classes = [c for c, _ in inside]
        for cls in ("LNDARE", hz.COVERAGE, *hz.ALWAYS, *hz.SOUNDED, *hz.OVERHEAD):
            if cls in classes:
                return f"is on {hz.DESCRIPTIONS.get(cls, cls)} ({cls})"
        for cls in hz.DEPTH_AREAS:
            if cls in classes:
                depths = [v for c, v in inside if c == cls]
                known = [v for v in depths if v is not None]
                depth = (f"charted depth {min(known):g} m" if known
                         else "charted depth unknown")
                return (f"is in water too shallow for the draft ({cls}: {depth}, the vessel "
                        f"needs {self.vessel.min_depth:g} m: draft {self.vessel.draft:g} + "
                        f"under-keel clearance {self.vessel.ukc:g})")
        for c in classes:  # GIS layers and nav2 cells
            return f"is on a hazard ({c})"
        cls, dist, _ = self.verifier.nearest_class(p)
        if cls is not None and dist < self.radius:
            return (f"is {dist:.1f} m from {hz.DESCRIPTIONS.get(cls, cls)} ({cls}), closer "
                    f"than the robot radius {self.radius:g} m")
        if not bool(self.navigable(p[None, :])[0]):
            checker, offset = self._checker_for(p[None, :])
            clearance = float(checker.clearance(p[None, :] - offset)[0])
            return (f"is {clearance:.1f} m from the nearest blocked cell of the "
                    f"{self.resolution:g} m raster, closer than the robot radius "
                    f"{self.radius:g} m")
        return None

    def check_endpoint(self, point: np.ndarray, name: str) -> None:
        """A ``ChartError`` saying why ``name`` (start or goal) cannot be at ``point`` and how
        far the nearest navigable water is; nothing when it can."""
        why = self.why_not_navigable(point)
        if why is None:
            return
        water = self.nearest_water(point)
        where = self.describe_point(point)
        if water is None:
            raise ChartError(f"{name} {where} {why}; there is no navigable water in the window "
                             f"for a robot radius of {self.radius:g} m")
        raise ChartError(f"{name} {where} {why}; the nearest navigable water is "
                         f"{water.distance:.0f} m away at "
                         f"{self.describe_point(np.array(water.point))}")

    def check_path(self, path: np.ndarray):
        """The path's exact clearance against the vector hazards (``verify.PathCheck``)."""
        return self.verifier.check_path(path)

    # ------------------------------------------------------------------ summary
    def hazard_counts(self) -> dict[str, int]:
        return self.hazards.counts(self._classes())

    def _classes(self) -> tuple[str, ...]:
        source = self.provenance.get("source")
        if source == "S-57 ENC":
            return hz.HAZARD_CLASSES
        return tuple(dict.fromkeys(str(c) for c in self.hazards.classes))


# ---------------------------------------------------------------------- loading
def _margin(vessel: ChartVessel, resolution: float) -> float:
    """How far beyond the grid hazards are kept: every distance under it is exact."""
    return max(100.0, 4.0 * vessel.radius, 4.0 * resolution)


def _window_hazards(records, vessel: ChartVessel, window: Window, *, coverage: bool,
                    gis: bool) -> Hazards:
    margin = _margin(vessel, window.resolution)
    geo_box = shapely.box(*window.geo_bounds(margin))
    near = [r for r in records if r.geometry.intersects(geo_box)]
    chosen = hz.gis_hazards(near) if gis else hz.select(near, vessel, coverage=False)
    rect = window.clip_rect(margin)
    geoms = window.project(chosen.geoms)
    invalid = ~shapely.is_valid(geoms)
    if invalid.any():
        geoms[invalid] = shapely.make_valid(geoms[invalid])
    local = Hazards(geoms, chosen.classes, chosen.values).map_geoms(
        lambda g: shapely.intersection(g, rect))
    if not coverage:
        return local
    cover = [r for r in near if r.cls == hz.COVERAGE and r.value("CATCOV") == 1]
    cover_local = window.project(np.array([r.geometry for r in cover], dtype=object))
    covered = (shapely.union_all(shapely.make_valid(cover_local)) if len(cover_local)
               else shapely.Polygon())
    gap = shapely.difference(rect, covered)
    parts = [g for g in shapely.get_parts(gap) if not g.is_empty and g.area > 0]
    if not parts:
        return local
    extra = Hazards.of(parts, [hz.COVERAGE] * len(parts), [np.nan] * len(parts))
    return Hazards(np.concatenate([local.geoms, extra.geoms]),
                   np.concatenate([local.classes, extra.classes]),
                   np.concatenate([local.values, extra.values]))


def coarse_factor(cells: int) -> int:
    """Fine cells per side of a large window's blocks: about ``COARSE_BLOCKS`` of them."""
    return max(2, math.ceil(math.sqrt(cells / COARSE_BLOCKS)))


def _cut(source: Source, vessel: ChartVessel, window: Window, *, whole: bool | None = None,
         timings: dict | None = None) -> ChartWorld:
    """The world of ``window`` from ``source``: its hazards, then the whole raster (a
    ``CorridorMaze`` past ``WHOLE_CELLS``) or, for a large window unless ``whole``, the
    coarse classes of its blocks."""
    timings = {} if timings is None else timings
    t0 = time.perf_counter()
    hazards = _window_hazards(source.records, vessel, window, coverage=source.coverage,
                              gis=source.gis)
    t1 = time.perf_counter()
    timings["hazards_s"] = t1 - t0
    w, h, res = window.width, window.height, window.resolution
    if whole is None:
        whole = window.cells <= WHOLE_CELLS
    grid = coarse = None
    if whole:
        meta = {"chart": source.provenance, "vessel": vessel.to_dict(),
                "bbox": list(window.bbox), "notice": NOT_FOR_NAVIGATION}
        kind = Maze if window.cells <= MAX_CELLS else CorridorMaze
        grid = kind(blocked=rasterise(hazards.geoms, w, h, res), resolution=res,
                    name=source.name, robot_radius=vessel.radius, meta=meta,
                    origin=window.origin)
    else:
        f = coarse_factor(window.cells)
        classes = coarse_classes(hazards.geoms, w, h, res, f)
        coarse = Coarse(f, f * res, np.ascontiguousarray(classes[::-1]))
    timings["rasterise_s"] = time.perf_counter() - t1
    return ChartWorld(grid, hazards, source.provenance, vessel, window, timings, source,
                      coarse)


def _check_inside(bbox, bounds, label: str) -> None:
    lon0, lat0, lon1, lat1 = bbox
    b0, b1, b2, b3 = bounds
    if lon1 <= b0 or lon0 >= b2 or lat1 <= b1 or lat0 >= b3:
        raise ChartError(f"bbox {lon0:g} {lat0:g} {lon1:g} {lat1:g} lies outside {label} "
                         f"({b0:.4f} {b1:.4f} {b2:.4f} {b3:.4f})")


def load_s57(path: str | Path, *, vessel: ChartVessel, bbox=None,
             resolution: float = DEFAULT_RESOLUTION) -> ChartWorld:
    """An ENC cell cut to ``bbox`` (default the cell's coverage) at ``resolution``."""
    from planner.world.charts.s57 import read_s57

    t0 = time.perf_counter()
    cell = read_s57(path)
    timings = {"read_s": time.perf_counter() - t0}
    bounds = cell.coverage_bounds()
    if bbox is not None:
        window = Window.of(bbox, resolution)
        _check_inside(window.bbox, bounds, f"the coverage of {cell.name}")
    else:
        window = Window.of(bounds, resolution)
    source = Source(cell.name, tuple(cell.records), cell.provenance, coverage=True, gis=False)
    return _cut(source, vessel, window, timings=timings)


def load_gis(path: str | Path, *, vessel: ChartVessel, layer=None, where: str | None = None,
             bbox=None, resolution: float = DEFAULT_RESOLUTION) -> ChartWorld:
    """A GIS layer of land or obstacle polygons (every feature a hazard) cut to ``bbox``
    (default the layer's bounds)."""
    from planner.world.charts.gis import read_gis

    t0 = time.perf_counter()
    source = read_gis(path, layer=layer, where=where)
    timings = {"read_s": time.perf_counter() - t0}
    bounds = source.bounds()
    if bbox is not None:
        window = Window.of(bbox, resolution)
        _check_inside(window.bbox, bounds, f"the features of {source.path.name}")
    else:
        if not (bounds[0] < bounds[2] and bounds[1] < bounds[3]):
            raise ChartError(f"{source.path.name}: its features span no area; give a bbox")
        window = Window.of(bounds, resolution)
    cut = Source(Path(path).stem, tuple(source.records), source.provenance, coverage=False,
                 gis=True)
    return _cut(cut, vessel, window, timings=timings)


def load_nav2(path: str | Path, *, vessel: ChartVessel) -> ChartWorld:
    """A nav2 map at its own resolution: occupied and unknown cells are the hazards (as
    polygons of cells, so the vector check is exact on them too)."""
    from planner.world.charts.nav2 import UNKNOWN, read_nav2

    t0 = time.perf_counter()
    m = read_nav2(path)
    timings = {"read_s": time.perf_counter() - t0}
    t1 = time.perf_counter()
    occupied = cell_polygons(m.blocked & (m.values != UNKNOWN), m.resolution)
    unknown = cell_polygons(m.values == UNKNOWN, m.resolution)
    hazards = Hazards.of(list(occupied) + list(unknown),
                         ["NAV2_OCCUPIED"] * len(occupied) + ["NAV2_UNKNOWN"] * len(unknown),
                         [np.nan] * (len(occupied) + len(unknown)))
    timings["hazards_s"] = time.perf_counter() - t1
    provenance = {"source": "nav2 map", **m.meta, "not_for_navigation": True}
    maze = Maze(blocked=m.blocked, resolution=m.resolution, name=Path(path).stem,
                robot_radius=vessel.radius,
                meta={"chart": provenance, "vessel": vessel.to_dict(),
                      "notice": NOT_FOR_NAVIGATION})
    timings["rasterise_s"] = 0.0
    return ChartWorld(maze, hazards, provenance, vessel, None, timings)


def load_chart(path: str | Path, *, vessel: ChartVessel, bbox=None,
               resolution: float = DEFAULT_RESOLUTION, layer=None,
               where: str | None = None) -> ChartWorld:
    """Any chart source by its file: ``.000`` an S-57 ENC cell, ``.yaml`` / ``.yml`` a nav2
    map (its own resolution; ``bbox`` does not apply), anything else an OGR vector layer
    (``layer``, ``where``). ``bbox``: ``(lon_min, lat_min, lon_max, lat_max)``."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".000":
        if layer is not None or where is not None:
            raise ChartError("layer and where apply to GIS files, not to an ENC cell")
        return load_s57(path, vessel=vessel, bbox=bbox, resolution=resolution)
    if suffix in NAV2_SUFFIXES:
        if bbox is not None:
            raise ChartError("a nav2 map is not geo-referenced: a bbox does not apply")
        return load_nav2(path, vessel=vessel)
    return load_gis(path, vessel=vessel, layer=layer, where=where, bbox=bbox,
                    resolution=resolution)


@dataclass(frozen=True)
class ChartInfo:
    """What ``chart info`` prints: the cell, its bounds and its hazards for a draft."""

    name: str
    scale: int
    edition: int
    update: int
    issue_date: str
    bounds: tuple[float, float, float, float]  # coverage, lon_min lat_min lon_max lat_max
    vessel: ChartVessel
    counts: dict[str, int]
    provenance: dict

    def lines(self) -> list[str]:
        lon0, lat0, lon1, lat1 = self.bounds
        v = self.vessel
        air = "unknown" if v.air_draft is None else f"{v.air_draft:g} m"
        out = [f"{self.name}: scale 1:{self.scale}, edition {self.edition}, update "
               f"{self.update}, issued {self.issue_date} ({NOT_FOR_NAVIGATION})",
               f"bounds: {lon0:.5f} {lat0:.5f} {lon1:.5f} {lat1:.5f} (lon/lat)",
               f"hazards for draft {v.draft:g} m + under-keel clearance {v.ukc:g} m, "
               f"air draft {air}:"]
        out += [f"  {cls:7s} {n}" for cls, n in self.counts.items()]
        return out

    def to_dict(self) -> dict:
        return {"name": self.name, "scale": self.scale, "edition": self.edition,
                "update": self.update, "issue_date": self.issue_date,
                "bounds": list(self.bounds), "vessel": self.vessel.to_dict(),
                "hazards": dict(self.counts), "provenance": self.provenance,
                "notice": NOT_FOR_NAVIGATION}


def chart_info(path: str | Path, *, draft: float, ukc: float = hz.DEFAULT_UKC,
               air_draft: float | None = None) -> ChartInfo:
    """An ENC cell's name, scale, edition and update, bounds, and the hazard count per class
    for a draft (every class of the contract listed; ``M_COVR``: the parts of the cell's
    bounding box outside its coverage)."""
    from planner.world.charts.s57 import read_s57

    cell = read_s57(path)
    vessel = ChartVessel(draft=draft, radius=0.0, air_draft=air_draft, ukc=ukc)
    records = cell.records
    everything = shapely.box(*shapely.total_bounds(
        np.array([r.geometry for r in records], dtype=object)))
    chosen = hz.select(records, vessel, area=everything, coverage=True)
    return ChartInfo(cell.name, cell.scale, cell.edition, cell.update, cell.issue_date,
                     cell.coverage_bounds(), vessel, chosen.counts(), cell.provenance)
