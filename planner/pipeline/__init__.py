"""The front door: ``plan(maze, start, goal, params)`` for RRT-GPMP2, GPMP2 alone and the
OMPL baselines over the whole map (RRT, RRTConnect simplified, RRT*; ``planner.core.planners``).

``plan`` checks the problem, gets the World and hands the plan to its planner in
``PLANNERS`` (``planner.pipeline.planners``); the GPMP2 planners search candidate routes
(``planner.pipeline.candidates``), each made of the paper's steps
(``planner.pipeline.steps``). Every returned path has passed the independent
fine-resolution clearance check with the robot's radius; anything else is a ``failure``
with the reason.
"""

from __future__ import annotations

import time
from typing import Protocol

from planner.core.deadline import Deadline
from planner.core.params import TUNING, PlanParams, Tuning
from planner.core.planners import SPECS
from planner.core.resolved import (
    Resolved,
    curvature_settings,
    safety_margin,
    sharp_turn_limit,
    turning_radius,
)
from planner.core.result import PlanResult
from planner.optimise.gpmp2 import runs as gpmp2_runs
from planner.pipeline.planners import GPMP2Planner, RRTGlobal
from planner.pipeline.problem import (
    Problem,
    check_endpoint,
    check_fits,
    check_warm_path,
    joined,
)
from planner.pipeline.report import heading_error, path_metrics, time_breakdown
from planner.world.maze import Maze
from planner.world.sdf import maze_key
from planner.world.world import World, world_for

__all__ = ["PLANNERS", "TUNING", "Planner", "Resolved", "Tuning", "check_endpoint",
           "curvature_settings", "heading_error", "path_metrics", "plan", "safety_margin",
           "sharp_turn_limit", "time_breakdown", "turning_radius"]


class Planner(Protocol):
    """What ``plan`` dispatches to: a planner by ``name``; ``warm_start``: whether it starts
    from an earlier path."""

    name: str
    warm_start: bool

    def prepare(self) -> None:
        """Load what the planner needs once per process, before a plan's clock starts."""

    def plan(self, problem: Problem) -> PlanResult: ...


#: every planner by its name, in ``planner.core.planners.PLANNERS``' order
#: (``PlanParams.planner``); the OMPL baselines as their table says (algorithm, simplifier)
PLANNERS: dict[str, Planner] = {
    "rrt-gpmp2": GPMP2Planner("rrt-gpmp2", repair=True, polish_turns=True, variations=True,
                              warm_start=True),
    "gpmp2": GPMP2Planner("gpmp2", repair=False, polish_turns=False, variations=False,
                          warm_start=False),
    **{name: RRTGlobal(name, spec.algorithm, spec.simplify)
       for name, spec in SPECS.items() if spec.algorithm is not None},
}

WARM_PLANNERS = tuple(name for name, p in PLANNERS.items() if p.warm_start)


def plan(maze: Maze, start: object, goal: object, params: PlanParams = PlanParams(), *,
         world: World | None = None, warm_path: object | None = None,
         since: tuple | None = None, tuning: Tuning = TUNING) -> PlanResult:
    """Plan a collision-free path from ``start`` to ``goal`` (world metres) in ``maze``.

    ``world``: the maze's ``World`` for the robot radius, if the caller keeps one (the scene
    after an edit); by default a recent one for the same maze content and radius is reused
    (``world_for``), else one is built, or updated from the World of the maze it was edited
    from when ``since`` (``world_for``'s: that maze's key and the edits) names one at hand;
    that time is the plan's ``world_ms``. ``warm_path``: an earlier path towards ``goal`` to
    start from (a re-plan while under way, the rest of the path still to sail, ``rrt-gpmp2``
    only): its first candidate is that path with its colliding parts re-planned by RRT and
    the whole smoothed by GPMP2, and the usual routes follow only if that fails
    (``GPMP2Planner.from_warm``). ``tuning``: the engine's tunables, passed down to every
    stage. Raises ``PlanError`` for a malformed problem (bad parameters, start or goal
    outside the map or too close to a wall); returns a ``failure`` result when no path is
    found in time.
    """
    params.validate()
    params = params.resolved()
    planner = PLANNERS[params.planner]
    t0 = time.perf_counter()
    check_fits(maze, params)
    warm = None if warm_path is None else check_warm_path(warm_path, params, maze,
                                                          WARM_PLANNERS)
    built, world_ms = False, 0.0
    if world is None or world.radius != float(params.robot_radius) or (
            world.maze is not maze and world.key != maze_key(maze)):
        t_world = time.perf_counter()
        world, built = world_for(maze, params.robot_radius, since=since)
        world_ms = (time.perf_counter() - t_world) * 1e3
    marches = world.stats.marches
    s = check_endpoint(world.checker, start, "start")
    g = check_endpoint(world.checker, goal, "goal")
    warm = None if warm is None else joined(warm, s, g)
    planner.prepare()
    deadline = Deadline(params.time_limit_s)
    settings = Resolved.of(params, world.res, tuning)
    metrics: dict = {"planner": params.planner, "init": params.init,
                     "world_builds": int(built), "world_ms": world_ms}
    lm_runs = gpmp2_runs()
    result = planner.plan(Problem(world, s, g, settings, deadline, metrics, warm))
    result.metrics["lm_runs"] = gpmp2_runs() - lm_runs
    result.metrics["fast_marches"] = world.stats.marches - marches
    result.metrics["total_ms"] = (time.perf_counter() - t0) * 1e3
    result.metrics["time_breakdown_ms"] = time_breakdown(result.metrics)
    if params.start_heading is not None and result.ok:
        result.metrics["start_heading_error_deg"] = heading_error(result.path,
                                                                  params.start_heading)
    return result
