"""Real charts as worlds: S-57 ENC cells (pyogrio / GDAL's S57 driver), GIS layers of land or
obstacle polygons (pyogrio, pyproj), and ROS nav2 maps (YAML + PGM/PNG), rasterised
conservatively with rasterio into a :class:`~planner.world.maze.Maze` with a geo origin, the
hazards kept as shapely vectors for the independent check. Not for navigation.

- ``s57.py``: the cell's layers as plain records, its provenance; ``gis.py``; ``nav2.py``
  (read and write); ``hazards.py``: what the vessel keeps clear of (the contract);
  ``frame.py``: the window and its local AEQD frame; ``raster.py`` (whole, in boxes on
  demand, and the coarse classes of a large window's blocks); ``corridor.py``: the window a
  route needs in a large one; ``verify.py``: a path's exact clearance against the vectors;
  ``world.py``: ``load_chart``, ``ChartWorld``, ``chart_info``.

This package imports nothing above ``planner.world``: planning on a chart (``plan_on_chart``)
and the vessel presets' defaults are in ``planner.charts_mission``.
"""

from planner.world.charts.errors import ChartError
from planner.world.charts.hazards import HAZARD_CLASSES, ChartVessel, Hazards
from planner.world.charts.nav2 import Nav2Map, read_nav2, write_nav2
from planner.world.charts.verify import PathCheck, VectorVerifier
from planner.world.charts.world import (
    NOT_FOR_NAVIGATION,
    ChartInfo,
    ChartWorld,
    Water,
    chart_info,
    load_chart,
    load_gis,
    load_nav2,
    load_s57,
)

__all__ = [
    "HAZARD_CLASSES",
    "NOT_FOR_NAVIGATION",
    "ChartError",
    "ChartInfo",
    "ChartVessel",
    "ChartWorld",
    "Hazards",
    "Nav2Map",
    "PathCheck",
    "VectorVerifier",
    "Water",
    "chart_info",
    "load_chart",
    "load_gis",
    "load_nav2",
    "load_s57",
    "read_nav2",
    "write_nav2",
]
