"""Benchmark executors: plain tasks in, metrics out, the same on Ray as here."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))

import bench_planners as bp  # noqa: E402
from executors import SerialExecutor, make_executor  # noqa: E402

MAZE = "generate:" + json.dumps({"kind": "perfect", "seed": 3, "size": 24})


def tasks() -> list[dict]:
    maze = bp.maze_from_id(MAZE)
    prob = bp.Problem("gen", maze, maze.start, maze.goal, maze.robot_radius, 3.0,
                      maze_id=MAZE)
    # a limit no loaded machine reaches: RRT stops at its first solution, so the seeded
    # paths do not depend on it (a Ray worker's first task also pays its imports)
    return bp.tasks_for(prob, ["rrt global"], 3, 60.0, None)


def test_tasks_are_plain_data():
    for task in tasks():
        assert json.loads(json.dumps(task)) == task


def test_serial_runs_in_order_and_returns_metrics():
    out = SerialExecutor().map(bp.run_task, tasks())
    assert [o["metrics"]["planner"] for o in out] == ["rrt"] * 3
    assert all(o["ok"] and o["wall_ms"] > 0 for o in out)
    json.dumps(out, allow_nan=False)  # nothing but plain data comes back


def test_ray_gives_the_same_plans_as_serial():
    pytest.importorskip("ray", reason="needs the sweep extra: pip install -e '.[sweep]'")
    serial = SerialExecutor().map(bp.run_task, tasks())
    executor = make_executor("ray", workers=1)
    try:
        remote = executor.map(bp.run_task, tasks())
    finally:
        executor.close()
    assert [o["path"] for o in remote] == [o["path"] for o in serial]  # seeded: identical
    assert [o["ok"] for o in remote] == [True] * 3


def test_bad_executor_choices():
    with pytest.raises(ValueError, match="unknown executor"):
        make_executor("dask")
    with pytest.raises(ValueError, match="needs --executor ray"):
        make_executor("serial", address="auto")
