"""The charts the scene can open (not for navigation), their default windows, and the worlds
and pictures opened from them, kept for the next tab or the next draft (no viser here).

:func:`list_charts` lists the bundled ENC cells (every ``mazes/charts/*/*.000``);
``serve`` gives the scene :func:`store_charts` instead, the REST API's chart store's listing
(``app.chart_store.ChartStore``: bundled and uploaded), so a chart ``PUT /api/charts/{id}``
stored opens in the scene.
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
from planner.world.charts.picture import ChartPicture, chart_picture
from planner.world.maze import BUNDLED_DIR

from . import budget

Bbox = tuple[float, float, float, float]  # lon_min lat_min lon_max lat_max
LatLon = tuple[float, float]

CHARTS_DIR = BUNDLED_DIR / "charts"
DEFAULT_SPAN_M = 3000.0  # a cell without a known harbour opens on a square this wide
OPEN_CACHE = 6  # (chart, window, vessel) opened and drawn, kept for reuse


@dataclass(frozen=True)
class ChartSource:
    """A chart the scene can open: as ``app.chart_store.list_charts()`` lists them."""

    id: str
    name: str
    kind: str  # "s57", ...
    source: str  # "bundled", "uploaded"...
    path: Path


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


DRAWN_KINDS = ("s57",)  # what the scene opens (harbour): ENC cells


def list_charts() -> list[ChartSource]:
    """The bundled charts (the scene's listing without a chart store)."""
    return [ChartSource(p.stem, p.stem, "s57", "bundled", p)
            for p in sorted(CHARTS_DIR.glob("*/*.000"))]


def store_charts(store: Any) -> Callable[[], list[ChartSource]]:
    """The listing of ``store`` (an ``app.chart_store.ChartStore``: bundled, then uploaded),
    read afresh each time, of the kinds the scene draws."""
    def listing() -> list[ChartSource]:
        return [ChartSource(e.id, e.name, e.kind, e.source, Path(e.path))
                for e in store.list_charts() if e.kind in DRAWN_KINDS]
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
    """The window a chart opens on: its known harbour, else a square of
    :data:`DEFAULT_SPAN_M` at the middle of its coverage (``DEFAULT_RESOLUTION``)."""
    known = HARBOURS.get(entry.id) or HARBOURS.get(entry.name)  # an uploaded copy: its cell
    if known is not None:
        return known
    if entry.path.suffix.lower() != ".000":
        raise ChartError(f"{entry.name}: the scene opens ENC cells (.000) only, not "
                         f"{entry.path.suffix} files")
    from planner.world.charts.s57 import read_s57

    lon0, lat0, lon1, lat1 = read_s57(entry.path).coverage_bounds()
    lat, lon = (lat0 + lat1) / 2, (lon0 + lon1) / 2
    dlat = DEFAULT_SPAN_M / 2 / 111_320.0
    dlon = dlat / max(0.1, math.cos(math.radians(lat)))
    bbox = (max(lon0, lon - dlon), max(lat0, lat - dlat), min(lon1, lon + dlon),
            min(lat1, lat + dlat))
    return Harbour(bbox, DEFAULT_RESOLUTION)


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
    picture = chart_picture(_records(entry.path), world.window, vessel,
                            max_px=budget.CHART_MAX_PX)
    return OpenChart(entry, world, picture)
