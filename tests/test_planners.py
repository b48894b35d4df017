"""planner.core.planners: the planners' one vocabulary, its old spellings, and the OMPL
baselines it names in the engine's registry (RRTConnect simplified, its raw path reported)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from planner.core.errors import PlanError
from planner.core.params import PlanParams, knob_of
from planner.core.planners import PLANNERS, SPECS, TITLES, canonical, planners_help
from planner.pipeline import PLANNERS as REGISTRY
from planner.pipeline import plan
from planner.world.maze import Maze
from planner.world.world import world_for

NAMES = ("rrt-gpmp2", "gpmp2", "rrt", "rrtconnect", "rrtstar")


def wall_maze() -> Maze:
    """60 x 40 m, two walls to wind round: RRT zigzags, the simplifier has work to do."""
    rows = ["." * 60 for _ in range(40)]
    rows = [r[:20] + "@" + r[21:] if i >= 8 else r for i, r in enumerate(rows)]
    return Maze.from_rows([r[:40] + "@" + r[41:] if i < 32 else r for i, r in enumerate(rows)])


START, GOAL = (5.0, 20.0), (55.0, 20.0)


def params(planner: str, algorithm: str = "rrt", seed: int = 0) -> PlanParams:
    p = PlanParams(planner=planner, robot_radius=0.5, seed=seed, time_limit_s=5.0)
    return replace(p, rrt=replace(p.rrt, step=3.0, algorithm=algorithm))


def test_the_registry_has_the_five_names_of_the_table():
    assert PLANNERS == NAMES == tuple(REGISTRY) == knob_of(PlanParams, "planner").choices
    assert {name: REGISTRY[name].algorithm for name in ("rrt", "rrtconnect", "rrtstar")} == {
        "rrt": "rrt", "rrtconnect": "rrtconnect", "rrtstar": "rrtstar"}
    assert [n for n in NAMES if getattr(REGISTRY[n], "simplify", False)] == ["rrtconnect"]
    assert TITLES["rrtconnect"] == "RRTConnect global (simplified)"
    assert "time limit" in SPECS["rrtstar"].note and not SPECS["rrtconnect"].note


def test_the_help_names_every_planner_and_says_what_rrtstar_costs():
    text = planners_help()
    assert all(f"{name}: " in text for name in NAMES)
    assert SPECS["rrtstar"].note in text


@pytest.mark.parametrize(("planner", "algorithm", "name"), [
    ("rrt", "rrtconnect", "rrtconnect"), ("rrt", "rrtstar", "rrtstar"), ("rrt", "rrt", "rrt"),
    ("rrt-gpmp2", "rrtconnect", "rrt-gpmp2"),  # the repair stage's OMPL planner, no alias
    ("gpmp2", "rrtstar", "gpmp2"), ("rrtconnect", "rrt", "rrtconnect"),
])
def test_canonical_and_resolved_name_the_planner(planner, algorithm, name):
    assert canonical(planner, algorithm) == name
    resolved = params(planner, algorithm).resolved()
    assert resolved.planner == name
    expected = SPECS[name].algorithm or algorithm  # rrt-gpmp2 keeps its repair's planner
    assert resolved.rrt.algorithm == expected


def test_a_baseline_with_another_baselines_algorithm_is_refused():
    with pytest.raises(PlanError, match="runs OMPL's rrtconnect") as err:
        params("rrtconnect", "rrtstar").validate()
    assert err.value.field == "rrt.algorithm"
    params("rrtconnect", "rrtconnect").validate()  # saying it twice is fine


@pytest.fixture(scope="module")
def rrtconnect():
    maze = wall_maze()
    return maze, plan(maze, START, GOAL, params("rrtconnect", seed=3))


def test_the_old_spelling_gives_the_same_plan_as_the_name():
    maze = wall_maze()
    alias = plan(maze, START, GOAL, params("rrt", "rrtconnect", seed=3))
    named = plan(maze, START, GOAL, params("rrtconnect", seed=3))
    assert alias.ok and named.ok
    np.testing.assert_array_equal(alias.path, named.path)
    assert alias.metrics["planner"] == named.metrics["planner"] == "rrtconnect"
    assert alias.metrics["raw_length_m"] == named.metrics["raw_length_m"]


def test_rrtconnect_returns_the_simplified_path_and_reports_the_raw_one(rrtconnect):
    _, result = rrtconnect
    m = result.metrics
    raw = result.trace.of_kind("rrt_path")[0].points
    simplified = result.trace.of_kind("simplified_path")[0].points
    np.testing.assert_array_equal(result.path, simplified)
    assert m["raw_waypoints"] == len(raw) > len(result.path)
    assert m["raw_length_m"] >= m["path_length_m"]
    assert m["raw_sharp_turns"] >= m["sharp_turns"]
    assert m["raw_length_m"] == pytest.approx(float(np.hypot(*np.diff(raw, axis=0).T).sum()))


def test_the_simplified_path_is_what_the_independent_check_checks(monkeypatch):
    maze = wall_maze()
    world, _ = world_for(maze, 0.5)
    checked: list[np.ndarray] = []
    verifier = world.verifier
    monkeypatch.setattr(verifier, "path_free",
                        lambda path: checked.append(np.asarray(path)) or False)
    result = plan(maze, START, GOAL, params("rrtconnect", seed=3), world=world)
    assert result.status == "failure" and "independent collision check" in result.reason
    simplified = result.trace.of_kind("simplified_path")[0].points
    assert len(checked) == 1
    np.testing.assert_array_equal(checked[0], simplified)


@pytest.mark.parametrize("planner", ["rrt", "rrtstar"])
def test_the_other_baselines_return_their_path_as_found(planner):
    maze = wall_maze()
    p = replace(params(planner, seed=1), time_limit_s=0.5 if planner == "rrtstar" else 5.0)
    result = plan(maze, START, GOAL, p)
    assert result.ok and result.metrics["planner"] == planner
    assert "raw_length_m" not in result.metrics
    assert not result.trace.of_kind("simplified_path")
    np.testing.assert_array_equal(result.path, result.trace.of_kind("rrt_path")[0].points)
