"""planner.core.params' knobs: every field has one, and the engine's validate(), the API's
schemas and the CLI's options take their defaults, ranges and help from it."""

from __future__ import annotations

import dataclasses
import math

import pytest

from app.cli import build_parser
from app.schemas import PlanParamsIn, PlanRequest, describe
from planner.core.errors import PlanError
from planner.core.params import (
    MAX_SUPPORTS,
    GPMP2Settings,
    PlanParams,
    RRTSettings,
    knob_of,
    knobs,
    problem_radius,
)

SETTINGS = (PlanParams, GPMP2Settings, RRTSettings)
# PlanParamsIn's fields that are another class's knob, or under another name
API_HOMES = {"step": (RRTSettings, "step"), "rrt_algorithm": (RRTSettings, "algorithm"),
             "goal_bias": (RRTSettings, "goal_bias"),
             **{n: (GPMP2Settings, n) for n in ("check_inter", "obstacle_sigma", "qc",
                                                "max_iterations")}}


@pytest.mark.parametrize("cls", SETTINGS)
def test_every_field_is_a_knob_with_help_and_its_default(cls):
    instance = cls()
    assert list(knobs(cls)) == [f.name for f in dataclasses.fields(cls)]
    for name, k in knobs(cls).items():
        assert k.help, name
        if not dataclasses.is_dataclass(getattr(instance, name)):
            assert k.default == getattr(instance, name), name
        if k.choices is not None:
            assert k.default in k.choices, name


def test_knob_of_names_the_field():
    k = knob_of(PlanParams, "robot_radius")
    assert (k.name, k.default, k.unit, k.lo, k.hi) == ("robot_radius", 2.5, "m", 0, 1000.0)
    with pytest.raises(KeyError):
        knob_of(PlanParams, "no_such_knob")


def _ranged():
    for cls in SETTINGS:
        for name, k in knobs(cls).items():
            if k.lo is not None or k.hi is not None:
                yield cls, name, k


def _params(cls, name, value) -> PlanParams:
    if cls is PlanParams:
        return PlanParams(**{name: value})
    section = "rrt" if cls is RRTSettings else "gpmp2"
    return PlanParams(**{section: cls(**{name: value})})


@pytest.mark.parametrize(("cls", "name", "k"), list(_ranged()),
                         ids=[f"{c.__name__}.{n}" for c, n, _ in _ranged()])
def test_validate_holds_the_knob_range(cls, name, k):
    """At each bound a plan's params are valid; just beyond it they are not."""
    whole = isinstance(k.default, int) and not isinstance(k.default, bool)
    step = 1 if whole else max(1e-9, abs(k.lo or k.hi or 1.0) * 1e-6)
    field = name if cls is PlanParams else ("rrt" if cls is RRTSettings else "gpmp2")
    for bound, beyond in ((k.lo, -step), (k.hi, step)):
        if bound is None:
            continue
        inside = bound + (step if (bound == k.lo and k.lo_open) else 0)
        _params(cls, name, int(inside) if whole else inside).validate()
        with pytest.raises(PlanError) as info:
            _params(cls, name, bound + beyond if not (bound == k.lo and k.lo_open)
                    else bound).validate()
        assert info.value.field == field


def test_the_api_fields_are_the_knobs():
    specs = {s.name: s for s in describe(PlanParamsIn)}
    assert set(specs) == set(PlanParamsIn.model_fields)
    for name, spec in specs.items():
        cls, knob_name = API_HOMES.get(name, (PlanParams, name))
        k = knob_of(cls, knob_name)
        assert (spec.default, spec.unit, spec.description) == (k.default, k.unit, k.help), name
        assert (spec.minimum, spec.maximum) == (k.lo, k.hi), name
        if k.choices:
            assert set(spec.choices) == set(k.choices), name
    assert specs["n_support"].maximum == MAX_SUPPORTS  # not 2000 any more
    request = {s.name: s for s in describe(PlanRequest)}
    for name in ("seed", "time_limit_s"):
        k = knob_of(PlanParams, name)
        assert (request[name].default, request[name].maximum) == (k.default, k.hi)
    assert request["time_limit_s"].minimum == 0.01  # the API's floor over the engine's > 0
    radius = knob_of(PlanParams, "robot_radius")
    assert (request["robot_radius"].minimum, request["robot_radius"].maximum) == (radius.lo,
                                                                                   radius.hi)
    assert f"else {radius.default:g}" in request["robot_radius"].description


def test_the_cli_defaults_are_the_knobs():
    args = build_parser().parse_args(["plan", "--maze", "paper-1"])
    for option, (cls, name) in {"planner": (PlanParams, "planner"), "mode": (PlanParams, "mode"),
                                "init": (PlanParams, "init"), "seed": (PlanParams, "seed"),
                                "time_limit": (PlanParams, "time_limit_s"),
                                "detour_rounds": (PlanParams, "detour_rounds"),
                                "rrt": (RRTSettings, "algorithm"),
                                "step": (RRTSettings, "step")}.items():
        assert getattr(args, option) == knob_of(cls, name).default, option
    assert (args.robot_radius, args.turning_radius) == (None, None)


def test_problem_radius_falls_back_to_the_maze_then_the_knob():
    assert problem_radius(1.5, 0.4) == 1.5
    assert problem_radius(None, 0.4) == 0.4
    assert problem_radius(None, None) == knob_of(PlanParams, "robot_radius").default


def test_range_text():
    assert knob_of(PlanParams, "n_support").range_text() == "between 2 and 10000"
    assert knob_of(PlanParams, "time_limit_s").range_text() == "> 0 and at most 3600 s"
    assert knob_of(PlanParams, "seed").problem(-1) == "must be between 0 and 2147483647"
    assert knob_of(PlanParams, "robot_radius").problem(math.inf) is not None
    assert knob_of(GPMP2Settings, "lambda_upper").problem(math.inf) is None  # no range
