"""Planning: ``PlanRequest`` and its ``PlanParamsIn``, ``PlanResponse``, ``to_plan_job``."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from planner.core.errors import PlanError
from planner.core.params import (
    INITS,
    MODES,
    PLANNERS,
    RRT_ALGORITHMS,
    GPMP2Settings,
    PlanParams,
    RRTSettings,
    knob_of,
    problem_radius,
)
from planner.core.planners import canonical
from planner.world import budget
from planner.world.maze import Maze

from ..jobs import PlanJob
from ..warm import HEADING_MAX_DEG, UnderWayError, check_warm_path, heading_radians
from ..warm import MAX_POINTS as WARM_PATH_MAX_POINTS
from .common import (
    TIME_LIMIT_MIN,
    FieldError,
    Loc,
    MazeName,
    Point,
    Radius,
    StrictModel,
    exactly_one,
    knob_field,
    unit_extra,
)
from .maze import MazeIn, to_maze, too_large

_RRT = RRTSettings()
_GP = GPMP2Settings()
_PLAN = PlanParams()
_RADIUS = knob_of(PlanParams, "robot_radius")


# Each field of PlanParamsIn is the engine's knob of that name (planner.core.params: its
# default, range, unit and help): step, rrt_algorithm and goal_bias RRTSettings', check_inter,
# obstacle_sigma, qc and max_iterations GPMP2Settings', the rest PlanParams'. (The docstring
# is the OpenAPI document's description of the model.)
class PlanParamsIn(StrictModel):
    """GPMP2 and RRT knobs; every one is optional and defaults to the engine's value."""

    mode: Literal[MODES] = knob_field(PlanParams, "mode")  # type: ignore[valid-type]
    init: Literal[INITS] = knob_field(PlanParams, "init")  # type: ignore[valid-type]
    step: float = knob_field(RRTSettings, "step")
    rrt_algorithm: Literal[tuple(sorted(RRT_ALGORITHMS))] = knob_field(  # type: ignore[valid-type]
        RRTSettings, "algorithm")
    goal_bias: float = knob_field(RRTSettings, "goal_bias")
    smooth: bool = knob_field(PlanParams, "smooth")
    safety_margin: float | None = knob_field(PlanParams, "safety_margin")
    turning_radius: float | None = knob_field(PlanParams, "turning_radius")
    n_support: int = knob_field(PlanParams, "n_support")
    detour_rounds: int = knob_field(PlanParams, "detour_rounds")
    final_pass: bool = knob_field(PlanParams, "final_pass")
    support_spacing: float | None = knob_field(PlanParams, "support_spacing")
    check_inter: int = knob_field(GPMP2Settings, "check_inter")
    obstacle_sigma: float = knob_field(GPMP2Settings, "obstacle_sigma")
    qc: float = knob_field(GPMP2Settings, "qc")
    max_iterations: int = knob_field(GPMP2Settings, "max_iterations")


class PlanRequest(StrictModel):
    """A planning problem: an inline ``maze`` or a library ``maze_id``, start, goal, knobs.

    ``start``, ``goal`` and ``robot_radius`` default to the maze's own (else radius 2.5 m).
    """

    model_config = ConfigDict(
        json_schema_extra=exactly_one("maze", "object", "maze_id", "string")
    )

    maze: MazeIn | None = Field(None, description="inline maze (instead of maze_id)")
    maze_id: MazeName | None = Field(None, description="a maze from the library (GET /api/mazes)")
    start: Point | None = Field(None, description="start [x, y], m (default: the maze's)")
    goal: Point | None = Field(None, description="goal [x, y], m (default: the maze's)")
    robot_radius: Radius | None = Field(
        None, description=f"{_RADIUS.help}, {_RADIUS.unit} (default: the maze's, else "
        f"{_RADIUS.default:g})", json_schema_extra=unit_extra(_RADIUS.unit),
    )
    planner: Literal[PLANNERS] = knob_field(  # type: ignore[valid-type]
        PlanParams, "planner", description=knob_of(PlanParams, "planner").help
        + "; planner rrt with params.rrt_algorithm rrtconnect or rrtstar is the old spelling "
        "of that planner")
    seed: int = knob_field(PlanParams, "seed")
    # the API's floor (TIME_LIMIT_MIN) over the engine's > 0, and where the server's cap is
    time_limit_s: float = knob_field(
        PlanParams, "time_limit_s", ge=TIME_LIMIT_MIN, description=knob_of(
            PlanParams, "time_limit_s").help.replace(":", " (the server caps it):", 1))
    params: PlanParamsIn = Field(default_factory=PlanParamsIn)
    trace: bool = Field(False, description="include the algorithm trace in the answer")
    start_heading_deg: float | None = Field(
        None, ge=-HEADING_MAX_DEG, le=HEADING_MAX_DEG, allow_inf_nan=False,
        json_schema_extra=unit_extra("deg"),
        description="the robot's heading at the start, degrees counter-clockwise from +x "
        "(east), for a robot already under way: GPMP2's start state moves that way "
        "(rrt-gpmp2, gpmp2); null: free",
    )
    warm_path: list[Point] | None = Field(
        None, min_length=2, max_length=WARM_PATH_MAX_POINTS,
        description="re-planning under way (rrt-gpmp2 only): an earlier path towards the "
        "goal, [[x, y], ...] in metres inside the map (the rest still to sail), kept where "
        "it is clear and re-planned by RRT where it collides; joined to start and goal",
    )

    @model_validator(mode="after")
    def _one_maze(self) -> PlanRequest:
        if (self.maze is None) == (self.maze_id is None):
            raise ValueError("give exactly one of 'maze' (inline) or 'maze_id' (library)")
        return self


class PlanResponse(BaseModel):
    """The same object ``rrt-gpmp2 plan --json`` prints. ``failure`` is an answer, not an error."""

    status: Literal["success", "failure"]
    reason: str | None = Field(description="why it failed (null on success)")
    path: list[list[float]] = Field(description="[[x, y], ...] in metres; empty on failure")
    metrics: dict[str, Any]
    trace: dict[str, Any] | None


# where an engine PlanError's field lives in a PlanRequest
_PLAN_FIELD_LOCS: dict[str, Loc] = {
    "start": ("start",),
    "goal": ("goal",),
    "robot_radius": ("robot_radius",),
    "time_limit_s": ("time_limit_s",),
    "planner": ("planner",),
    "seed": ("seed",),
    "init": ("params", "init"),
    "n_support": ("params", "n_support"),
    "detour_rounds": ("params", "detour_rounds"),
    "final_pass": ("params", "final_pass"),
    "support_spacing": ("params", "support_spacing"),
    "safety_margin": ("params", "safety_margin"),
    "turning_radius": ("params", "turning_radius"),
    "start_heading": ("start_heading_deg",),
    "warm_path": ("warm_path",),
    "rrt.algorithm": ("params", "rrt_algorithm"),
    "rrt": ("params",),
    "gpmp2": ("params",),
}


def plan_error(exc: PlanError, prefix: Loc = ("body",)) -> FieldError:
    """An engine ``PlanError`` as a ``FieldError`` at the request field it names."""
    loc = _PLAN_FIELD_LOCS.get(exc.field, (exc.field,))
    return FieldError((*prefix, *loc), exc.message)


Resolver = Callable[[str], Maze]


def to_plan_job(
    req: PlanRequest,
    resolve: Resolver,
    *,
    cap: int,
    max_time_limit_s: float,
    prefix: Loc = ("body",),
) -> PlanJob:
    """The engine job for a request; ``resolve(maze_id)`` raises ``LookupError`` if unknown."""
    if req.maze is not None:
        maze = to_maze(req.maze, cap=cap, loc=(*prefix, "maze"), name="inline")
    else:
        try:
            maze = resolve(req.maze_id or "")
        except LookupError as exc:
            raise FieldError((*prefix, "maze_id"), str(exc.args[0] if exc.args else exc)) from None
        if maze.blocked.size > cap:
            raise too_large((*prefix, "maze_id"), maze.blocked.size, cap)
    start = req.start if req.start is not None else maze.start
    goal = req.goal if req.goal is not None else maze.goal
    for name, value in (("start", start), ("goal", goal)):
        if value is None:
            raise FieldError(
                (*prefix, name), "field required: the maze has no default " + name,
                type="missing",
            )
    if maze.blocked.all():  # every start is in a wall (and the engine's checker fails on it)
        raise FieldError((*prefix, "start"), f"({start[0]:g}, {start[1]:g}) is inside an "
                         "obstacle: the maze has no free cell")
    radius = problem_radius(req.robot_radius, maze.robot_radius)
    p = req.params
    params = replace(
        _PLAN,
        planner=canonical(req.planner, p.rrt_algorithm),
        mode=p.mode,
        init=p.init,
        robot_radius=float(radius),
        seed=req.seed,
        time_limit_s=min(float(req.time_limit_s), float(max_time_limit_s)),
        rrt=replace(_RRT, algorithm=p.rrt_algorithm, step=p.step, goal_bias=p.goal_bias),
        gpmp2=replace(
            _GP, qc=p.qc, obstacle_sigma=p.obstacle_sigma, check_inter=p.check_inter,
            max_iterations=p.max_iterations,
        ),
        safety_margin=p.safety_margin,
        turning_radius=p.turning_radius,
        n_support=p.n_support,
        support_spacing=p.support_spacing,
        smooth=p.smooth,
        detour_rounds=p.detour_rounds,
        final_pass=p.final_pass,
        trace=req.trace,
        start_heading=None if req.start_heading_deg is None
        else heading_radians(req.start_heading_deg),
    )
    try:
        params.validate()
        # the work it implies, before a worker allocates any of it (planner.world.budget)
        budget.check_maze_radius(maze, params.robot_radius, margin=params.safety_margin)
    except PlanError as exc:
        raise plan_error(exc, prefix) from None
    warm = None if req.warm_path is None else to_warm_path(
        req.warm_path, maze, req.planner, (*prefix, "warm_path"))
    return PlanJob(maze, (float(start[0]), float(start[1])), (float(goal[0]), float(goal[1])),
                   params, warm_path=warm)


def to_warm_path(points: list[list[float]], maze: Maze, planner: str,
                 loc: Loc) -> tuple[tuple[float, float], ...]:
    """A request's ``warm_path`` for the engine (``app.warm.check_warm_path``), or a
    ``FieldError`` at ``loc`` (at the point, if one is at fault)."""
    try:
        return check_warm_path(points, maze, planner)
    except UnderWayError as exc:
        raise FieldError(loc if exc.index is None else (*loc, exc.index), exc.message) from None
