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
from planner.usv.params import DEFAULT_VESSEL
from planner.world import budget
from planner.world.maze import Maze

from ..chart_store import ChartEntry
from ..jobs import ChartPlanJob, PlanJob
from ..warm import HEADING_MAX_DEG, UnderWayError, check_warm_path, heading_radians
from ..warm import MAX_POINTS as WARM_PATH_MAX_POINTS
from .chart import ChartFieldsIn, LatLon, chart_radius, to_chart_job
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


class PlanRequest(ChartFieldsIn):
    """A planning problem: an inline ``maze``, a library ``maze_id`` or a ``chart_id``, start,
    goal, knobs.

    ``start``, ``goal`` and ``robot_radius`` default to the maze's own (else radius 2.5 m).
    On a chart: ``start_geo`` and ``goal_geo`` (or ``start`` and ``goal`` in metres of the
    window, a nav2 map's only frame), the window (``bbox``, ``resolution``) and the vessel
    (``draft``, ``ukc``, ``air_draft``, ``robot_radius``). NOT FOR NAVIGATION.
    """

    model_config = ConfigDict(json_schema_extra=exactly_one(
        "maze", "object", "maze_id", "string", "chart_id", "string"))

    maze: MazeIn | None = Field(None, description="inline maze (instead of maze_id)")
    maze_id: MazeName | None = Field(None, description="a maze from the library (GET /api/mazes)")
    start: Point | None = Field(None, description="start [x, y], m (default: the maze's; on a "
                                "chart, metres in the window's frame)")
    goal: Point | None = Field(None, description="goal [x, y], m (default: the maze's; on a "
                               "chart, metres in the window's frame)")
    start_geo: LatLon | None = Field(
        None, description="with chart_id: the start, [lat, lon] degrees; on land, too "
        "shallow or too near a hazard it is a 422 here saying how far the nearest navigable "
        "water is")
    goal_geo: LatLon | None = Field(None, description="with chart_id: the goal, [lat, lon] "
                                    "degrees (checked as start_geo is)")
    robot_radius: Radius | None = Field(
        None, description=f"{_RADIUS.help}, {_RADIUS.unit} (default: the maze's, else "
        f"{_RADIUS.default:g}; on a chart, the vessel's mission radius: the hull's reach plus "
        "the tracking margin)", json_schema_extra=unit_extra(_RADIUS.unit),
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
        given = [n for n in ("maze", "maze_id", "chart_id") if getattr(self, n) is not None]
        if len(given) != 1:
            raise ValueError("give exactly one of 'maze' (inline), 'maze_id' (library) or "
                             "'chart_id' (a chart)")
        problem = self._chart_problem() if self.chart_id else self._maze_problem()
        if problem:
            raise ValueError(problem)
        return self

    def _maze_problem(self) -> str | None:
        extra = self.chart_only_fields() + [n for n in ("start_geo", "goal_geo")
                                            if getattr(self, n) is not None]
        return f"{', '.join(extra)} apply to a chart (chart_id) only" if extra else None

    def _chart_problem(self) -> str | None:
        geo = (self.start_geo is not None, self.goal_geo is not None)
        local = (self.start is not None, self.goal is not None)
        if self.warm_path is not None:
            return "warm_path applies to a maze, not to a chart"
        if any(geo) and any(local):
            return ("give start_geo and goal_geo ([lat, lon]) or start and goal (metres in "
                    "the chart's window), not both")
        if not all(geo) and not all(local):
            return "a plan on a chart needs start_geo and goal_geo ([lat, lon] degrees)"
        return None


class PlanResponse(BaseModel):
    """The same object ``rrt-gpmp2 plan --json`` prints. ``failure`` is an answer, not an error.

    A plan on a chart adds ``path_geo``, ``provenance`` and ``notice`` (and its ``metrics``
    the check against the chart's vectors: ``vector_clear``, ``vector_clearance_m``)."""

    status: Literal["success", "failure"]
    reason: str | None = Field(description="why it failed (null on success)")
    path: list[list[float]] = Field(description="[[x, y], ...] in metres; empty on failure")
    metrics: dict[str, Any]
    trace: dict[str, Any] | None
    path_geo: list[list[float]] | None = Field(
        None, description="on a chart: the path as [[lat, lon], ...] degrees (empty on failure "
        "or on a nav2 map); absent for a maze")
    provenance: dict[str, Any] | None = Field(
        None, description="on a chart: where it comes from (S-57: cell, edition, update, issue "
        "date, scale...); absent for a maze")
    notice: str | None = Field(None, description="on a chart: NOT FOR NAVIGATION")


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
    params = plan_params(req, float(radius), max_time_limit_s, prefix)
    try:
        # the work it implies, before a worker allocates any of it (planner.world.budget)
        budget.check_maze_radius(maze, params.robot_radius, margin=params.safety_margin)
    except PlanError as exc:
        raise plan_error(exc, prefix) from None
    warm = None if req.warm_path is None else to_warm_path(
        req.warm_path, maze, req.planner, (*prefix, "warm_path"))
    return PlanJob(maze, (float(start[0]), float(start[1])), (float(goal[0]), float(goal[1])),
                   params, warm_path=warm)


def to_chart_plan_job(req: PlanRequest, entry: ChartEntry, *, max_time_limit_s: float,
                      preset: str | None = None, prefix: Loc = ("body",)) -> ChartPlanJob:
    """The worker's job for a plan on the chart ``entry`` (``req.chart_id``): the window
    sized here (``to_chart_job``), the vessel of boat ``preset`` (default the WAM-V 20)."""
    preset = preset or DEFAULT_VESSEL
    radius = chart_radius(req.robot_radius, preset)
    chart = to_chart_job(req, entry, radius=radius, preset=preset, prefix=prefix)
    params = plan_params(req, radius, max_time_limit_s, prefix)
    if req.start_geo is not None and req.goal_geo is not None:
        return ChartPlanJob(chart, tuple(req.start_geo), tuple(req.goal_geo), params, "geo")
    return ChartPlanJob(chart, tuple(req.start or ()), tuple(req.goal or ()), params, "local")


def plan_params(req: PlanRequest, radius: float, max_time_limit_s: float,
                prefix: Loc = ("body",)) -> PlanParams:
    """The engine's ``PlanParams`` for the request's knobs and ``radius``, validated (a
    ``FieldError`` at the knob at fault); the time limit capped by the server's."""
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
    except PlanError as exc:
        raise plan_error(exc, prefix) from None
    return params


def to_warm_path(points: list[list[float]], maze: Maze, planner: str,
                 loc: Loc) -> tuple[tuple[float, float], ...]:
    """A request's ``warm_path`` for the engine (``app.warm.check_warm_path``), or a
    ``FieldError`` at ``loc`` (at the point, if one is at fault)."""
    try:
        return check_warm_path(points, maze, planner)
    except UnderWayError as exc:
        raise FieldError(loc if exc.index is None else (*loc, exc.index), exc.message) from None
