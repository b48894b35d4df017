"""Benchmark results others read: OMPL's log loads with the ``ompl`` wheel's own reader into
Planner Arena's SQLite; Bench-MR's JSON has the layout its plotting scripts read."""

from __future__ import annotations

import json
import sqlite3
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))

import bench_planners as bp  # noqa: E402
from result_formats import benchmr_json, ompl_log  # noqa: E402

LABELS = ["rrt global", "rrt-gpmp2 (paper)"]
SEEDS = 2

# an 8 x 8 Moving AI map: a wall across the middle with a gap at the east end
MAP = ["@@@@@@@@", "@......@", "@......@", "@@@@@@.@", "@......@", "@......@", "@......@",
       "@@@@@@@@"]


@pytest.fixture(scope="module")
def movingai(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("movingai")
    (root / "gap.map").write_text("type octile\nheight 8\nwidth 8\nmap\n" + "\n".join(MAP) + "\n")
    (root / "gap.map.scen").write_text(
        "version 1\n1\tgap.map\t8\t8\t1\t1\t1\t5\t9.24264\n")
    return root


@pytest.fixture(scope="module")
def records(movingai) -> tuple[list, list]:
    problems = bp.movingai_problems(1, 0, root=movingai)
    (prob,) = problems
    records: list = []
    bp.run(problems, SEEDS, 5.0, LABELS, refine=1, records=records)
    return prob, records


def test_movingai_problem_comes_from_the_scen_line(records):
    prob, _ = records
    assert prob.scenario == (1, "gap.map", 8, 8, 1, 1, 1, 5, 9.24264)
    assert prob.start == (1.5, 6.5) and prob.goal == (1.5, 2.5)  # y flipped to north-up
    assert bp.maze_from_id(prob.maze_id).blocked.tolist() == prob.maze.blocked.tolist()


def test_ompl_log_loads_into_planner_arenas_database(records, tmp_path):
    from ompl.tools import computeViews, readBenchmarkLog  # the ompl wheel's own reader

    _, recs = records
    log = tmp_path / "gap.log"
    log.write_text(ompl_log(recs, time_limit=5.0, extra={"openness": 0.5}))
    db = tmp_path / "benchmark.db"
    readBenchmarkLog(str(db), [str(log)], False)
    computeViews(str(db), False)
    con = sqlite3.connect(db)
    columns = {r[1] for r in con.execute("PRAGMA table_info(runs)")}
    assert {"time", "solved", "status", "solution_length", "length_over_optimum",
            "sharp_turns", "seed", "correct_solution"} <= columns
    (name, timelimit, openness), = con.execute(
        "SELECT name, timelimit, openness FROM experiments")
    assert (name, timelimit, openness) == ("gap#0", 5.0, 0.5)
    rows = con.execute(
        "SELECT plannerConfigs.name, seed, solved, solution_length, length_over_optimum, "
        "sharp_turns, time FROM runs JOIN plannerConfigs ON runs.plannerid = plannerConfigs.id"
    ).fetchall()
    assert len(rows) == len(LABELS) * SEEDS
    for rec in recs:
        label, seed = rec["task"]["label"], rec["task"]["seed"]
        (row,) = [r for r in rows if r[0] == label and r[1] == seed]
        assert row[2] == int(rec["metrics"]["success"])
        if rec["metrics"]["success"]:
            assert row[3] == pytest.approx(rec["metrics"]["path_length_m"])
            assert row[4] == pytest.approx(rec["metrics"]["path_length_m"] / rec["optimum"])
            assert row[5] == rec["metrics"]["sharp_turns"]
        assert row[6] == pytest.approx(rec["wall_ms"] / 1e3)
    assert con.execute("SELECT COUNT(*) FROM enums WHERE name = 'status'").fetchone()[0] == 10
    assert con.execute("SELECT COUNT(*) FROM bestPlannerConfigs").fetchone()[0] == len(LABELS)


def test_an_ompl_log_is_one_experiment(records):
    prob, recs = records
    from dataclasses import replace

    other = [{**recs[0], "problem": replace(prob, name="other")}]
    with pytest.raises(ValueError, match="one experiment"):
        ompl_log(recs + other, time_limit=5.0)


def test_benchmr_json(records, tmp_path):
    prob, recs = records
    data = json.loads(json.dumps(benchmr_json(recs, time_limit=5.0), allow_nan=False))
    assert data["settings"]["max_planning_time"] == 5.0
    assert len(data["runs"]) == SEEDS  # one run per problem and seed
    for run in data["runs"]:
        env = run["environment"]
        assert env["type"] == "grid" and (env["width"], env["height"]) == (8, 8)
        grid = np.array(list(env["map"]), dtype=int).reshape(8, 8)
        assert (grid == 1).tolist() == [[c == "@" for c in row] for row in MAP]
        assert env["start"][:2] == [1.5, 1.5] and env["goal"][:2] == [1.5, 5.5]
        assert run["optimalDistance"] == 9.24264
        assert set(run["plans"]) == set(LABELS)
        for plan in run["plans"].values():
            stats = plan["stats"]
            assert {"planning_time", "path_found", "path_collides", "exact_goal_path",
                    "path_length", "cusps"} <= set(stats)
            if stats["path_found"]:
                path = np.array(plan["path"])
                assert path.shape[1] == 3  # x, y, yaw
                np.testing.assert_allclose(path[0, :2], [1.5, 1.5], atol=1e-3)  # scen cell
                np.testing.assert_allclose(path[-1, :2], [1.5, 5.5], atol=1e-3)
                assert stats["path_length"] >= 9.24264 - 1e-6 - 1.0
                assert not stats["path_collides"]
