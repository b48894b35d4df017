"""GET /api/planners (ranges match validation), health, OpenAPI, docs, static hooks."""

from __future__ import annotations

import re

import pytest
from api_helpers import make_settings, small_problem
from fastapi.testclient import TestClient
from pydantic import ValidationError

from app.main import create_app
from app.schemas import PlanParamsIn, PlanRequest, SimulateRequest
from planner.core.planners import PLANNERS, SPECS, TITLES


def test_health(client):
    r = client.get("/api/health")
    assert r.status_code == 200
    data = r.json()
    assert data["status"] == "ok" and data["workers"] == 2 and data["capacity"] == 10


def test_planners_lists_every_planner_and_knob(client):
    data = client.get("/api/planners").json()
    assert [p["name"] for p in data["planners"]] == list(PLANNERS)
    assert [p["title"] for p in data["planners"]] == [TITLES[n] for n in PLANNERS]
    star = next(p for p in data["planners"] if p["name"] == "rrtstar")
    assert SPECS["rrtstar"].note in star["description"]
    planner = next(p for p in data["request"] if p["name"] == "planner")
    assert planner["choices"] == list(PLANNERS)
    assert all(f"{name}: " in planner["description"] for name in PLANNERS)
    assert "old spelling" in planner["description"]
    knobs = {p["name"]: p for p in data["params"]}
    assert set(knobs) == set(PlanParamsIn.model_fields)
    for planner in data["planners"]:
        assert set(planner["params"]) <= set(knobs)
    assert knobs["init"]["choices"] == ["geodesic", "straight"]
    assert knobs["goal_bias"]["minimum"] == 0 and knobs["goal_bias"]["maximum"] == 1
    assert knobs["step"]["minimum"] == 1e-6 and knobs["step"]["unit"] == "m"
    assert knobs["safety_margin"]["nullable"] is True
    assert knobs["turning_radius"]["nullable"] is True and knobs["turning_radius"]["unit"] == "m"
    assert data["max_time_limit_s"] == 10.0
    sim = {p["name"]: p for p in data["simulate"]}
    assert sim["current"]["maximum"] == 3.0 and sim["wind"]["minimum"] == -40.0


def _valid(model, section: str, name: str, value) -> bool:
    base = {"params": {}, **small_problem()}
    if section == "params":
        body = {**base, "params": {name: value}}
    elif section == "request":
        body = {**base, name: value}
    else:
        model, body = SimulateRequest, {"path": [[0, 0], [1, 1]], name: value}
    try:
        model.model_validate(body)
    except ValidationError:
        return False
    return True


@pytest.mark.parametrize("section", ["request", "params", "simulate"])
def test_reported_ranges_are_the_validated_ranges(client, section):
    """At each reported bound the value is accepted; just beyond it, rejected."""
    for spec in client.get("/api/planners").json()[section]:
        name = spec["name"]
        wrap = (lambda v: [v, v]) if spec["type"] == "point" else (lambda v: v)
        step = 1 if spec["type"] == "integer" else 1e-6
        for key, inside, beyond in (
            ("minimum", 0, -step), ("maximum", 0, step),
            ("exclusive_minimum", step, 0), ("exclusive_maximum", -step, 0),
        ):
            bound = spec.get(key)
            if bound is None:
                continue
            if spec["type"] == "integer":
                bound = int(bound)
            assert _valid(PlanRequest, section, name, wrap(bound + inside)), (name, key)
            assert not _valid(PlanRequest, section, name, wrap(bound + beyond)), (name, key)
        for choice in spec.get("choices") or []:
            assert _valid(PlanRequest, section, name, choice)
        if spec.get("choices"):
            assert not _valid(PlanRequest, section, name, "not-a-choice")


def test_openapi_documents_the_api(client):
    spec = client.get("/openapi.json").json()
    paths = spec["paths"]
    for path in ("/api/plan", "/api/simulate", "/api/mazes", "/api/mazes/{name}",
                 "/api/health", "/api/planners"):
        assert path in paths
    assert set(paths["/api/mazes/{name}"]) == {"get", "put", "delete"}
    plan = paths["/api/plan"]["post"]["responses"]
    assert {"200", "413", "422", "503"} <= set(plan)
    docs = client.get("/docs")
    assert docs.status_code == 200
    # Swagger UI's assets come from this server (the docs work offline), not a CDN
    assets = re.findall(r'(?:src|href)="([^"]+\.(?:js|css))"', docs.text)
    assert assets and all(a.startswith("/") for a in assets), assets
    assert all(client.get(a).status_code == 200 for a in assets)


def test_static_hooks(tmp_path):
    static = tmp_path / "static"
    static.mkdir()
    (static / "index.html").write_text("<!doctype html><title>scene</title>")
    (static / "app.js").write_text("console.log(1)")
    bench = tmp_path / "benchmarks.md"
    settings = make_settings(tmp_path, static_dir=static, benchmarks_file=bench)
    client = TestClient(create_app(settings))  # no lifespan needed
    assert client.get("/benchmarks").status_code == 404
    bench.write_text("# Benchmarks\n\n| a | b |\n|---|---|\n| 1 | 2 |\n")
    r = client.get("/benchmarks")
    assert r.status_code == 200 and r.headers["content-type"].startswith("text/markdown")
    assert r.text.startswith("# Benchmarks")
    r = client.get("/benchmarks", headers={"accept": "text/html"})
    assert r.headers["content-type"].startswith("text/html")
    assert "<h1>Benchmarks</h1>" in r.text and "<table>" in r.text and "<th>a</th>" in r.text
    r = client.get("/")
    assert r.status_code == 200 and "scene" in r.text
    assert client.get("/static/app.js").text == "console.log(1)"


def test_every_figure_of_the_benchmarks_page_answers(tmp_path):
    """The page's images are relative links beside docs/benchmarks.md: each one it shows
    must answer 200 with a PNG (two answered 404), and nothing but a PNG is served there."""
    client = TestClient(create_app(make_settings(tmp_path)))
    page = client.get("/benchmarks", headers={"accept": "text/html"}).text
    figures = re.findall(r'<img src="([^"]+)"', page)
    assert figures, "the page shows no figure"
    for src in figures:
        r = client.get(src)
        assert r.status_code == 200 and r.headers["content-type"] == "image/png", src
        assert r.content.startswith(b"\x89PNG")
    assert client.get("/benchmarks/api.md").status_code == 404
    assert client.get("/benchmarks/..%2Fpyproject.toml").status_code == 404


def test_no_index_page_without_the_file(tmp_path):
    settings = make_settings(tmp_path, static_dir=tmp_path / "missing")
    client = TestClient(create_app(settings))
    assert client.get("/").status_code == 404
    assert client.get("/api/health").status_code == 200


def test_settings_from_the_environment(monkeypatch, tmp_path):
    from app.settings import Settings

    monkeypatch.setenv("RRT_GPMP2_PORT", "9123")
    monkeypatch.setenv("RRT_GPMP2_DATA_DIR", str(tmp_path / "d"))
    monkeypatch.setenv("RRT_GPMP2_WORKERS", "3")
    s = Settings()
    assert (s.port, s.workers, s.data_dir) == (9123, 3, tmp_path / "d")
    assert s.host == "127.0.0.1" and s.viser_port == 8080
    assert Settings.model_fields["data_dir"].default_factory().name == "mazes"


@pytest.mark.parametrize(("method", "url", "allow"), [
    ("OPTIONS", "/api/mazes/comb", "DELETE, GET, PUT"),
    ("POST", "/api/mazes/x", "DELETE, GET, PUT"),
    ("PATCH", "/api/plan", "POST"), ("POST", "/api/mazes", "GET"),
])
def test_405_lists_every_method_of_the_path(client, method, url, allow):
    """Starlette listed only the first route's (GET) for /api/mazes/{name} (schemathesis
    ST205)."""
    r = client.request(method, url)
    assert r.status_code == 405 and r.headers["allow"] == allow


def test_the_exactly_one_rules_are_in_the_schema(client):
    schemas = client.get("/openapi.json").json()["components"]["schemas"]
    rules = {"MazeIn": ("rows", "map"), "PlanRequest": ("maze", "maze_id", "chart_id")}
    for model, names in rules.items():
        one_of = schemas[model]["oneOf"]
        assert [branch["required"] for branch in one_of] == [[n] for n in names]
