"""The charts the scene can open (not for navigation), their default windows, and the worlds
and pictures opened from them, kept for the next tab or the next draft (no viser here).

:func:`list_charts` lists the bundled ENC cells (every ``mazes/charts/*/*.000``);
``serve`` gives the scene :func:`store_charts` instead, the REST API's chart store's listing
(``app.chart_store.ChartStore``: bundled and uploaded), so a chart ``PUT /api/charts/{id}``
stored opens in the scene: an ENC cell or a GIS layer of land polygons drawn as a chart, a
nav2 map (no latitudes) as a plain maze in metres. :class:`ChartRef` is what a draft and Undo
keep of an open chart to open it again.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

from planner.charts_mission import load_chart
from planner.world.charts import ChartError, ChartVessel, ChartWorld
from planner.world.charts.frame import DEFAULT_RESOLUTION, check_bbox
from planner.world.charts.picture import ChartPicture, chart_picture, gis_picture
from planner.world.maze import BUNDLED_DIR, Maze

from . import budget

Bbox = tuple[float, float, float, float]  # lon_min lat_min lon_max lat_max
LatLon = tuple[float, float]

CHARTS_DIR = BUNDLED_DIR / "charts"
DEFAULT_SPAN_M = 3000.0  # a cell without a known harbour opens on a square this wide
# a GIS layer opens on its extent and a margin round it (its outer features in water, not on
# the window's edge), cut to DEFAULT_SPAN_M a side round its centre, at a cell that gives
# the longer side about GIS_CELLS cells (1 m at the finest, DEFAULT_RESOLUTION at the
# coarsest: a 3 km window is 600 x 600 cells, opened in about a second)
GIS_MARGIN = 0.1  # of the layer's longer side ...
GIS_MIN_MARGIN_M = 100.0  # ... and at least this
GIS_CELLS = 300
OPEN_CACHE = 6  # (chart, window, vessel) opened and drawn, kept for reuse
M_PER_DEG_LAT = 111_320.0  # near enough to size a default window


@dataclass(frozen=True)
class ChartSource:
    """A chart the scene can open: as ``app.chart_store.list_charts()`` lists them."""

    id: str
    name: str
    kind: str  # "s57", "gis" or "nav2" (app.chart_store.MAIN_SUFFIXES)
    source: str  # "bundled", "stored"
    path: Path

    @property
    def label(self) -> str:
        """What the Chart tab's picker shows: ``US4MD81M (bundled)``, ``island (stored,
        GIS layer)``, ``pier (stored, nav2 map: a maze in metres)``."""
        what = {"gis": ", GIS layer", "nav2": ", nav2 map: a maze in metres"}.get(self.kind, "")
        return f"{self.name} ({self.source}{what})"


@dataclass(frozen=True)
class Harbour:
    """A chart's default window and mission (start and goal ``[lat, lon]``)."""

    bbox: Bbox
    resolution: float
    start: LatLon | None = None
    goal: LatLon | None = None


# the bundled cell opens on St Michaels harbour (bench/bench_charts.py's harbour mission):
# 3.5 x 3.3 km at 5 m, opened in well under a second
HARBOURS: dict[str, Harbour] = {
    "US4MD81M": Harbour((-76.24, 38.77, -76.20, 38.80), 5.0, (38.7930, -76.2040),
                        (38.7866, -76.2185)),
}


DRAWN_KINDS = ("s57", "gis")  # drawn as charts (geo-referenced, a harbour window)
# listed too: a nav2 map has no latitudes, so it opens as a plain maze in metres (as
# ``--maze map.yaml`` plans on it), editable like any maze
LISTED_KINDS = (*DRAWN_KINDS, "nav2")


@dataclass(frozen=True)
class ChartRef:
    """A chart window as it was open: what a draft and Undo keep to open it again (its
    picture too), with the vessel it was opened for."""

    chart_id: str
    bbox: Bbox
    resolution: float
    vessel: ChartVessel

    def to_dict(self) -> dict:
        v = self.vessel
        return {"id": self.chart_id, "bbox": list(self.bbox), "resolution": self.resolution,
                "vessel": {"draft": v.draft, "ukc": v.ukc, "air_draft": v.air_draft,
                           "radius": v.radius}}

    @classmethod
    def from_dict(cls, data: dict) -> ChartRef:
        """A ``ChartError`` (a ``ValueError``), ``KeyError`` or ``TypeError`` for data that
        is not one."""
        v = data["vessel"]
        resolution = float(data["resolution"])
        if not (math.isfinite(resolution) and resolution > 0):
            raise ChartError(f"a chart's resolution must be positive, got {resolution!r}")
        return cls(str(data["id"]), check_bbox(data["bbox"]), resolution,
                   ChartVessel(draft=v["draft"], radius=v["radius"], air_draft=v["air_draft"],
                               ukc=v["ukc"]))


def list_charts() -> list[ChartSource]:
    """The bundled charts (the scene's listing without a chart store)."""
    return [ChartSource(p.stem, p.stem, "s57", "bundled", p)
            for p in sorted(CHARTS_DIR.glob("*/*.000"))]


def store_charts(store: Any) -> Callable[[], list[ChartSource]]:
    """The listing of ``store`` (an ``app.chart_store.ChartStore``: bundled, then uploaded),
    read afresh each time, of the kinds the scene draws."""
    def listing() -> list[ChartSource]:
        return [ChartSource(e.id, e.name, e.kind, e.source, Path(e.path))
                for e in store.list_charts() if e.kind in LISTED_KINDS]
    return listing


def find_chart(chart_id: str, charts: Iterable[ChartSource]) -> ChartSource:
    """The chart ``chart_id`` of a listing; a ``ChartError`` naming the ones there are."""
    charts = list(charts)
    for entry in charts:
        if entry.id == chart_id:
            return entry
    raise ChartError(f"no chart {chart_id!r}; the scene has "
                     f"{', '.join(e.id for e in charts) or 'none'}")


def _records(path: Path) -> tuple:
    """The chart's features (WGS84 records), read once (the readers cache them)."""
    if path.suffix.lower() == ".000":
        from planner.world.charts.s57 import read_s57

        return read_s57(path).records
    from planner.world.charts.gis import read_gis

    return tuple(read_gis(path).records)


def harbour(entry: ChartSource) -> Harbour:
    """The window a chart opens on: its known harbour; else for a cell a square of
    :data:`DEFAULT_SPAN_M` at the middle of its coverage (``DEFAULT_RESOLUTION``), for a GIS
    layer its extent and a margin, cut to that square round its centre (:data:`GIS_CELLS`).
    A nav2 map has none (a ``ChartError``: it opens as a maze, :func:`nav2_maze`)."""
    known = HARBOURS.get(entry.id) or HARBOURS.get(entry.name)  # an uploaded copy: its cell
    if known is not None:
        return known
    if entry.kind == "nav2":
        raise ChartError(f"{entry.name} is a nav2 map: it has no latitudes, so no window "
                         "(it opens as a maze in metres)")
    return _default_window(entry.path, entry.path.stat().st_mtime_ns)


@lru_cache(maxsize=OPEN_CACHE)
def _default_window(path: Path, stamp: int) -> Harbour:
    if path.suffix.lower() == ".000":
        from planner.world.charts.s57 import read_s57

        lon0, lat0, lon1, lat1 = read_s57(path).coverage_bounds()
        half = DEFAULT_SPAN_M / 2
        bbox = _square(((lon0 + lon1) / 2, (lat0 + lat1) / 2), half, half)
        return Harbour(check_bbox((max(lon0, bbox[0]), max(lat0, bbox[1]),
                                   min(lon1, bbox[2]), min(lat1, bbox[3]))),
                       DEFAULT_RESOLUTION)
    from planner.world.charts.gis import read_gis

    lon0, lat0, lon1, lat1 = read_gis(path).bounds()
    centre = ((lon0 + lon1) / 2, (lat0 + lat1) / 2)
    w, h = (lon1 - lon0) * _m_per_deg_lon(centre[1]), (lat1 - lat0) * M_PER_DEG_LAT
    margin = max(GIS_MIN_MARGIN_M, GIS_MARGIN * max(w, h))
    half_w = min(w / 2 + margin, DEFAULT_SPAN_M / 2)
    half_h = min(h / 2 + margin, DEFAULT_SPAN_M / 2)
    cell = math.ceil(2 * 2 * max(half_w, half_h) / GIS_CELLS) / 2  # to half a metre
    return Harbour(check_bbox(_square(centre, half_w, half_h)),
                   min(DEFAULT_RESOLUTION, max(1.0, cell)))


def _m_per_deg_lon(lat: float) -> float:
    return M_PER_DEG_LAT * max(0.1, math.cos(math.radians(lat)))


def _square(centre: tuple[float, float], half_w: float, half_h: float) -> Bbox:
    """The bbox ``half_w`` m east and west and ``half_h`` m north and south of ``centre``
    (lon, lat)."""
    lon, lat = centre
    dlon, dlat = half_w / _m_per_deg_lon(lat), half_h / M_PER_DEG_LAT
    return lon - dlon, lat - dlat, lon + dlon, lat + dlat


def nav2_maze(entry: ChartSource) -> Maze:
    """A nav2 map as a plain maze (occupied and unknown cells walls, its own resolution, no
    start or goal), as ``rrt-gpmp2 plan --maze map.yaml`` reads it."""
    from planner.world.charts import read_nav2

    return read_nav2(entry.path).to_maze(name=entry.name)


def parse_bbox(text: str) -> Bbox:
    """``"LON_MIN LAT_MIN LON_MAX LAT_MAX"`` (spaces or commas) to a checked bbox."""
    parts = text.replace(",", " ").split()
    try:
        values = [float(p) for p in parts]
    except ValueError:
        raise ChartError(f"the window must be four numbers LON_MIN LAT_MIN LON_MAX LAT_MAX, "
                         f"got {text!r}") from None
    return check_bbox(values)


def bbox_text(bbox: Bbox) -> str:
    return " ".join(f"{v:.4f}" for v in bbox)


@dataclass(frozen=True, eq=False)
class OpenChart:
    """A chart window opened for a vessel: the world the planner plans on and its picture."""

    source: ChartSource
    world: ChartWorld
    picture: ChartPicture

    def ref(self) -> ChartRef:
        """What a draft keeps of it."""
        window = self.world.window
        assert window is not None  # _open refuses a chart without one
        return ChartRef(self.source.id, window.bbox, window.resolution, self.world.vessel)


def open_chart(entry: ChartSource, bbox: Bbox, resolution: float,
               vessel: ChartVessel) -> OpenChart:
    """The world and picture of ``entry`` cut to ``bbox`` at ``resolution`` for ``vessel``;
    the last :data:`OPEN_CACHE` are kept (a draft changed back, a second tab on the same
    harbour)."""
    stamp = entry.path.stat().st_mtime_ns
    return _open(entry, stamp, tuple(float(v) for v in bbox), float(resolution), vessel)


@lru_cache(maxsize=OPEN_CACHE)
def _open(entry: ChartSource, stamp: int, bbox: Bbox, resolution: float,
          vessel: ChartVessel) -> OpenChart:
    world = load_chart(entry.path, bbox=bbox, resolution=resolution, vessel=vessel)
    if world.window is None:
        raise ChartError(f"{entry.name} is not geo-referenced: the scene draws charts only")
    if entry.path.suffix.lower() == ".000":
        picture = chart_picture(_records(entry.path), world.window, vessel,
                                max_px=budget.CHART_MAX_PX)
    else:
        picture = gis_picture(_records(entry.path), world.window, max_px=budget.CHART_MAX_PX)
    return OpenChart(entry, world, picture)

