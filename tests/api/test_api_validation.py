"""Every bad field gives a 422 whose ``loc`` names the field and whose ``msg`` the problem."""

from __future__ import annotations

import json

import pytest
from api_helpers import open_rows, small_problem


def _post_raw(client, text: str, url: str = "/api/plan"):
    return client.post(url, content=text, headers={"content-type": "application/json"})


def _detail(r, status: int = 422) -> list[dict]:
    assert r.status_code == status, r.text
    detail = r.json()["detail"]
    assert isinstance(detail, list) and detail
    for item in detail:
        assert set(item) == {"loc", "msg", "type"}
    return detail


def _one(r, loc: list, *words: str, status: int = 422) -> dict:
    detail = _detail(r, status)
    hits = [d for d in detail if d["loc"][: len(loc)] == loc]
    assert hits, f"no error at {loc}: {detail}"
    msg = " ".join(d["msg"] for d in hits).lower()
    for word in words:
        assert word.lower() in msg, f"{word!r} not in {msg!r}"
    return hits[0]


# ----------------------------------------------------------------- engine-side checks
@pytest.mark.parametrize("field", ["start", "goal"])
def test_point_outside_the_map(client, field):
    r = client.post("/api/plan", json=small_problem(**{field: [50.0, 3.0]}))
    _one(r, ["body", field], "outside the map")


@pytest.mark.parametrize("field", ["start", "goal"])
def test_point_inside_an_obstacle(client, field):
    rows = open_rows()
    rows[12 - 1 - 5] = "." * 10 + "@@@" + "." * 7  # cells x 10..13, y 5..6
    r = client.post("/api/plan", json=small_problem(maze={"rows": rows}, **{field: [11.5, 5.5]}))
    _one(r, ["body", field], "inside an obstacle")


def test_point_closer_than_the_radius(client):
    r = client.post("/api/plan", json=small_problem(start=[0.3, 6.0]))
    _one(r, ["body", "start"], "closer than the robot radius")


@pytest.mark.parametrize(("change", "loc", "words"), [
    ({"robot_radius": 7.0}, ["body", "robot_radius"], ("no point of the 20 x 12 m map",)),
    ({"params": {"safety_margin": 1000.0}}, ["body", "params", "safety_margin"],
     ("no point of the 20 x 12 m map",)),
    ({"params": {"support_spacing": 1e-4}}, ["body", "params", "support_spacing"],
     ("support states", "over 10000", "or more")),
])
def test_sizes_the_map_cannot_hold(client, change, loc, words):
    """Answered at once: such a radius or margin used to build gigabytes of clearance
    tables, such a spacing hundreds of thousands of support states."""
    r = client.post("/api/plan", json={**small_problem(), **change})
    _one(r, loc, *words)


def test_missing_start_without_a_maze_default(client):
    body = small_problem()
    del body["start"]
    _one(client.post("/api/plan", json=body), ["body", "start"], "no default")


# ----------------------------------------------------------------- maze grids
def test_ragged_rows(client):
    rows = open_rows()
    rows[3] = "." * 19
    _one(client.post("/api/plan", json=small_problem(maze={"rows": rows})),
         ["body", "maze", "rows"], "ragged", "row 3")


def test_unknown_character(client):
    rows = open_rows()
    rows[2] = "." * 5 + "x" + "." * 14
    _one(client.post("/api/plan", json=small_problem(maze={"rows": rows})),
         ["body", "maze", "rows"], "unknown character", "'x'")


def test_rows_and_map_together(client):
    body = small_problem(maze={"rows": open_rows(), "map": "type octile"})
    _one(client.post("/api/plan", json=body), ["body", "maze"], "exactly one")


def test_malformed_moving_ai_map(client):
    body = small_problem(maze={"map": "type octile\nheight 2\nwidth 3\nmap\n...\n"})
    _one(client.post("/api/plan", json=body), ["body", "maze", "map"], "height 2")


@pytest.mark.parametrize("value", [0, -1.0, 5e-324, 1e-310, 2.2e-308, 1e-4])
def test_non_positive_or_tiny_resolution(client, value):
    body = small_problem(maze={"rows": open_rows(), "resolution": value})
    _one(client.post("/api/plan", json=body), ["body", "maze", "resolution"],
         "greater than or equal to 0.001")


@pytest.mark.parametrize("value", [5e-324, 1e-320, 1e-310, 2.2e-308, 1e-300, 1e-9])
@pytest.mark.parametrize("field", ["support_spacing", "obstacle_sigma", "qc", "step"])
def test_tiny_positive_knobs(client, field, value):
    """Subnormal and tiny numbers raised deep inside the engine (OverflowError, LinAlgError,
    IndexError) and came back as 200 "planner error: ..."; they are refused at the door."""
    r = client.post("/api/plan", json=small_problem(params={field: value}))
    _one(r, ["body", "params", field], "greater than or equal to 0.000001")


@pytest.mark.parametrize("value", [5e-324, 1e-310, 1e-6, 0.001])
def test_tiny_time_limit(client, value):
    """An RRT given a budget already spent raised ValueError in the engine."""
    r = client.post("/api/plan", json=small_problem(time_limit_s=value, planner="rrt"))
    _one(r, ["body", "time_limit_s"], "greater than or equal to 0.01")


@pytest.mark.parametrize("text", ["Infinity", "-Infinity", "NaN"])
@pytest.mark.parametrize("field", ["support_spacing", "obstacle_sigma", "qc", "step"])
def test_non_finite_knobs(client, field, text):
    raw = json.dumps(small_problem(params={field: "__V__"})).replace('"__V__"', text)
    _one(_post_raw(client, raw), ["body", "params", field])


# ----------------------------------------------------------------- numbers
def test_negative_radius(client):
    _one(client.post("/api/plan", json=small_problem(robot_radius=-0.5)),
         ["body", "robot_radius"], "greater than or equal to 0")


@pytest.mark.parametrize(
    ("field", "token"),
    [("start", "[NaN, 2.0]"), ("goal", "[2.0, Infinity]"), ("robot_radius", "NaN"),
     ("time_limit_s", "Infinity"), ("time_limit_s", "-Infinity")],
)
def test_nan_and_infinity_are_rejected(client, field, token):
    body = small_problem()
    body[field] = "__TOKEN__"
    text = json.dumps(body).replace('"__TOKEN__"', token)
    item = _one(_post_raw(client, text), ["body", field], "finite")
    assert item["type"] == "finite_number"


def test_nan_inside_params(client):
    text = json.dumps(small_problem(params={"qc": "__T__"})).replace('"__T__"', "NaN")
    _one(_post_raw(client, text), ["body", "params", "qc"], "finite")


@pytest.mark.parametrize("point", [[1.0], [1.0, 2.0, 3.0], [], "1,2", {"x": 1, "y": 2}])
def test_points_have_two_numbers(client, point):
    _detail(client.post("/api/plan", json=small_problem(start=point)))
    r = client.post("/api/plan", json=small_problem(start=point))
    assert r.json()["detail"][0]["loc"][:2] == ["body", "start"]


@pytest.mark.parametrize(
    ("field", "value"),
    [("seed", "5"), ("seed", 1.5), ("seed", True), ("time_limit_s", "10"), ("trace", "yes"),
     ("robot_radius", "1")],
)
def test_no_type_coercion(client, field, value):
    _one(client.post("/api/plan", json=small_problem(**{field: value})), ["body", field])


def test_zero_time_limit(client):
    _one(client.post("/api/plan", json=small_problem(time_limit_s=0)),
         ["body", "time_limit_s"], "greater than or equal to 0.01")


# ----------------------------------------------------------------- choices and names
def test_unknown_planner(client):
    item = _one(client.post("/api/plan", json=small_problem(planner="astar")),
                ["body", "planner"], "rrt-gpmp2")
    assert item["type"] == "literal_error"


def test_unknown_maze_id(client):
    body = {"maze_id": "no-such-maze"}
    _one(client.post("/api/plan", json=body), ["body", "maze_id"], "unknown maze", "no-such-maze")


@pytest.mark.parametrize("name", ["../paper-1", "..", "a/b", ".hidden", "x" * 65, "a b"])
def test_maze_id_must_be_a_safe_name(client, name):
    _one(client.post("/api/plan", json={"maze_id": name}), ["body", "maze_id"], "pattern")


def test_maze_and_maze_id_together(client):
    body = small_problem(maze_id="small-perfect")
    _one(client.post("/api/plan", json=body), ["body"], "exactly one")


def test_neither_maze_nor_maze_id(client):
    body = small_problem()
    del body["maze"]
    _one(client.post("/api/plan", json=body), ["body"], "exactly one")


def test_unknown_fields_are_rejected(client):
    _one(client.post("/api/plan", json=small_problem(colour="red")), ["body", "colour"],
         "extra")
    _one(client.post("/api/plan", json=small_problem(params={"stepp": 3})),
         ["body", "params", "stepp"], "extra")


@pytest.mark.parametrize(
    ("param", "value", "words"),
    [("goal_bias", 1.5, "less than or equal to 1"),
     ("step", 0, "greater than or equal to 0.000001"),
     ("n_support", 1, "greater than or equal to 2"), ("init", "spline", "geodesic"),
     ("rrt_algorithm", "prm", "rrtconnect"), ("max_iterations", 10**6, "less than"),
     ("safety_margin", -1, "greater than or equal to 0"),
     ("qc", 0, "greater than or equal to 0.000001"),
     ("turning_radius", -0.5, "greater than or equal to 0"),
     ("detour_rounds", -1, "greater than or equal to 0"),
     ("detour_rounds", 11, "less than or equal to 10"), ("detour_rounds", 1.5, "integer"),
     ("final_pass", 5, "boolean")],
)
def test_params_ranges(client, param, value, words):
    r = client.post("/api/plan", json=small_problem(params={param: value}))
    _one(r, ["body", "params", param], words)


# ----------------------------------------------------------------- bodies
@pytest.mark.parametrize("text", ["", "{", "[1, 2]", "null", '"maze"', "{'a': 1}"])
def test_malformed_bodies(client, text):
    _detail(_post_raw(client, text))


@pytest.mark.parametrize(("body", "why"), [
    (b'{"maze_id": "\xff\xfe"}', "not valid UTF-8"),
    (b"[" * 100_000, "nests too deeply"),
    (b'{"maze": ' * 50_000, "nests too deeply"),
])
def test_undecodable_bodies_are_422_of_the_documented_shape(client, body, why):
    """They were a bare ``400 {"detail": "There was an error parsing the body"}``."""
    for url in ("/api/plan", "/api/simulate"):
        item = _one(_post_raw(client, body, url), ["body"], why)
        assert item["type"] == "json_invalid"
    r = client.put("/api/mazes/undecodable", content=body,
                   headers={"content-type": "application/json"})
    _one(r, ["body"], why)


def test_maze_over_the_size_cap_is_413(client, api_app, monkeypatch):
    monkeypatch.setattr(api_app.state.settings, "max_cells", 100)
    item = _one(client.post("/api/plan", json=small_problem()), ["body", "maze", "rows"],
                "240 cells", "limit of 100", status=413)
    assert item["type"] == "too_large"
    text = "type octile\nheight 12\nwidth 20\nmap\n" + "\n".join(open_rows()) + "\n"
    _one(client.post("/api/plan", json=small_problem(maze={"map": text})),
         ["body", "maze", "map"], "limit of 100", status=413)
    _one(client.post("/api/plan", json={"maze_id": "small-perfect"}), ["body", "maze_id"],
         "limit of 100", status=413)


def test_body_over_the_byte_cap_is_413(client, api_app, monkeypatch):
    monkeypatch.setattr(api_app.state.settings, "max_request_bytes", 2000)
    body = small_problem(maze={"rows": open_rows(200, 50)})
    _one(client.post("/api/plan", json=body), ["body"], "over the limit", status=413)

    def chunks():  # no Content-Length: counted while streaming
        text = json.dumps(body).encode()
        for i in range(0, len(text), 500):
            yield text[i : i + 500]

    r = client.post("/api/plan", content=chunks(), headers={"content-type": "application/json"})
    _one(r, ["body"], "over the limit", status=413)


@pytest.mark.parametrize(
    "text",
    ['{"maze": {"rows": ["..\\ud800", "..."]}, "start": [1, 1], "goal": [2, 1]}',
     '{"maze_id": "small-perfect", "\\udfff": 1}',
     '{"maze": {"map": "type o\\nheight 1\\nwidth 3\\nmap\\n.\\ud800."}, "start": [1, 0.5]}',
     '{"maze_id": "\\ud800"}', '{"maze_id": "small-perfect", "planner": "\\ud800"}'],
)
def test_lone_surrogates_are_a_422(client, text):
    """JSON may carry lone surrogates (\\ud800); they must never reach an encoder unchecked."""
    r = _post_raw(client, text)
    assert r.status_code == 422, r.text
    r.json()


def test_a_maze_without_a_free_cell(client):
    """The engine's clearance checker raised on it; every start is inside a wall anyway."""
    walls = {"rows": ["@@@", "@@@"]}
    _one(client.post("/api/plan", json=small_problem(maze=walls, start=[0.5, 0.5],
                                                      goal=[2.5, 1.5])),
         ["body", "start"], "no free cell")
    _one(client.post("/api/simulate", json={"path": [[0, 0], [1, 1]], "maze": walls}),
         ["body", "maze"], "no free cell")
    r = client.put("/api/mazes/all-walls", json={**walls, "start": [0.5, 0.5]})
    _one(r, ["body", "start"], "no free cell")
