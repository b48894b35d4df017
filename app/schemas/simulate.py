"""Simulation: ``SimulateRequest``, ``SimulateResponse``, ``to_sim_job``."""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Annotated, Any, Literal

from pydantic import BaseModel, Field, field_validator, model_validator

from planner.core.errors import PlanError
from planner.core.params import POSITIVE_MIN
from planner.usv.limits import (
    CURRENT_MAX,
    DEFAULT_GUIDANCE,
    GUIDANCE_LAWS,
    MISSION_TIME,
    OBSTACLES_MAX,
    REPLAN_LATENCY_MAX,
    SIM_TIME_MAX,
    SPEED_MAX,
    WIND_MAX,
)
from planner.usv.params import DEFAULT_VESSEL, VESSELS
from planner.usv.run import disturbance, obstacle_events, sim_settings
from planner.world import budget

from ..chart_store import ChartEntry
from ..jobs import ChartPlanJob, SimJob
from .common import PATH_MAX_POINTS, FieldError, MazeName, Point, StrictModel, unit_extra
from .maze import MazeIn, to_maze
from .plan import PlanRequest, Resolver, to_chart_plan_job, to_plan_job

Current = Annotated[
    list[Annotated[float, Field(ge=-CURRENT_MAX, le=CURRENT_MAX, allow_inf_nan=False)]],
    Field(min_length=2, max_length=2),
]
Wind = Annotated[
    list[Annotated[float, Field(ge=-WIND_MAX, le=WIND_MAX, allow_inf_nan=False)]],
    Field(min_length=2, max_length=2),
]


Obstacle = Annotated[
    list[Annotated[float, Field(allow_inf_nan=False)]], Field(min_length=5, max_length=5)
]


class SimulateRequest(StrictModel):
    """Sail the simulated WAM-V 20 along a ``path``, or along the path a ``plan`` request finds.

    With a ``path``, an optional ``maze`` or ``maze_id`` enables the hull collision check.
    """

    path: list[Point] | None = Field(
        None, min_length=2, max_length=PATH_MAX_POINTS, description="[[x, y], ...] in "
        "metres, with at least two distinct points (a step of 1e-6 m or more)"
    )
    plan: PlanRequest | None = Field(
        None, description="plan first, then sail the result; without its robot_radius the "
        "plan is for the hull: the vessel's reach + the tracking margin (3.23 m for the "
        "WAM-V 20), or the maze's radius if larger. A plan on a chart (chart_id) is for this "
        "vessel's draft and air draft unless it gives its own",
    )
    maze: MazeIn | None = Field(None, description="with path: the maze for collision checks")
    maze_id: MazeName | None = Field(None, description="with path: a library maze")
    current: Current = Field(
        [0.0, 0.0], description="water current [vx, vy], m/s, world frame",
        json_schema_extra=unit_extra("m/s"),
    )
    wind: Wind = Field(
        [0.0, 0.0], description="wind velocity [vx, vy], m/s, world frame",
        json_schema_extra=unit_extra("m/s"),
    )
    speed: float | None = Field(
        None, gt=0, le=SPEED_MAX, allow_inf_nan=False, json_schema_extra=unit_extra("m/s"),
        description="cruise speed, m/s (default: the simulator's)",
    )
    max_time_s: float = Field(
        MISSION_TIME, gt=0, le=SIM_TIME_MAX, allow_inf_nan=False, json_schema_extra=unit_extra("s"),
        description="mission time limit (simulated seconds)",
    )
    vessel: Literal[tuple(VESSELS)] = Field(  # type: ignore[valid-type]
        DEFAULT_VESSEL, description="boat preset: vrx-classic (Gazebo-classic VRX WAM-V) or "
        "vrx-2023 (VRX after PR #706: heavier damping, cruise 1.2 m/s)",
    )
    guidance: Literal[GUIDANCE_LAWS] = Field(  # type: ignore[valid-type]
        DEFAULT_GUIDANCE, description="ilos: integral LOS with drift compensation, "
        "curvature-adaptive look-ahead and slowing before turns; los: the fixed look-ahead "
        "LOS law",
    )
    obstacles: list[Obstacle] = Field(
        [], max_length=OBSTACLES_MAX,
        description="walls appearing while sailing: [t, x0, y0, x1, y1] (s, m); the boat "
        "re-plans when one blocks the rest of its path (needs a maze)",
    )
    replan_latency_s: float | None = Field(
        None, ge=0, le=REPLAN_LATENCY_MAX, allow_inf_nan=False, json_schema_extra=unit_extra("s"),
        description="simulated duration of each re-plan (the boat sails the old path "
        "meanwhile); default: the measured wall-clock time",
    )

    @field_validator("path")
    @classmethod
    def _distinct(cls, path: list[list[float]] | None) -> list[list[float]] | None:
        """Some step must be over ``POSITIVE_MIN`` m: the guidance drops steps under 1e-9 m
        (a path of [0, 0] and [5e-324, 5e-324] raised in the simulator)."""
        if path is not None and not any(
            math.hypot(b[0] - a[0], b[1] - a[1]) >= POSITIVE_MIN for a, b in zip(path, path[1:])
        ):
            raise ValueError(f"path needs at least two distinct points (a step of "
                             f"{POSITIVE_MIN:g} m or more)")
        return path

    @model_validator(mode="after")
    def _one_source(self) -> SimulateRequest:
        if (self.path is None) == (self.plan is None):
            raise ValueError("give exactly one of 'path' or 'plan'")
        if self.plan is not None and (self.maze is not None or self.maze_id is not None):
            raise ValueError("'maze'/'maze_id' go inside 'plan' when planning")
        if self.maze is not None and self.maze_id is not None:
            raise ValueError("give at most one of 'maze' or 'maze_id'")
        if self.obstacles and self.plan is None and self.maze is None and self.maze_id is None:
            raise ValueError("'obstacles' need a maze: plan, or give 'maze' / 'maze_id'")
        return self


class SimulateResponse(BaseModel):
    """``status`` is ``success`` when a mission was simulated (see ``mission.reached_goal``).

    A plan on a chart adds ``path_geo``, ``sailed_geo``, ``provenance`` and ``notice``."""

    status: Literal["success", "failure"]
    reason: str | None
    path: list[list[float]] = Field(description="the path sailed, m")
    plan: dict[str, Any] | None = Field(description="the plan result (without trace), if planned")
    mission: dict[str, Any] | None = Field(description="MissionResult.to_dict()")
    path_geo: list[list[float]] | None = Field(
        None, description="on a chart: path as [[lat, lon], ...] degrees; absent for a maze")
    sailed_geo: list[list[float]] | None = Field(
        None, description="on a chart: the boat's track (mission.real_path) as [[lat, lon], "
        "...] degrees; absent for a maze")
    provenance: dict[str, Any] | None = Field(
        None, description="on a chart: where it comes from; absent for a maze")
    notice: str | None = Field(None, description="on a chart: NOT FOR NAVIGATION")


def to_sim_job(
    req: SimulateRequest, resolve: Resolver, *, cap: int, max_time_limit_s: float
) -> SimJob:
    plan = None
    maze = None
    if req.plan is not None:
        plan = to_plan_job(
            req.plan, resolve, cap=cap, max_time_limit_s=max_time_limit_s,
            prefix=("body", "plan"),
        )
        if math.dist(plan.start, plan.goal) < POSITIVE_MIN:  # a path of one point: no mission
            raise FieldError(("body", "plan", "goal"), f"({plan.goal[0]:g}, {plan.goal[1]:g}) "
                             "is the start: there is nothing to sail")
    elif req.maze is not None:
        maze = to_maze(req.maze, cap=cap, loc=("body", "maze"), name="inline")
    elif req.maze_id is not None:
        try:
            maze = resolve(req.maze_id)
        except LookupError as exc:
            raise FieldError(("body", "maze_id"), str(exc.args[0] if exc.args else exc)) from None
    if maze is not None and maze.blocked.all():
        raise FieldError(("body", "maze" if req.maze is not None else "maze_id"),
                         "the maze has no free cell to sail in")
    path = None if req.path is None else tuple((float(x), float(y)) for x, y in req.path)
    if path is not None and maze is not None:
        try:
            budget.check_path(path, maze.resolution)
        except PlanError as exc:
            raise FieldError(("body", "path"), exc.message) from None
    return replace(sim_job(req), path=path, plan=plan, maze=maze)


def sim_job(req: SimulateRequest) -> SimJob:
    """The simulation's own settings (speed, time, guidance, vessel, disturbance, obstacles)
    as a ``SimJob`` with nothing to sail yet; ``FieldError`` at the field at fault."""
    try:
        settings = sim_settings(req.speed, req.max_time_s, req.guidance, req.vessel,
                                req.replan_latency_s)
    except ValueError as exc:
        raise FieldError(("body", "speed"), str(exc)) from None
    try:
        obstacles = obstacle_events(req.obstacles)
    except ValueError as exc:
        raise FieldError(("body", "obstacles"), str(exc)) from None
    return SimJob(settings, disturbance(req.current, req.wind), vessel=req.vessel,
                  obstacles=obstacles)


def to_chart_sim_job(req: SimulateRequest, entry: ChartEntry, *, max_time_limit_s: float
                     ) -> tuple[SimJob, ChartPlanJob]:
    """A simulation of a plan on the chart ``entry`` (``req.plan.chart_id``): the
    simulation's settings, and the plan the worker makes on the chart first (for the
    request's ``vessel``: its draft, air draft and mission radius by default)."""
    if req.plan is None:
        raise ValueError("to_chart_sim_job needs a request with a plan")
    plan = to_chart_plan_job(req.plan, entry, max_time_limit_s=max_time_limit_s,
                             preset=req.vessel, prefix=("body", "plan"))
    if plan.start == plan.goal:
        field = "goal_geo" if plan.frame == "geo" else "goal"
        raise FieldError(("body", "plan", field), "the goal is the start: there is nothing "
                         "to sail")
    return sim_job(req), plan
