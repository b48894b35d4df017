"""``POST /api/export``: a path as a file an autopilot, a map or ROS loads.

The request and response models live here rather than in ``schemas.py`` as this resource is
the only one that uses them (and so the route merges without touching the shared models).
"""

from __future__ import annotations

import re
from typing import Annotated, Any

from fastapi import APIRouter, Request
from fastapi.concurrency import run_in_threadpool
from fastapi.responses import Response
from pydantic import Field, field_validator, model_validator

from planner.core.errors import PlanError
from planner.core.params import PlanParams, knob_of, problem_radius
from planner.world import budget
from planner.world.georef import GeoOrigin

from ..jobs import export_chart_file, export_file
from ..schemas import (
    PATH_MAX_POINTS,
    FieldError,
    MazeIn,
    MazeName,
    MessageOut,
    OriginIn,
    Point,
    Radius,
    ValidationErrorOut,
    to_maze,
)
from ..schemas.chart import NOT_FOR_NAVIGATION, ChartFieldsIn, LatLon, chart_radius, to_chart_job
from .charts import chart_entry
from .common import (
    CHECK_TIMEOUT_S,
    ClientGone,
    SafeJSONResponse,
    in_worker,
    resolver,
    settings_of,
    store_of,
    worker_refusal,
)

router = APIRouter(tags=["export"])

_RADIUS = knob_of(PlanParams, "robot_radius")
Seconds = Annotated[float, Field(ge=0, le=1e7, allow_inf_nan=False)]


def _formats() -> dict:
    """The planner's format registries (``planner.export.FORMATS`` and ``BUNDLES``, the nav2
    map as a zip of its YAML and image): every format it writes is offered here, with no list
    of our own (read on first use: the API starts without it)."""
    from planner import export

    return {**export.FORMATS, **export.BUNDLES}


def _format_schema(schema: dict) -> None:
    """The OpenAPI ``format`` field: the registry's names and titles."""
    formats = _formats().values()
    schema["enum"] = [f.name for f in formats]
    schema["description"] = "; ".join(
        f"{f.name}: {f.title}{'' if f.geographic else ' (not geographic)'}" for f in formats
    ) + ". The geographic ones need an origin: the maze's, or the chart's"


class ExportRequest(ChartFieldsIn):
    """A path (e.g. ``path`` of a ``POST /api/plan`` answer) and the maze or chart it was
    planned in.

    The path must keep ``robot_radius`` from every wall (checked); the maze also gives the
    default ``origin`` and radius. ``sailed`` with ``sailed_times_s`` (``mission.real_path``
    and ``mission.times`` of ``POST /api/simulate``) adds the boat's track to ``.gpx``,
    ``.geojson`` and ``.mcap``. On a chart (``chart_id`` with the plan's ``bbox``,
    ``resolution`` and vessel fields) the path is ``path_geo`` (``[lat, lon]``) or ``path``
    in the window's metres, and the chart is the geo-reference. NOT FOR NAVIGATION.
    """

    format: str = Field(json_schema_extra=_format_schema)
    path: list[Point] | None = Field(
        None, min_length=2, max_length=PATH_MAX_POINTS,
        description="[[x, y], ...] in metres, inside the maze (or the chart's window) and with "
        "at least two distinct points (a collision check of the path is what rejects one "
        "that is not: 422 at path)")
    path_geo: list[LatLon] | None = Field(
        None, min_length=2, max_length=PATH_MAX_POINTS,
        description="with chart_id, instead of path: [[lat, lon], ...] degrees (path_geo of a "
        "POST /api/plan answer on the same chart)")
    maze: MazeIn | None = Field(None, description="inline maze (instead of maze_id)")
    maze_id: MazeName | None = Field(None, description="a maze from the library")
    origin: OriginIn | None = Field(None, description="geo-reference (default: the maze's; "
                                    "not with chart_id, which is its own)")
    robot_radius: Radius | None = Field(None, description=f"{_RADIUS.unit} (default: the "
                                        f"maze's, else {_RADIUS.default:g}; on a chart the "
                                        "vessel's mission radius)")
    sailed: list[Point] | None = Field(None, min_length=2, max_length=PATH_MAX_POINTS,
                                       description="the sailed track, m")
    sailed_times_s: list[Seconds] | None = Field(
        None, min_length=2, max_length=PATH_MAX_POINTS,
        description="seconds of each sailed point: one per point of sailed")
    name: str | None = Field(None, max_length=100, description="mission name (default: the "
                             "maze's or the chart's)")

    @field_validator("format")
    @classmethod
    def _known(cls, value: str) -> str:
        if value not in _formats():
            raise ValueError(f"unknown format {value!r}: one of {', '.join(_formats())}")
        return value

    @model_validator(mode="after")
    def _consistent(self) -> ExportRequest:
        given = [n for n in ("maze", "maze_id", "chart_id") if getattr(self, n) is not None]
        if len(given) != 1:
            raise ValueError("give exactly one of 'maze' (inline), 'maze_id' (library) or "
                             "'chart_id' (a chart)")
        if (self.path is None) == (self.path_geo is None):
            raise ValueError("give exactly one of 'path' (metres) or 'path_geo' ([lat, lon], "
                             "with chart_id)")
        if self.chart_id is None and (self.path_geo is not None or self.chart_only_fields()):
            extra = ["path_geo"] * (self.path_geo is not None) + self.chart_only_fields()
            raise ValueError(f"{', '.join(extra)} apply to a chart (chart_id) only")
        if self.chart_id is not None and self.origin is not None:
            raise ValueError("a chart is its own geo-reference: 'origin' does not apply")
        if (self.sailed is None) != (self.sailed_times_s is None):
            raise ValueError("give 'sailed' and 'sailed_times_s' together")
        if self.sailed is not None and len(self.sailed) != len(self.sailed_times_s or []):
            raise ValueError("'sailed_times_s' needs one time per point of 'sailed'")
        return self


_SAFE_NAME = re.compile(r"[^A-Za-z0-9_.-]+")


@router.post(
    "/export",
    summary="Export a path as a mission, map or ROS file",
    response_class=Response,
    responses={
        200: {"description": "the file, as an attachment",
              "content": {"application/json": {}, "text/plain": {}, "application/geo+json": {},
                          "application/gpx+xml": {}, "application/octet-stream": {}}},
        413: {"model": ValidationErrorOut, "description": "maze or request body too large"},
        422: {"model": ValidationErrorOut, "description": "a field is invalid (loc names it)"},
        501: {"model": MessageOut, "description": "this server lacks the format's library"},
    },
)
async def post_export(body: ExportRequest, request: Request) -> Response:
    """The file for ``format``; waypoint formats carry the path thinned (Douglas-Peucker,
    every chord checked free) to what its curvature needs. The radius and the path are sized
    against the work budget here; the check and the file are made in a worker. On a chart
    the worker loads its window (as the plan did) and the file is geo-referenced by it."""
    from planner import export

    fmt = export.format_named(body.format)
    missing = export.missing_modules(fmt)
    if missing:
        return SafeJSONResponse(
            {"detail": f"this server cannot write {fmt.suffix}: it needs {', '.join(missing)} "
                       "(part of the base install: reinstall with pip install -e .)"},
            status_code=501)
    made = _chart_export(body, request, fmt) if body.chart_id else _maze_export(body, request, fmt)
    try:
        content, name = await made
    except ClientGone:
        return Response(status_code=499)
    except PlanError as exc:  # the worker ran out of memory, or a budget of the engine's
        raise worker_refusal(exc) from None
    except ValueError as exc:
        raise FieldError(("body", "path" if body.path is not None else "path_geo"),
                         str(exc)) from None
    filename = fmt.filename(_SAFE_NAME.sub("_", name).strip("._") or "path")
    headers = {"Content-Disposition": f'attachment; filename="{filename}"'}
    if body.chart_id:
        headers["X-Notice"] = NOT_FOR_NAVIGATION
    return Response(content, media_type=fmt.media_type, headers=headers)


async def _maze_export(body: ExportRequest, request: Request, fmt: Any) -> tuple:
    """``(content, name)`` of a path in a maze (inline or from the library)."""
    settings = settings_of(request)
    if body.maze is not None:
        maze = await run_in_threadpool(to_maze, body.maze, cap=settings.cell_cap,
                                       loc=("body", "maze"), name="inline")
    else:
        try:
            maze = resolver(store_of(request))(body.maze_id or "")
        except LookupError as exc:
            raise FieldError(("body", "maze_id"), str(exc.args[0] if exc.args else exc)) from None
        if maze.blocked.size > settings.cell_cap:
            raise FieldError(("body", "maze_id"), f"maze has {maze.blocked.size} cells, over "
                             f"the limit of {settings.cell_cap}", status=413, type="too_large")
    origin = maze.origin if body.origin is None else GeoOrigin(**body.origin.model_dump())
    if fmt.geographic and origin is None:
        raise FieldError(("body", "origin"), f"{fmt.suffix} is geographic: give an origin "
                         "{lat, lon, heading_deg} here or in the maze", type="missing")
    radius = problem_radius(body.robot_radius, maze.robot_radius)
    try:
        budget.check_maze_radius(maze, float(radius))
    except PlanError as exc:
        raise FieldError(("body", "robot_radius"), exc.message) from None
    try:
        budget.check_path(body.path, maze.resolution)
    except PlanError as exc:
        raise FieldError(("body", "path"), exc.message) from None
    return await in_worker(
        request, export_file, body.format, maze, body.path, float(radius), origin,
        body.sailed, body.sailed_times_s, body.name,
        work_cells=budget.padded_cells(maze.width, maze.height, maze.resolution, radius))


async def _chart_export(body: ExportRequest, request: Request, fmt: Any) -> tuple:
    """``(content, name)`` of a path on a chart's window, in a worker (which sizes the
    window and the path against the budget before it loads or checks anything)."""
    entry = chart_entry(request, body.chart_id or "", ("body", "chart_id"))
    if entry.kind == "nav2" and (fmt.geographic or body.path_geo is not None):
        field = "format" if fmt.geographic else "path_geo"
        raise FieldError(("body", field), f"chart {entry.id!r} is a nav2 map, which is not "
                         f"geo-referenced: {fmt.suffix} and path_geo need latitudes and "
                         "longitudes")
    chart = to_chart_job(body, entry, radius=chart_radius(body.robot_radius))
    frame, points = ("geo", body.path_geo) if body.path_geo is not None else ("local", body.path)
    return await in_worker(
        request, export_chart_file, body.format, chart, points, frame, body.sailed,
        body.sailed_times_s, body.name,
        timeout=CHECK_TIMEOUT_S + settings_of(request).chart_load_s)
