"""Contract of POST /api/plan: happy paths, failure answers and the response shape."""

from __future__ import annotations

import json
import math
import time

import pytest
from api_helpers import open_rows, small_problem, split_rows

from app.cli import main as cli_main

KEYS = {"status", "reason", "path", "metrics", "trace"}
# 20 x 12: a wall up column 10 with a gap along the top three rows, for RRT to wind round
WALL_WITH_GAP = ["." * 20] * 3 + ["." * 10 + "@" + "." * 9] * 9


def _close(a, b, tol=1e-6) -> bool:
    return math.dist(a, b) <= tol


@pytest.mark.parametrize("planner", ["rrt-gpmp2", "gpmp2", "rrt", "rrtconnect", "rrtstar"])
def test_inline_maze_every_planner(client, planner):
    time_limit = 0.3 if planner == "rrtstar" else 5.0  # RRT* spends all of it
    r = client.post("/api/plan", json=small_problem(planner=planner, time_limit_s=time_limit))
    assert r.status_code == 200, r.text
    data = r.json()
    assert set(data) == KEYS
    assert data["status"] == "success" and data["reason"] is None
    assert _close(data["path"][0], [2, 2], 1e-3) and _close(data["path"][-1], [17, 9], 1e-3)
    assert data["metrics"]["planner"] == planner
    assert data["metrics"]["min_clearance_m"] >= 0.5
    assert data["trace"] is None
    assert "engine;dur=" in r.headers["server-timing"]


def test_sharp_turns_in_the_answer(client):
    # RRT global keeps its corners: each sharp turn is a place, in JSON, over the limit
    data = client.post("/api/plan", json=small_problem(planner="rrt", trace=True)).json()
    m = data["metrics"]
    assert m["sharp_turn_limit_deg_per_m"] == pytest.approx(29.84, abs=0.01)
    assert m["sharp_turns"] == len(m["sharp_turn_points"]) >= 1
    for x, y, deg, clearance in m["sharp_turn_points"]:
        assert 0 <= x <= 20 and 0 <= y <= 12 and deg > m["sharp_turn_limit_deg_per_m"]
        assert clearance >= 0.5 - 1e-3
    event = data["trace"]["events"][-1]
    assert event["kind"] == "sharp_turns"
    flat = [v for x, y, _, _ in m["sharp_turn_points"] for v in (x, y)]
    assert flat == pytest.approx([v for p in event["points"] for v in p], abs=1e-3)


def test_detour_rounds_in_the_answer(client):
    # random-gap: the shortest route turns sharply in a gap; a detour round goes round it
    data = client.post("/api/plan", json={"maze_id": "random-gap", "trace": True}).json()
    m = data["metrics"]
    assert data["status"] == "success" and m["sharp_turns"] == 0
    assert m["detour_kept"] >= 1 and m["detour_rounds"] >= m["detour_kept"]
    detours = [e for e in data["trace"]["events"] if e["kind"] == "detour"]
    assert [e["round"] for e in detours] == list(range(1, m["detour_rounds"] + 1))
    assert detours[0]["radius"] == 1.0 and len(detours[0]["points"]) >= 1
    off = client.post("/api/plan", json={"maze_id": "random-gap",
                                         "params": {"detour_rounds": 0}}).json()["metrics"]
    assert off["detour_rounds"] == 0 and off["final_pass"] is True  # it widens the turn


def test_final_pass_in_the_answer(client):
    # random-clutter: among random obstacles the kept path turns sharply; a final pass follows
    data = client.post("/api/plan", json={"maze_id": "random-clutter", "trace": True}).json()
    m = data["metrics"]
    assert data["status"] == "success" and m["sharp_turns"] >= 1
    assert m["final_pass"] is True and 0 < m["final_pass_ms"] <= m["total_ms"]
    kinds = [e["kind"] for e in data["trace"]["events"]]
    assert kinds.count("final_pass") == 1 and kinds[-2:] == ["final_path", "sharp_turns"]
    start = data["trace"]["events"][kinds.index("final_pass")]
    assert start["sharp_turns"] >= 1 and len(start["points"]) >= 2


def test_maze_id_uses_the_maze_defaults(client):
    r = client.post("/api/plan", json={"maze_id": "small-perfect"})
    assert r.status_code == 200, r.text
    data = r.json()
    assert data["status"] == "success"
    maze = client.get("/api/mazes/small-perfect").json()
    assert _close(data["path"][0], maze["start"], 1e-3)
    assert _close(data["path"][-1], maze["goal"], 1e-3)


def test_maze_id_open_field_with_overrides(client):
    body = {"maze_id": "open-field", "start": [30, 30], "goal": [170, 170], "robot_radius": 1.5,
            "planner": "rrt", "seed": 3, "params": {"rrt_algorithm": "rrtconnect", "step": 15}}
    data = client.post("/api/plan", json=body).json()
    assert data["status"] == "success"
    assert _close(data["path"][0], [30, 30], 1e-3)
    assert data["metrics"]["min_clearance_m"] >= 1.5


@pytest.mark.parametrize("algorithm", ["rrtconnect", "rrtstar"])
def test_the_old_spelling_of_a_baseline_is_that_planner(client, algorithm):
    """``planner rrt`` with ``rrt_algorithm`` rrtconnect (rrtstar) is planner rrtconnect
    (rrtstar), reported by its own name; RRTConnect gives the same path for the same seed
    (it solves and simplifies this map well inside the limit). RRT* refines until the time
    limit, so how far it got depends on the machine's speed: its paths are not compared."""
    def ask(**changes):
        return client.post("/api/plan", json=small_problem(
            maze={"resolution": 1.0, "rows": WALL_WITH_GAP}, seed=2,
            time_limit_s=5.0 if algorithm == "rrtconnect" else 0.3, **changes)).json()

    old = ask(planner="rrt", params={"rrt_algorithm": algorithm})
    new = ask(planner=algorithm)
    assert old["status"] == new["status"] == "success"
    if algorithm == "rrtconnect":
        assert old["path"] == new["path"]
    assert old["metrics"]["planner"] == new["metrics"]["planner"] == algorithm
    assert ("raw_length_m" in new["metrics"]) == (algorithm == "rrtconnect")


def test_rrtconnect_reports_its_raw_path_beside_the_simplified_one(client):
    body = small_problem(maze={"resolution": 1.0, "rows": WALL_WITH_GAP}, planner="rrtconnect",
                         seed=2, trace=True)
    data = client.post("/api/plan", json=body).json()
    m = data["metrics"]
    assert data["status"] == "success"
    assert m["raw_length_m"] >= m["path_length_m"] and m["raw_sharp_turns"] >= m["sharp_turns"]
    kinds = [e["kind"] for e in data["trace"]["events"]]
    assert kinds.index("rrt_path") < kinds.index("simplified_path") < kinds.index("final_path")
    raw = next(e for e in data["trace"]["events"] if e["kind"] == "rrt_path")
    assert len(raw["points"]) == m["raw_waypoints"]


def test_a_baseline_with_another_baselines_algorithm_is_a_422(client):
    r = client.post("/api/plan", json=small_problem(planner="rrtconnect",
                                                    params={"rrt_algorithm": "rrtstar"}))
    assert r.status_code == 422
    (error,) = r.json()["detail"]
    assert error["loc"] == ["body", "params", "rrt_algorithm"]
    assert "runs OMPL's rrtconnect" in error["msg"]


def test_moving_ai_map_text(client):
    text = "type octile\nheight 12\nwidth 20\nmap\n" + "\n".join(open_rows()) + "\n"
    body = small_problem(maze={"map": text, "resolution": 1.0})
    data = client.post("/api/plan", json=body).json()
    assert data["status"] == "success"


def test_resolution_scales_the_world(client):
    body = small_problem(maze={"rows": open_rows(), "resolution": 0.5}, start=[1, 1],
                         goal=[9, 5], robot_radius=0.2)
    data = client.post("/api/plan", json=body).json()
    assert data["status"] == "success"
    assert all(0 <= x <= 10 and 0 <= y <= 6 for x, y in data["path"])


def test_trace_is_included_on_request(client):
    data = client.post("/api/plan", json=small_problem(trace=True)).json()
    assert data["status"] == "success"
    assert isinstance(data["trace"], dict) and data["trace"]


def test_same_seed_same_path(client):
    body = small_problem(planner="rrt", seed=7)
    a = client.post("/api/plan", json=body).json()
    b = client.post("/api/plan", json=body).json()
    assert a["path"] == b["path"]


@pytest.mark.parametrize("planner", ["rrt-gpmp2", "rrt"])
def test_unsolvable_is_a_failure_within_its_time_limit(client, planner):
    body = small_problem(maze={"rows": split_rows()}, planner=planner, time_limit_s=1.0)
    t0 = time.perf_counter()
    r = client.post("/api/plan", json=body)
    elapsed = time.perf_counter() - t0
    assert r.status_code == 200, r.text
    data = r.json()
    assert data["status"] == "failure"
    assert data["reason"]
    assert data["path"] == []
    assert elapsed < 60.0  # it stops: the limit plus the grace (slack for a loaded machine)


def test_time_limit_is_capped_by_the_server(client, api_settings):
    body = small_problem(time_limit_s=3000)  # valid, but above max_time_limit_s
    assert client.post("/api/plan", json=body).json()["status"] == "success"
    assert api_settings.max_time_limit_s < 3000


def test_same_shape_as_cli_plan_json(client, capsys):
    r = client.post("/api/plan", json={"maze_id": "narrow-door", "planner": "rrt", "seed": 1})
    api = r.json()
    code = cli_main(["plan", "--maze", "narrow-door", "--planner", "rrt", "--seed", "1", "--json"])
    cli = json.loads(capsys.readouterr().out)
    assert code == 0
    assert set(api) == set(cli) == KEYS
    assert api["status"] == cli["status"] == "success"
    assert set(api["metrics"]) == set(cli["metrics"])
    assert api["path"] == cli["path"]  # same seed, same engine


def test_engine_exception_on_a_tiny_maze_is_an_answer(client):
    """An 8 x 4 room with the goal in a corner makes the geodesic init raise a ValueError
    from scikit-fmm inside the engine (see the report); the API answers, never 500s."""
    body = {"maze": {"rows": ["." * 8] * 4}, "start": [1, 1], "goal": [7, 3],
            "robot_radius": 0.3}
    r = client.post("/api/plan", json=body)
    assert r.status_code == 200
    assert r.json()["status"] in ("success", "failure")
