"""The schemas' shared parts: ``FieldError``, the ranges, the field types, ``StrictModel``."""

from __future__ import annotations

import dataclasses
from typing import Annotated, Any

from pydantic import BaseModel, ConfigDict, Field, WithJsonSchema

from planner.core.params import MAX_TIME_LIMIT, PlanParams, knob_of
from planner.world.maze import MAX_COORD, MAX_RESOLUTION, MIN_RESOLUTION

from ..store import NAME_PATTERN

Loc = tuple[str | int, ...]


class FieldError(Exception):
    """A request field is wrong: answered as ``{"detail": [{"loc", "msg", "type"}]}``."""

    def __init__(self, loc: Loc, msg: str, *, status: int = 422, type: str = "value_error"):
        super().__init__(f"{'.'.join(map(str, loc))}: {msg}")
        self.loc = tuple(loc)
        self.msg = msg
        self.status = status
        self.type = type

    def detail(self) -> list[dict]:
        return [{"loc": list(self.loc), "msg": self.msg, "type": self.type}]


# ----------------------------------------------------------------------------- ranges
# the plan's knobs' ranges are planner.core.params' (knob_field); these are the rest, and
# the names the API's modules have used for them
COORD_MAX = MAX_COORD  # m, any coordinate (1e7; planner.world.maze checks maze files the same)
RESOLUTION_MAX = MAX_RESOLUTION  # m per cell (1000)
RESOLUTION_MIN = MIN_RESOLUTION  # m per cell (planner.world.maze)
PATH_MAX_POINTS = 100_000
_RADIUS = knob_of(PlanParams, "robot_radius")
RADIUS_MAX = _RADIUS.hi  # m (1000: planner.core.params.MAX_RADIUS)
TIME_LIMIT_MAX = MAX_TIME_LIMIT  # s (the server also caps it at settings.max_time_limit_s)
# s: the API's floor, over the engine's > 0: the RRT alone refuses a budget already spent
TIME_LIMIT_MIN = 0.01

Finite = Annotated[float, Field(allow_inf_nan=False)]
Coord = Annotated[float, Field(ge=-COORD_MAX, le=COORD_MAX, allow_inf_nan=False)]
Point = Annotated[
    list[Coord], Field(min_length=2, max_length=2, description="[x, y] in metres (world frame)")
]
Radius = Annotated[float, Field(ge=_RADIUS.lo, le=_RADIUS.hi, allow_inf_nan=False)]
# the pattern is documented (clients and fuzzers see it) but checked by the engine's parser,
# whose messages name the row, column and character
GridRow = Annotated[
    str, WithJsonSchema({"type": "string", "minLength": 1, "pattern": "^[.GS@#OTW]+$"})
]
MazeName = Annotated[str, Field(
    pattern=NAME_PATTERN,
    description="a maze in the library (GET /api/mazes); a well-formed name that is not "
    "there is a 422 naming this field: the schema cannot know the library's contents")]
# Moving AI text: the documented pattern is the header's shape (``height N``, ``width N``,
# then a ``map`` line); the engine's parser checks it, with messages naming the problem
MovingAIText = Annotated[str, WithJsonSchema({
    "type": "string", "minLength": 1,
    "pattern": "height [0-9]+[\\s\\S]*width [0-9]+[\\s\\S]*\\nmap\\r?\\n",
})]


def unit_extra(unit: str) -> dict:
    return {"unit": unit}


def knob_field(cls: type, name: str, **changes: Any) -> Any:
    """A pydantic ``Field`` from the engine's knob ``name`` of ``cls`` (``planner.core.params``:
    ``PlanParams``, ``GPMP2Settings``, ``RRTSettings``): its default, range (``ge``/``gt``,
    ``le``), unit and help as the description; a float is finite. ``changes`` override
    them (``ge=...`` replaces the knob's lower bound, ``description=None`` drops the help)."""
    k = knob_of(cls, name)
    kind = next(f.type for f in dataclasses.fields(cls) if f.name == name)
    kwargs: dict[str, Any] = {"default": k.default, "description": k.help or None}
    if k.lo is not None:
        kwargs["gt" if k.lo_open else "ge"] = k.lo
    if k.hi is not None:
        kwargs["le"] = k.hi
    if "float" in str(kind):
        kwargs["allow_inf_nan"] = False
    if k.unit:
        kwargs["json_schema_extra"] = unit_extra(k.unit)
    if "ge" in changes or "gt" in changes:
        kwargs.pop("ge", None)
        kwargs.pop("gt", None)
    kwargs.update(changes)
    return Field(**kwargs)


class StrictModel(BaseModel):
    model_config = ConfigDict(strict=True, extra="forbid")


def exactly_one(*names_and_types: str) -> dict:
    """JSON schema of "exactly one of these fields is given (not null)", for
    ``(name, type, name, type, ...)``, which the models check in a validator: documented, so
    that clients and fuzzers know it too."""
    pairs = zip(names_and_types[::2], names_and_types[1::2], strict=True)
    return {"oneOf": [{"required": [n], "properties": {n: {"type": t}}} for n, t in pairs]}
