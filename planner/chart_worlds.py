"""Chart files as a long-running front end uses them: loaded worlds kept in memory, and a
summary of any chart file. Not for navigation.

- :func:`chart_world`: ``planner.charts_mission.load_chart`` behind a cache bounded by bytes
  (``planner.core.cache.ByteLRU``), keyed by the size and modification time of every file in
  the chart's folder (a cell's updates, a map's image), the window (bbox, resolution) and the
  vessel: a second plan on the same chart does not read or rasterise it again. Each process
  keeps its own cache (the API's planner workers each keep theirs).
- :func:`describe_chart`: the summary of an S-57 cell (``chart_info``), a GIS layer or a
  nav2 map as plain data, reading the file once with its library (so it also proves that the
  file reads).

Beside ``planner.charts_mission`` in the top layer; it knows nothing of the web.
"""

from __future__ import annotations

import threading
from pathlib import Path

import numpy as np
import shapely

from planner.charts_mission import chart_info, chart_vessel, load_chart
from planner.core.cache import MB, ByteLRU, nbytes
from planner.world.charts import NOT_FOR_NAVIGATION, ChartVessel
from planner.world.charts.frame import DEFAULT_RESOLUTION
from planner.world.charts.world import NAV2_SUFFIXES, ChartWorld

CACHE_BYTES = 256 * MB  # worlds kept per process: rasters, vector hazards, their checkers
_COORD_BYTES = 16  # a shapely coordinate (x, y doubles); nbytes cannot see inside GEOS


def files_stamp(path: str | Path) -> tuple[tuple[str, int, int], ...]:
    """``(name, size, mtime_ns)`` of every file in the folder of ``path`` (recursively): the
    chart's content as far as a cache needs to know it changed."""
    folder = Path(path).parent
    return tuple((str(p.relative_to(folder)), st.st_size, st.st_mtime_ns)
                 for p in sorted(folder.rglob("*")) if p.is_file() and (st := p.stat()))


def _world_bytes(item: tuple) -> int:
    """A cache entry's bytes: its arrays plus its hazards' coordinates."""
    _, world = item
    coords = int(np.sum(shapely.get_num_coordinates(world.hazards.geoms)))
    return nbytes(item) + _COORD_BYTES * coords


_worlds = ByteLRU(CACHE_BYTES, size=_world_bytes)
_lock = threading.Lock()


def chart_world(path: str | Path, *, vessel: ChartVessel, bbox=None,
                resolution: float = DEFAULT_RESOLUTION) -> ChartWorld:
    """``load_chart(path, vessel=, bbox=, resolution=)``, kept while the chart's files keep
    their sizes and times. Raises what ``load_chart`` raises (``ChartError``)."""
    window = None if bbox is None else tuple(float(v) for v in bbox)
    key = (str(Path(path).resolve()), files_stamp(path), window, float(resolution), vessel)
    with _lock:
        hit = _worlds.get(key)
    if hit is not None:
        return hit
    world = load_chart(path, vessel=vessel, bbox=window, resolution=resolution)
    with _lock:
        _worlds[key] = world
        _worlds.remeasure()  # the kept worlds' checkers grow as they are used
    return world


def cache_clear() -> None:
    with _lock:
        _worlds.clear()


def describe_chart(path: str | Path, vessel: ChartVessel | None = None) -> dict:
    """What a chart is, as plain data: ``name``, ``kind`` (``s57``, ``gis`` or ``nav2``),
    ``bounds`` (lon/lat; ``None`` for a nav2 map), ``hazards`` (features per class, for the
    vessel's draft on a cell), ``provenance`` and ``notice``; a cell adds ``scale``,
    ``edition``, ``update`` and ``issue_date``, a nav2 map ``size`` and ``resolution``.
    ``ChartError`` if the file does not read."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".000":
        return _describe_s57(path, vessel or chart_vessel())
    if suffix in NAV2_SUFFIXES:
        return _describe_nav2(path)
    return _describe_gis(path)


def _describe_s57(path: Path, vessel: ChartVessel) -> dict:
    info = chart_info(path, draft=vessel.draft, ukc=vessel.ukc, air_draft=vessel.air_draft)
    return {"kind": "s57", **info.to_dict()}


def _describe_gis(path: Path) -> dict:
    from planner.world.charts.gis import read_gis

    source = read_gis(path)
    return {"kind": "gis", "name": path.stem, "bounds": list(source.bounds()),
            "hazards": {source.layer: len(source.records)}, "provenance": source.provenance,
            "notice": NOT_FOR_NAVIGATION}


def _describe_nav2(path: Path) -> dict:
    from planner.world.charts.nav2 import read_nav2

    m = read_nav2(path)
    height, width = m.values.shape
    occupied = int(np.count_nonzero(m.blocked & ~m.unknown))
    return {"kind": "nav2", "name": path.stem, "bounds": None, "size": [width, height],
            "resolution": m.resolution,
            "hazards": {"NAV2_OCCUPIED": occupied, "NAV2_UNKNOWN": int(m.unknown.sum())},
            "provenance": {"source": "nav2 map", **m.meta, "not_for_navigation": True},
            "notice": NOT_FOR_NAVIGATION}


__all__ = ["CACHE_BYTES", "cache_clear", "chart_world", "describe_chart", "files_stamp"]
