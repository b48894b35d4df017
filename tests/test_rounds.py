"""Tests for planner.rounds: when the margin round, the detour rounds and the final pass
run, and which of their paths are kept (rules over plan metrics; the rounds themselves are
tested through ``plan`` in test_pipeline.py)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from planner import rounds
from planner.problem import PlanParams, PlanResult
from planner.trace import Trace


def _m(sharp: int, cmax: float, length: float, ok: bool = True, route: float = 97.0) -> dict:
    return {"success": ok, "sharp_turns": sharp, "curvature_max_deg_per_m": cmax,
            "path_length_m": length, "init_length_m": route, "sharp_turn_limit_deg_per_m": 30.0}


def test_detour_length_cap():
    assert rounds.detour_length_cap(_m(4, 60.0, 100.0, route=99.0)) == pytest.approx(102.0)
    # the first path already 3 % over its route: a detour may add at most 1.5 % more
    assert rounds.detour_length_cap(_m(4, 60.0, 100.0, route=97.0)) == pytest.approx(101.365)


def test_detour_better():
    first = _m(4, 60.0, 100.0, route=99.0)
    better = rounds.detour_better
    assert better(_m(0, 25.0, 101.0), first, first)
    assert better(_m(0, 29.0, 102.0), first, first)
    assert better(_m(1, 31.0, 100.0), first, first)  # mild, gentler, fewer
    assert better(_m(4, 37.5, 100.0), first, first)  # mild (1.25 x 30), as many
    assert not better(_m(1, 38.0, 100.0), first, first)  # still severe
    assert not better(_m(5, 33.0, 100.0), first, first)  # mild but more sharp turns
    assert not better(_m(0, 25.0, 102.5), first, first)  # over 2 % longer
    assert not better(_m(0, 25.0, 90.0, ok=False), first, first)
    best = _m(2, 32.0, 101.0)  # measured against the best so far, the length against the first
    assert not better(_m(2, 33.0, 100.0), best, first)
    assert better(_m(2, 31.0, 101.9), best, first)
    assert not better(_m(0, 25.0, 101.5), first, _m(4, 60.0, 100.0, route=97.0))  # > 1.045 x


def test_turns_to_avoid_are_the_severe_ones_if_any():
    sharp = [[1.0, 1.0, 32.0, 0.5], [2.0, 2.0, 49.0, 0.5], [3.0, 3.0, 37.0, 0.5]]
    np.testing.assert_array_equal(rounds.turns_to_avoid(sharp, 30.0), [sharp[1]])
    mild = [sharp[0], sharp[2]]  # 37 <= 1.25 x 30: polishing may widen these
    np.testing.assert_array_equal(rounds.turns_to_avoid(mild, 30.0), mild)
    assert rounds.turns_to_avoid([], 30.0).shape == (0, 4)


def test_places_to_avoid_leave_the_start_and_goal_alone():
    pts = np.array([[1.0, 1.0], [10.0, 10.0], [19.0, 19.5], [3.2, 1.0], [2.9, 1.0]])
    out = rounds.places_to_avoid(pts, np.array([1.0, 1.5]), np.array([20.0, 20.0]), 1.0)
    np.testing.assert_array_equal(out, [[10.0, 10.0], [3.2, 1.0]])  # 2.26 m off; not 1.96
    assert rounds.places_to_avoid(np.zeros((0, 2)), np.zeros(2), np.ones(2), 1.0).shape == (0, 2)


def test_detours_only_for_the_geodesic_rrt_gpmp2_with_sharp_turns():
    sharp = PlanResult("success", None, np.zeros((2, 2)), {"sharp_turns": 3}, Trace())
    assert rounds.detours_apply(PlanParams(), sharp)
    for params in (PlanParams(init="straight"), PlanParams(planner="gpmp2"),
                   PlanParams(detour_rounds=0)):
        assert not rounds.detours_apply(params, sharp)
    smooth = replace(sharp, metrics={"sharp_turns": 0})
    assert not rounds.detours_apply(PlanParams(), smooth)
    many = rounds.DETOUR_MAX_SHARP
    assert rounds.detours_apply(PlanParams(), replace(sharp, metrics={"sharp_turns": many}))
    assert not rounds.detours_apply(PlanParams(),
                                       replace(sharp, metrics={"sharp_turns": many + 1}))
    assert not rounds.detours_apply(PlanParams(), replace(sharp, status="failure"))


def test_final_pass_keeps_a_path_better_on_one_and_worse_on_none():
    kept = {"path_length_m": 100.0, "curvature_max_deg_per_m": 60.0, "sharp_turns": 10}

    def kept_if(**changes) -> bool:
        return rounds.final_pass_kept({**kept, **changes}, kept)

    assert kept_if(path_length_m=99.0, curvature_max_deg_per_m=59.0, sharp_turns=9)
    assert kept_if(path_length_m=99.0)
    assert kept_if(curvature_max_deg_per_m=50.0)
    assert kept_if(sharp_turns=9)
    assert not kept_if()  # better on none
    assert not kept_if(path_length_m=90.0, curvature_max_deg_per_m=61.0)
    assert not kept_if(curvature_max_deg_per_m=30.0, path_length_m=101.0)
    assert not kept_if(path_length_m=95.0, curvature_max_deg_per_m=55.0, sharp_turns=11)


def test_final_pass_only_for_the_smoothed_geodesic_rrt_gpmp2_with_sharp_turns():
    sharp = PlanResult("success", None, np.zeros((2, 2)), {"sharp_turns": 3}, Trace())
    assert rounds.final_pass_applies(PlanParams(), sharp)
    for params in (PlanParams(init="straight"), PlanParams(planner="gpmp2"),
                   PlanParams(smooth=False), PlanParams(final_pass=False)):
        assert not rounds.final_pass_applies(params, sharp)
    smooth = replace(sharp, metrics={"sharp_turns": 0})
    assert not rounds.final_pass_applies(PlanParams(), smooth)
    assert not rounds.final_pass_applies(PlanParams(), replace(sharp, status="failure"))


def test_margin_round_kept_only_shorter_and_no_sharper():
    kept = {"path_length_m": 100.0, "curvature_max_deg_per_m": 40.0, "sharp_turns": 2}

    def kept_if(**changes) -> bool:
        return rounds.margin_round_kept({**kept, **changes}, kept)

    assert kept_if(path_length_m=99.0)
    assert kept_if(path_length_m=99.0, sharp_turns=0, curvature_max_deg_per_m=45.0)
    assert not kept_if()  # no shorter
    assert not kept_if(path_length_m=99.0, sharp_turns=3)
    assert not kept_if(path_length_m=99.0, curvature_max_deg_per_m=41.0)


def test_margin_round_only_where_an_automatic_margin_squeezes_the_route():
    radius, margin = PlanParams().robot_radius, 1.0
    kept_margin = {"init_length_m": 145.0, "path_length_m": 129.0, "safety_margin_m": margin,
                   "init_clearance_m": radius + 0.8 * margin}
    squeezed = PlanResult("success", None, np.zeros((2, 2)), kept_margin, Trace())
    assert rounds.margin_round_applies(PlanParams(), squeezed)
    for params in (PlanParams(init="straight"), PlanParams(planner="gpmp2"),
                   PlanParams(smooth=False), PlanParams(safety_margin=0.6)):
        assert not rounds.margin_round_applies(params, squeezed)
    loose = replace(squeezed, metrics={**kept_margin, "init_length_m": 130.0})
    assert not rounds.margin_round_applies(PlanParams(), loose)
    assert not rounds.margin_round_applies(PlanParams(), replace(squeezed, status="failure"))
    # a route at the robot radius (a door or gap had no room for the margin) is not squeezed
    # by it, however much longer than the path it is
    for closest in (radius + 0.05, radius + rounds.MARGIN_ROUND_FACTOR * margin):
        at_radius = replace(squeezed, metrics={**kept_margin, "init_clearance_m": closest})
        assert not rounds.margin_round_applies(PlanParams(), at_radius)
