"""Fuzzing /api/plan, /api/mazes and /api/simulate: no input may produce a 5xx.

Two generators: schemathesis, driven by the app's own OpenAPI document (valid and invalid
bodies, names, parameters), and hypothesis strategies of arbitrary JSON (NaN and infinities
included) around the request fields. Time limits are capped at 0.5 s so it stays quick.
"""

from __future__ import annotations

import json
import math
import tempfile
from collections import Counter
from pathlib import Path

import pytest
import schemathesis
from api_helpers import make_settings, open_rows
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from app.jobs import ENGINE_FAILURE, SIM_FAILURE
from app.main import create_app
from planner.core.planners import PLANNERS

FUZZ_SETTINGS = make_settings(
    Path(tempfile.mkdtemp(prefix="rrt-gpmp2-fuzz-")), workers=1, queue_size=16,
    max_time_limit_s=0.5, plan_grace_s=2.0, max_cells=20_000,
)
schema_app = create_app(FUZZ_SETTINGS)  # its lifespan is run by schemathesis
fuzz_app = create_app(FUZZ_SETTINGS)  # its lifespan is run by a TestClient
schema = schemathesis.openapi.from_asgi("/openapi.json", schema_app)
SEEN: Counter = Counter()  # (test, status) of every fuzzed request
ENGINE_ERRORS: dict[str, str] = {}  # engine exceptions met (each also fails its test)


@pytest.fixture(scope="module", autouse=True)
def _stop_fuzz_app():
    """schemathesis starts the app's lifespan (its worker pool) itself: stop it afterwards."""
    yield
    from schemathesis.python import asgi

    stop = getattr(asgi, "shutdown_lifespans", None)
    if stop is not None:
        stop()


@schema.include(path_regex=r"^/api/(plan|mazes)").parametrize()
@settings(max_examples=40, deadline=None, suppress_health_check=list(HealthCheck))
def test_openapi_driven(case):
    response = case.call()
    SEEN[(f"{case.method} {case.path}", response.status_code)] += 1
    assert response.status_code < 500, (case.method, case.path, response.text[:500])
    _no_engine_error(response.text, case.body)


def _no_engine_error(text: str, body: object) -> None:
    """A planner exception (answered as a generic failure) or a crashed worker is a defect:
    bad input must be a 422, found before the engine runs."""
    try:
        data = json.loads(text)
    except ValueError:
        return
    if not isinstance(data, dict):
        return
    reasons = [data.get("reason"), (data.get("plan") or {}).get("reason")]
    for reason in filter(None, reasons):
        if reason in (ENGINE_FAILURE, SIM_FAILURE) or "crashed" in reason:
            ENGINE_ERRORS[reason[:160]] = str(body)[:400]
            raise AssertionError(f"engine exception on {str(body)[:400]}: {reason}")
    metrics = data.get("metrics") or {}
    assert not metrics.get("engine_error"), (body, data)


# ----------------------------------------------------------------- hypothesis: arbitrary JSON
texts = st.text(max_size=12) | st.text(  # lone surrogates too: JSON can carry them
    st.characters(min_codepoint=0xD800, max_codepoint=0xDFFF) | st.sampled_from(".@"),
    max_size=6,
)
scalars = (
    st.none() | st.booleans() | st.integers(-(2**70), 2**70)
    | st.floats(allow_nan=True, allow_infinity=True) | texts
)
anything = st.recursive(
    scalars,
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(texts, inner, max_size=4),
    max_leaves=12,
)
numbers = st.floats(allow_nan=True, allow_infinity=True) | st.integers(-5, 50) | anything
points = st.lists(numbers, min_size=0, max_size=3) | anything
rows = st.lists(st.text(alphabet=".@#GSx ", min_size=1, max_size=12), min_size=1, max_size=8)
mazes = st.fixed_dictionaries(
    {}, optional={"rows": rows | anything, "map": st.text(max_size=60) | anything,
                  "resolution": numbers, "start": points, "goal": points,
                  "robot_radius": numbers, "name": anything},
) | anything
params = st.fixed_dictionaries(
    {}, optional={k: anything | numbers for k in (
        "init", "step", "rrt_algorithm", "goal_bias", "smooth", "safety_margin", "n_support",
        "support_spacing", "check_inter", "obstacle_sigma", "qc", "max_iterations",
        "turning_radius")},
) | anything
plan_bodies = st.fixed_dictionaries(
    {}, optional={"maze": mazes, "maze_id": st.sampled_from(["small-perfect", "nope", "..", ""])
                  | anything, "start": points, "goal": points, "robot_radius": numbers,
                  "planner": st.sampled_from([*PLANNERS, "x"]) | anything,
                  "seed": numbers, "time_limit_s": numbers, "params": params,
                  "trace": anything, "extra": anything, "start_heading_deg": numbers,
                  "warm_path": st.lists(points, max_size=4) | anything},
)
sim_bodies = st.fixed_dictionaries(
    {}, optional={"path": st.lists(points, max_size=4) | anything, "plan": plan_bodies | anything,
                  "maze": mazes, "maze_id": anything, "current": points, "wind": points,
                  "speed": numbers, "max_time_s": st.floats(0.1, 5) | numbers},
)




@st.composite
def problems(draw) -> dict:
    """A well-formed request on a random small grid: it plans, fails or hits an obstacle."""
    w, h = draw(st.integers(3, 24)), draw(st.integers(3, 16))
    cells = draw(st.lists(st.sampled_from("....@"), min_size=w * h, max_size=w * h))
    res = draw(st.sampled_from([0.5, 1.0, 2.0]))
    grid = ["".join(cells[r * w : (r + 1) * w]) for r in range(h)]

    free = [i for i, c in enumerate(cells) if c == "."] or [0]

    def point():  # mostly a free cell's centre, sometimes anywhere near the map
        if draw(st.integers(0, 4)) == 0:
            return [draw(st.floats(-1, w * res + 1)), draw(st.floats(-1, h * res + 1))]
        k = draw(st.sampled_from(free))
        return [(k % w + 0.5) * res, (h - 1 - k // w + 0.5) * res]

    knobs = {
        "init": st.sampled_from(["geodesic", "straight"]), "step": st.floats(0.1, 20),
        "rrt_algorithm": st.sampled_from(["rrt", "rrtconnect", "rrtstar"]),
        "goal_bias": st.floats(0, 1), "smooth": st.booleans(), "n_support": st.integers(2, 80),
        "check_inter": st.integers(0, 8), "max_iterations": st.integers(0, 60),
        "safety_margin": st.none() | st.floats(0, 3), "qc": st.floats(0.01, 10),
        "turning_radius": st.none() | st.floats(0, 10),
        "obstacle_sigma": st.floats(0.01, 1), "support_spacing": st.none() | st.floats(0.2, 5),
    }
    params = draw(st.fixed_dictionaries({}, optional=knobs))
    body = {
        "maze": {"rows": grid, "resolution": res}, "start": point(), "goal": point(),
        "robot_radius": draw(st.floats(0, 0.45 * res)),
        "planner": draw(st.sampled_from(PLANNERS)),
        "seed": draw(st.integers(0, 1000)), "time_limit_s": 0.5, "params": params,
        "trace": draw(st.booleans()),
    }
    if draw(st.integers(0, 3)) == 0:  # re-planning under way: an earlier path, a heading
        body["warm_path"] = [point() for _ in range(draw(st.integers(2, 6)))]
    if draw(st.integers(0, 3)) == 0:
        body["start_heading_deg"] = draw(st.floats(-360, 360))
    return body


@st.composite
def mutated(draw, base: st.SearchStrategy) -> dict:
    """A well-formed request with one field (maybe nested) dropped or replaced by junk."""
    body = json.loads(json.dumps(draw(base)))
    target = body
    keys = list(body)
    key = draw(st.sampled_from(keys))
    if isinstance(body[key], dict) and body[key] and draw(st.booleans()):
        target, key = body[key], draw(st.sampled_from(sorted(body[key])))
    if draw(st.booleans()):
        target.pop(key)
    else:
        target[key] = draw(anything)
    return body


def _post(client, url: str, body) -> int:
    return _post_response(client, url, body).status_code


def _post_response(client, url: str, body):
    """The response to ``body`` (JSON, NaN allowed): never a 5xx, always strict JSON, no
    engine error."""
    text = json.dumps(body, allow_nan=True)
    r = client.post(url, content=text, headers={"content-type": "application/json"})
    SEEN[(url, r.status_code)] += 1
    assert r.status_code < 500, (url, text[:300], r.text[:300])
    json.loads(r.text)  # always strict JSON
    _no_engine_error(r.text, text)
    return r


@pytest.fixture(scope="module")
def fuzz_client():
    from fastapi.testclient import TestClient

    with TestClient(fuzz_app) as c:
        yield c


HYP = settings(max_examples=50, deadline=None, suppress_health_check=list(HealthCheck))


@HYP
@given(body=plan_bodies)
def test_plan_arbitrary_json(fuzz_client, body):
    _post(fuzz_client, "/api/plan", body)


@settings(max_examples=40, deadline=None, suppress_health_check=list(HealthCheck))
@given(body=problems())
def test_plan_random_problems(fuzz_client, body):
    code = _post(fuzz_client, "/api/plan", body)
    assert code in (200, 422)


@settings(max_examples=40, deadline=None, suppress_health_check=list(HealthCheck))
@given(body=problems(), data=st.data())
def test_plan_random_warm_paths(fuzz_client, body, data):
    """Re-plans from random earlier paths (through walls, off the map, doubling back, one
    point repeated) and headings: a plan or a 422 naming the field, never an engine error."""
    w = len(body["maze"]["rows"][0]) * body["maze"]["resolution"]
    h = len(body["maze"]["rows"]) * body["maze"]["resolution"]
    xy = st.tuples(st.floats(-0.5, w + 0.5), st.floats(-0.5, h + 0.5)).map(list)
    body["planner"] = "rrt-gpmp2"
    body["warm_path"] = data.draw(
        st.lists(xy, min_size=2, max_size=8) | xy.map(lambda p: [p, p]), label="warm_path")
    body["start_heading_deg"] = data.draw(st.none() | st.floats(-360, 360), label="heading")
    r = _post_response(fuzz_client, "/api/plan", body)
    assert r.status_code in (200, 422)
    if r.status_code == 422:  # the field named: the warm path or the heading ...
        warm = {"warm_path", "start_heading_deg"}
        errors = r.json()["detail"]
        assert errors
        other = [e for e in errors if not warm & set(map(str, e["loc"]))]
        if other:  # ... or the problem's own field, rejected without them just the same
            bare = _post_response(fuzz_client, "/api/plan",
                                  {k: v for k, v in body.items() if k not in warm})
            assert bare.status_code == 422, (other, bare.text[:300])
            assert all(e in bare.json()["detail"] for e in other), (other, bare.text[:300])


@HYP
@given(body=mutated(problems()))
def test_plan_mutated_problems(fuzz_client, body):
    _post(fuzz_client, "/api/plan", body)


EXTREMES = [5e-324, 1e-320, 1e-310, 2.2250738585072014e-308, 2.2e-308, 1e-300, 1e-30, 1e-9,
            1e-6, 0.0, -0.0, -5e-324, 1e300, 1.7976931348623157e308, math.inf, -math.inf,
            math.nan]
NUMERIC = {"params": ["step", "goal_bias", "safety_margin", "turning_radius",
                      "support_spacing", "obstacle_sigma", "qc"],
           "maze": ["resolution"], "": ["robot_radius", "time_limit_s", "start_heading_deg"]}


@settings(max_examples=60, deadline=None, suppress_health_check=list(HealthCheck))
@given(body=problems(), where=st.sampled_from([(k, f) for k, fs in NUMERIC.items() for f in fs]),
       value=st.sampled_from(EXTREMES))
def test_plan_extreme_numbers(fuzz_client, body, where, value):
    """Subnormal, tiny, huge and non-finite values in every number of a valid problem:
    a plan or a 422 naming the field, never an engine exception."""
    group, name = where
    (body.setdefault(group, {}) if group else body)[name] = value
    code = _post(fuzz_client, "/api/plan", body)
    assert code in (200, 422)


# derandomized, and with one valid request among the examples: which of the 25 draws are
# valid still varied with the tests run before (none, in some runs of several test files),
# so the guard below (some reached the simulator) holds by the explicit example
@settings(max_examples=25, deadline=None, suppress_health_check=list(HealthCheck),
          derandomize=True)
@example(body={"plan": {"maze": {"rows": open_rows()}, "start": [2, 2], "goal": [17, 9],
                        "robot_radius": 0.5, "time_limit_s": 0.5},
               "current": [0.1, 0.0], "wind": [2.0, 1.0]})
@given(body=mutated(st.builds(lambda p, c, w: {"plan": p, "current": c, "wind": w}, problems(),
                              st.lists(st.floats(-3, 3), min_size=2, max_size=2),
                              st.lists(st.floats(-40, 40), min_size=2, max_size=2))))
def test_simulate_mutated(fuzz_client, body):
    _post(fuzz_client, "/api/simulate", body)


@HYP
@given(body=sim_bodies)
def test_simulate_arbitrary_json(fuzz_client, body):
    _post(fuzz_client, "/api/simulate", body)


@HYP
@given(name=st.text(max_size=70), body=mazes)
def test_mazes_arbitrary_names_and_bodies(fuzz_client, name, body):
    from urllib.parse import quote

    url = "/api/mazes/" + quote(name, safe="")
    text = json.dumps(body, allow_nan=True)
    for method in ("GET", "PUT", "DELETE"):
        r = fuzz_client.request(method, url, content=text if method == "PUT" else None,
                                headers={"content-type": "application/json"})
        assert r.status_code < 500, (method, url, r.text[:300])


RAW_FILES = ["1e400", "NaN", "[1]", "[" * 100_000, '{"rows": ["..."], "resolution": '
             + "9" * 400 + "}", '{"rows": ["..."], "robot_radius": "big"}', "9" * 5000, "{"]


@settings(max_examples=30, deadline=None, suppress_health_check=list(HealthCheck))
@given(files=st.lists(mazes.map(lambda b: json.dumps(b, allow_nan=True))
                      | st.sampled_from(RAW_FILES), min_size=1, max_size=3))
def test_maze_files_of_anything_in_the_data_dir(fuzz_client, files):
    """Files of anything in the data dir (issue 27): the listing answers 200 with each file
    either listed or under ``unreadable`` with a reason; GET and plan of it never a 5xx."""
    data_dir = FUZZ_SETTINGS.data_dir
    data_dir.mkdir(parents=True, exist_ok=True)
    names = [f"fz-{i}" for i in range(len(files))]
    try:
        for name, text in zip(names, files):
            (data_dir / f"{name}.json").write_text(text)
        r = fuzz_client.get("/api/mazes")
        SEEN[("GET /api/mazes", r.status_code)] += 1
        assert r.status_code == 200, r.text[:300]
        listed = {m["name"] for m in r.json()["mazes"]}
        bad = {u["name"]: u["reason"] for u in r.json()["unreadable"]}
        for name in names:
            assert (name in listed) != (name in bad), name
            assert name not in bad or (bad[name] and "\n" not in bad[name])
            got = fuzz_client.get(f"/api/mazes/{name}")
            assert got.status_code == (422 if name in bad else 200), got.text[:300]
            if name in bad:
                assert bad[name] in got.json()["detail"][0]["msg"]
            _post(fuzz_client, "/api/plan", {"maze_id": name, "time_limit_s": 0.5})
    finally:
        for name in names:
            (data_dir / f"{name}.json").unlink(missing_ok=True)


def test_near_valid_plans_answer(fuzz_client):
    """Valid requests right at the edges of the ranges plan (or fail) without error."""
    base = {"maze": {"rows": open_rows()}, "start": [2, 2], "goal": [17, 9],
            "robot_radius": 0.5, "time_limit_s": 0.5}
    edges = [{"params": {"n_support": 2}}, {"params": {"check_inter": 0}},
             {"params": {"max_iterations": 0}}, {"params": {"goal_bias": 1.0}},
             {"params": {"step": 1e-3}, "planner": "rrt"}, {"robot_radius": 0},
             {"params": {"init": "straight", "n_support": 400}},
             {"params": {"support_spacing": 1e-3}}, {"params": {"qc": 1e4}}]
    for change in edges:
        assert _post(fuzz_client, "/api/plan", {**base, **change}) in (200, 422)


def test_the_fuzzers_reached_the_planner():
    """Guard against a vacuous pass: some fuzzed requests were valid and were planned."""
    print(sorted(SEEN.items()))
    for reason, body in ENGINE_ERRORS.items():
        print("ENGINE ERROR:", reason, "<-", body)
    assert SEEN[("/api/plan", 200)] > 20 and SEEN[("/api/simulate", 200)] > 0
    assert SEEN[("POST /api/plan", 503)] == 0 and SEEN[("/api/plan", 503)] == 0
    assert not ENGINE_ERRORS


def test_a_vanishing_radius_or_margin_plans(fuzz_client):
    """The fuzzer's robot radius of 2e-206 m once raised in the planner (answered as a
    failure), and 1e-6 m held a worker for 30 s: a hair of a margin now plans at once."""
    rows = ["...", ".@.", "...", "...", "...", "..@", ".@.", "...", "..@"]  # the fuzzer's
    base = {"maze": {"rows": rows}, "start": [0.5, 6.5], "goal": [1.5, 0.5],
            "robot_radius": 0.3, "time_limit_s": 0.5}
    for change in ({"robot_radius": 2e-206}, {"robot_radius": 1e-6},
                   {"params": {"safety_margin": 1e-300}}):
        r = fuzz_client.post("/api/plan", json={**base, **change})
        assert r.status_code == 200 and r.json()["status"] == "success", (change, r.text[:300])
