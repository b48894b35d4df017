"""Re-planning while sailing: obstacles that appear at a time, and the re-plan they may cause.

When an :class:`ObstacleEvent` fires, its rectangle's cells become walls. The rest of the path
(from the boat's progress on) is checked against the new maze with the independent
:class:`~planner.collision.ClearanceChecker`; only if it is blocked does the
:class:`Replanner` plan again, from the boat's position to the goal, and the boat switches to the
new path without stopping. The planner call sits in :func:`plan_from_here` alone, so a warm
``World`` can replace it later without touching the simulator.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..maze import Maze
from ..problem import PlanParams, PlanResult
from ..sdf import maze_key
from ..world import edits_between, world_for

# outcomes of an obstacle event
PATH_CLEAR = "path_clear"  # the rest of the path keeps the robot radius: no re-plan
REPLANNED = "replanned"  # a new path from the boat to the goal is being sailed
START_BLOCKED = "start_blocked"  # the boat is closer to a wall than the radius: no re-plan
FAILED = "failed"  # the planner found no path: the boat keeps the old one


@dataclass(frozen=True)
class ObstacleEvent:
    """At time ``t`` (s) the cells overlapping the rectangle ``[x0, x1] x [y0, y1]`` (m, world
    frame; corners in any order) become walls."""

    t: float
    x0: float
    y0: float
    x1: float
    y1: float

    def __post_init__(self) -> None:
        for name in ("t", "x0", "y0", "x1", "y1"):
            value = float(getattr(self, name))
            if not math.isfinite(value):
                raise ValueError(f"obstacle {name} must be finite, got {value!r}")
            object.__setattr__(self, name, value)
        if self.t < 0:
            raise ValueError(f"obstacle time must be >= 0 s, got {self.t!r}")
        if self.x0 == self.x1 or self.y0 == self.y1:
            raise ValueError("obstacle rectangle must have a non-zero width and height")

    @property
    def rect(self) -> tuple[float, float, float, float]:
        """``(xmin, ymin, xmax, ymax)``, m."""
        return (min(self.x0, self.x1), min(self.y0, self.y1), max(self.x0, self.x1),
                max(self.y0, self.y1))

    def apply(self, maze: Maze) -> Maze:
        """``maze`` with the rectangle's cells as walls."""
        return paint_rectangle(maze, self.rect)


@dataclass(frozen=True, eq=False)
class MazeChange:
    """At time ``t`` (s) the cells of ``blocked`` (``(H, W)`` bool in the maze's text order;
    e.g. walls painted in the scene) become walls."""

    t: float
    blocked: np.ndarray
    resolution: float = 1.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.t) and self.t >= 0):
            raise ValueError(f"change time must be >= 0 s, got {self.t!r}")
        grid = np.asarray(self.blocked, dtype=bool)
        if grid.ndim != 2:
            raise ValueError("blocked must be a 2-D grid")
        object.__setattr__(self, "blocked", grid)

    @property
    def rect(self) -> tuple[float, float, float, float]:
        """Bounding box ``(xmin, ymin, xmax, ymax)`` (m) of the new walls."""
        rows, cols = np.nonzero(self.blocked)
        if len(rows) == 0:
            return (0.0, 0.0, 0.0, 0.0)
        h, res = self.blocked.shape[0], self.resolution
        return (float(cols.min() * res), float((h - 1 - rows.max()) * res),
                float((cols.max() + 1) * res), float((h - rows.min()) * res))

    def apply(self, maze: Maze) -> Maze:
        """``maze`` with these cells as walls too."""
        if self.blocked.shape != maze.blocked.shape:
            raise ValueError(f"change grid {self.blocked.shape} does not match the maze "
                             f"{maze.blocked.shape}")
        return maze.with_blocked(np.asarray(maze.blocked) | self.blocked)


def paint_rectangle(maze: Maze, rect: tuple[float, float, float, float]) -> Maze:
    """A copy of ``maze`` whose cells overlapping ``rect`` (xmin, ymin, xmax, ymax; m) are
    walls (cells merely touching an edge are not). A rectangle off the map changes nothing."""
    xmin, ymin, xmax, ymax = rect
    res = maze.resolution
    c0 = max(0, int(math.floor(xmin / res)))
    c1 = min(maze.width, int(math.ceil(xmax / res)))
    j0 = max(0, int(math.floor(ymin / res)))  # cell rows counted from the south
    j1 = min(maze.height, int(math.ceil(ymax / res)))
    if c0 >= c1 or j0 >= j1:
        return maze
    grid = np.array(maze.blocked, copy=True)
    grid[maze.height - j1 : maze.height - j0, c0:c1] = True
    return maze.with_blocked(grid)


def plan_from_here(maze: Maze, start: np.ndarray, goal: np.ndarray, params: PlanParams
                   ) -> PlanResult:
    """The planner call of a re-plan (``planner.pipeline.plan``): it finds the World the
    re-planner warmed for ``maze`` (``world_for``)."""
    from ..pipeline import plan

    return plan(maze, np.asarray(start, dtype=float), np.asarray(goal, dtype=float), params)


@dataclass(frozen=True)
class ReplanRecord:
    """One obstacle event as sailed: when (s), its rectangle, whether the rest of the path was
    blocked, the outcome (``status``, see the module constants), why, the wall-clock latency
    (ms) from the change to the new path, and the new path ``(N, 2)`` m (``None`` unless
    re-planned)."""

    t: float
    rect: tuple[float, float, float, float]
    blocked: bool
    status: str
    reason: str | None
    latency_ms: float
    start: tuple[float, float]
    path: np.ndarray | None = field(default=None, repr=False)

    def to_dict(self) -> dict:
        return {
            "t": float(self.t),
            "rect": [float(v) for v in self.rect],
            "blocked": bool(self.blocked),
            "status": self.status,
            "reason": self.reason,
            "latency_ms": round(float(self.latency_ms), 3),
            "start": [float(v) for v in self.start],
            "path": None if self.path is None else np.round(self.path, 4).tolist(),
        }


@dataclass(frozen=True)
class Replanner:
    """Checks the rest of a path after a change and re-plans when it is blocked.

    ``params``: the planning parameters (its ``robot_radius`` is the clearance the check asks
    for); ``plan``: the planner call, :func:`plan_from_here` by default.
    """

    params: PlanParams = field(default_factory=PlanParams)
    plan: Callable[[Maze, np.ndarray, np.ndarray, PlanParams], PlanResult] = plan_from_here

    def __call__(self, maze: Maze, rest: np.ndarray, position: tuple[float, float],
                 goal: tuple[float, float], t: float,
                 rect: tuple[float, float, float, float], *,
                 previous: Maze | None = None) -> ReplanRecord:
        """React to ``maze`` (already changed) with ``rest`` ``(M, 2)`` of the path still to
        sail and the boat at ``position`` (m). ``previous``: the maze before the change; if
        its ``World`` is at hand, the change updates it in windows (``world_for``), and the
        check and the plan run on the warm World."""
        t0 = time.perf_counter()
        radius = float(self.params.robot_radius)
        since = None
        if previous is not None:
            edits = edits_between(previous, maze)
            since = None if edits is None else (maze_key(previous), edits)
        world, _ = world_for(maze, radius, since=since)
        checker = world.checker
        pos = (float(position[0]), float(position[1]))

        def record(blocked: bool, status: str, reason: str | None,
                   path: np.ndarray | None = None) -> ReplanRecord:
            ms = (time.perf_counter() - t0) * 1e3
            return ReplanRecord(t, rect, blocked, status, reason, ms, pos, path)

        if len(rest) < 2 or checker.path_free(np.asarray(rest, dtype=float)):
            return record(False, PATH_CLEAR, None)
        room = float(checker.clearance(np.array([pos]))[0])
        if room < radius:
            return record(True, START_BLOCKED,
                          f"the boat is {room:.2f} m from a wall, closer than the robot radius "
                          f"{radius:g} m: no valid start to re-plan from")
        try:
            result = self.plan(maze, np.array(pos), np.asarray(goal, dtype=float), self.params)
        except (ValueError, RuntimeError) as exc:  # PlanError is a ValueError
            return record(True, FAILED, f"{type(exc).__name__}: {exc}")
        if not result.ok:
            return record(True, FAILED, result.reason or "no path found")
        return record(True, REPLANNED, None, np.asarray(result.path, dtype=float))
