"""Health, ``GET /api/planners`` (generated from the request models) and the error bodies."""

from __future__ import annotations

import types
import typing
from typing import Annotated, Any, Literal

import annotated_types as at
from pydantic import BaseModel, Field

from planner.core.params import PLANNERS
from planner.core.planners import SPECS

from .common import TIME_LIMIT_MAX
from .plan import PlanParamsIn, PlanRequest
from .simulate import SimulateRequest


class Health(BaseModel):
    status: Literal["ok"]
    version: str
    workers: int
    in_flight: int = Field(description="plans running or queued")
    capacity: int = Field(description="workers + queue size")


class ParamSpec(BaseModel):
    """One form field: its type, default, range (inclusive unless exclusive_*) and choices."""

    name: str
    type: Literal["number", "integer", "boolean", "string", "point"]
    default: Any = None
    nullable: bool = False
    minimum: int | float | None = None
    maximum: int | float | None = None
    exclusive_minimum: int | float | None = None
    exclusive_maximum: int | float | None = None
    choices: list[str] | None = None
    unit: str | None = None
    description: str | None = None


class PlannerInfo(BaseModel):
    name: str
    title: str = Field(description="what the scene and the docs call it")
    description: str
    params: list[str] = Field(description="the params this planner uses")


class PlannersResponse(BaseModel):
    planners: list[PlannerInfo]
    max_time_limit_s: float = Field(description="this server's cap on time_limit_s")
    request: list[ParamSpec] = Field(description="top-level fields of POST /api/plan")
    params: list[ParamSpec] = Field(description="fields of the 'params' object")
    simulate: list[ParamSpec] = Field(description="disturbance fields of POST /api/simulate")


_GPMP2_KNOBS = ["init", "n_support", "support_spacing", "check_inter", "obstacle_sigma", "qc",
                "max_iterations", "safety_margin", "turning_radius"]
_RRT_KNOBS = ["step", "rrt_algorithm", "goal_bias"]
_PLANNER_KNOBS = {
    "rrt-gpmp2": [*_GPMP2_KNOBS, *_RRT_KNOBS, "smooth", "detour_rounds", "final_pass"],
    "gpmp2": list(_GPMP2_KNOBS),
    "rrt": _RRT_KNOBS,  # its rrt_algorithm: the old spelling of rrtconnect and rrtstar
    "rrtconnect": ["step", "goal_bias"],
    "rrtstar": ["step", "goal_bias"],
}
PLANNER_INFO = [
    PlannerInfo(name=name, title=spec.title,
                description=spec.text,
                params=_PLANNER_KNOBS[name])
    for name, spec in SPECS.items()
]


def _kind(annotation: Any) -> tuple[str, bool, list[str] | None]:
    """``(type, nullable, choices)`` of a field annotation."""
    args = typing.get_args(annotation)
    origin = typing.get_origin(annotation)
    if origin in (typing.Union, types.UnionType):
        kind, _, choices = _kind(next(a for a in args if a is not type(None)))
        return kind, type(None) in args, choices
    if origin is Annotated:
        return _kind(args[0])
    if origin is Literal:
        return "string", False, [str(a) for a in args]
    if origin is list:
        return "point", False, None
    names = {bool: "boolean", int: "integer", float: "number", str: "string"}
    return names.get(annotation, "string"), False, None


def describe(model: type[BaseModel], names: list[str] | None = None,
             overrides: dict[str, dict] | None = None) -> list[ParamSpec]:
    """Form-field specs generated from a model's own constraints (so they always match)."""
    out = []
    for name, info in model.model_fields.items():
        if names is not None and name not in names:
            continue
        kind, nullable, choices = _kind(info.annotation)
        spec: dict[str, Any] = {
            "name": name, "type": kind, "nullable": nullable, "choices": choices,
            "description": info.description,
        }
        if not info.is_required() and info.default_factory is None:
            spec["default"] = info.default
        extra = info.json_schema_extra if isinstance(info.json_schema_extra, dict) else {}
        spec["unit"] = extra.get("unit")
        spec.update(_bounds(info.annotation, info.metadata))
        spec.update((overrides or {}).get(name, {}))
        out.append(ParamSpec(**spec))
    return out


_BOUND_KEYS = {at.Ge: ("minimum", "ge"), at.Gt: ("exclusive_minimum", "gt"),
               at.Le: ("maximum", "le"), at.Lt: ("exclusive_maximum", "lt")}


def _bounds(annotation: Any, metadata: list) -> dict:
    """Numeric bounds of a field (of each component, for a point), wherever pydantic keeps them."""
    found: dict = {}

    def take(items: Any) -> None:
        for m in items:
            key = _BOUND_KEYS.get(type(m))
            if key is not None:
                found.setdefault(key[0], getattr(m, key[1]))
            elif hasattr(m, "metadata"):  # a FieldInfo inside Annotated
                take(m.metadata)

    def walk(a: Any) -> None:
        if typing.get_origin(a) is Annotated:
            take(a.__metadata__)
        for arg in typing.get_args(a):
            walk(arg)

    take(metadata)
    walk(annotation)
    return found


def planners_response(max_time_limit_s: float) -> PlannersResponse:
    limit = min(TIME_LIMIT_MAX, max_time_limit_s)
    return PlannersResponse(
        planners=PLANNER_INFO,
        request=describe(
            PlanRequest, ["start", "goal", "robot_radius", "planner", "seed", "time_limit_s",
                          "trace", "start_heading_deg"],
            {"time_limit_s": {"description": f"wall-clock budget of the plan, s; this server "
                                             f"caps it at {limit:g}"},
             "planner": {"choices": list(PLANNERS)}},
        ),
        max_time_limit_s=limit,
        params=describe(PlanParamsIn),
        simulate=describe(SimulateRequest, ["current", "wind", "speed", "max_time_s"]),
    )




class ErrorItem(BaseModel):
    loc: list[str | int]
    msg: str
    type: str


class ValidationErrorOut(BaseModel):
    """422 (and 413 for an over-sized maze or body): what is wrong, and where."""

    detail: list[ErrorItem]


class MessageOut(BaseModel):
    """403, 404, 503, 507: a sentence."""

    detail: str
