"""What an exporter is given: the path, its thinned waypoints and where the maze is."""

from __future__ import annotations

from dataclasses import dataclass, field
from datetime import datetime, timezone

import numpy as np

from planner.export.thin import default_tolerance, thin_path
from planner.world import budget
from planner.world.collision import ClearanceChecker
from planner.world.georef import GeoError, GeoOrigin
from planner.world.maze import Maze


@dataclass(frozen=True)
class MissionData:
    """A path ready to leave the program.

    ``path`` ``(N, 2)`` local metres as planned; ``waypoints`` ``(K, 2)`` its thinned vertices
    (first and last kept); ``sailed`` ``(T, 2)`` metres and ``sailed_times`` ``(T,)`` seconds
    from ``start_time``, the boat's simulated track, if any. ``maze``: the world the path
    was planned on (the map formats write it).
    """

    path: np.ndarray
    waypoints: np.ndarray
    robot_radius: float
    origin: GeoOrigin | None = None
    name: str = "rrt-gpmp2"
    sailed: np.ndarray | None = None
    sailed_times: np.ndarray | None = None
    start_time: datetime = datetime(2000, 1, 1, tzinfo=timezone.utc)
    altitude_m: float = 0.0
    cruise_speed: float = 2.0
    maze: Maze | None = field(default=None, repr=False, compare=False)

    def require_world(self, fmt: str) -> Maze:
        if self.maze is None:
            raise ValueError(f"the {fmt} format writes the world planned on: build the data "
                             "with mission_data(maze, ...)")
        return self.maze

    def require_origin(self, fmt: str) -> GeoOrigin:
        if self.origin is None:
            raise GeoError(f"the {fmt} format is geographic: give the maze an origin "
                           "(maze JSON \"origin\": {\"lat\", \"lon\", \"heading_deg\"}, or "
                           "--origin LAT LON [HEADING])")
        return self.origin


def mission_data(
    maze: Maze,
    path: np.ndarray,
    robot_radius: float,
    *,
    origin: GeoOrigin | None = None,
    sailed: np.ndarray | None = None,
    sailed_times: np.ndarray | None = None,
    tolerance: float | None = None,
    name: str | None = None,
    start_time: datetime | None = None,
    cruise_speed: float | None = None,
) -> MissionData:
    """Check ``path (N, 2)`` free for ``robot_radius`` in ``maze`` and thin it (``tolerance``
    metres, default :func:`thin.default_tolerance`). Raises ``ValueError`` if it collides.
    ``origin`` defaults to the maze's own."""
    p = np.asarray(path, dtype=float).reshape(-1, 2)
    if len(p) < 2 or not np.isfinite(p).all():
        raise ValueError("path needs at least two finite points [x, y]")
    budget.check_path(p, maze.resolution)  # the samples below, before they are allocated
    checker = ClearanceChecker(maze, robot_radius)
    free = checker.points_free(checker.densify(p))
    if not free.all():
        dense = checker.densify(p)
        x, y = dense[int(np.argmin(free))]
        raise ValueError(f"path is not free for robot radius {robot_radius:g} m: it comes "
                         f"too close to a wall near ({x:.1f}, {y:.1f})")
    tol = default_tolerance(robot_radius, maze.resolution) if tolerance is None else tolerance
    if sailed is not None:
        sailed = np.asarray(sailed, dtype=float).reshape(-1, 2)
        if sailed_times is None or len(sailed_times) != len(sailed):
            raise ValueError("a sailed track needs one time per point")
        sailed_times = np.asarray(sailed_times, dtype=float)
    return MissionData(
        path=p,
        waypoints=thin_path(p, checker, tol),
        robot_radius=float(robot_radius),
        origin=origin if origin is not None else maze.origin,
        name=name or maze.name,
        sailed=sailed,
        sailed_times=sailed_times,
        start_time=start_time or datetime.now(timezone.utc).replace(microsecond=0),
        cruise_speed=2.0 if cruise_speed is None else float(cruise_speed),
        maze=maze,
    )
