"""ROS nav2: the world planned on as a ``map_server`` map (a YAML file and its PGM image
beside it), through :func:`planner.world.charts.nav2.write_nav2`.

The map's frame is the maze's world frame, the ``map`` frame of the ``.mcap`` export: its
``origin`` is ``[0, 0, 0]`` (the lower-left corner), so a path exported to ``.mcap`` lies on
this map as planned. Blocked cells are occupied (0), free cells free (254); a maze has no
unknown cells, so the thresholds are map_saver's 0.65 / 0.25. A chart's map carries its
"not for navigation" notice as a comment at the YAML's top.
"""

from __future__ import annotations

from pathlib import Path

from planner.export.data import MissionData
from planner.world.charts.nav2 import write_nav2

IMAGE_SUFFIX = ".pgm"


def nav2_comment(data: MissionData) -> str:
    """The YAML's first line: what the map is, and a chart's notice."""
    maze = data.require_world("nav2")
    notice = maze.meta.get("notice") if isinstance(maze.meta, dict) else None
    text = f"{maze.name}: the world rrt-gpmp2 planned on"
    return f"{text} ({notice})" if notice else text


def write_nav2_map(data: MissionData, target: Path) -> None:
    """``target`` the YAML, the image beside it (same stem, ``.pgm``); each written
    atomically, the image first."""
    maze = data.require_world("nav2")
    write_nav2(target, maze, origin=(0.0, 0.0, 0.0), image_format=IMAGE_SUFFIX[1:],
               comment=nav2_comment(data))
