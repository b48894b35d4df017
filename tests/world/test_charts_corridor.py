"""Chart windows too large to rasterise whole: accepted, planned in the window of the route's
corridor (cut from the vectors, its own frame), the path checked against the vector hazards
and handed back in the caller's frame; the corridor's cap an error naming the bbox."""

from __future__ import annotations

import numpy as np
import pytest
from charts_helpers import CELL, POPLAR_BBOX, POPLAR_GOAL, POPLAR_START

import planner.world.charts.world as chart_world
import planner.world.world as engine_world
from planner.charts_mission import chart_problem, load_chart, plan_on_chart
from planner.core.errors import BudgetError
from planner.core.metrics import path_length
from planner.core.params import PlanParams
from planner.world import budget
from planner.world.charts import ChartError

PARAMS = PlanParams(time_limit_s=20.0, seed=0)
ON_POPLAR_ISLAND = (38.77, -76.385)


@pytest.fixture
def large(monkeypatch):
    """Windows of over 20 000 cells are not rasterised whole (as over 4 M are), and Worlds
    of over 20 000 cells are tiled (as over 1 M are): the real paths, at test size."""
    monkeypatch.setattr(chart_world, "WHOLE_CELLS", 20_000)
    monkeypatch.setattr(engine_world, "TILED_CELLS", 20_000)


def test_the_whole_cell_at_5_m_is_accepted_and_never_rasterised_whole():
    world = load_chart(CELL)  # 5 m per cell over 48 x 74 km: about 170 M cells
    assert not world.whole and world.window.cells > 100_000_000
    with pytest.raises(BudgetError, match="rasterised whole") as err:
        _ = world.maze  # what needs the whole raster (the API's simulate, export) is refused
    assert err.value.field == "bbox"
    assert world.coarse.classes.size < 400_000
    # the endpoint checks burn a patch round the point
    start = world.to_local(np.array([POPLAR_START]))[0]
    assert world.why_not_navigable(start) is None
    land = world.to_local(np.array([ON_POPLAR_ISLAND]))[0]
    with pytest.raises(ChartError, match=r"is on land \(LNDARE\).*nearest navigable water"):
        world.check_endpoint(land, "goal")


def test_a_large_window_plans_in_its_corridor_as_a_whole_one(large):
    world = load_chart(CELL, bbox=POPLAR_BBOX, resolution=25)  # 348 x 312 cells
    assert not world.whole
    planned = plan_on_chart(world, POPLAR_START, POPLAR_GOAL, params=PARAMS)
    assert planned.ok, planned.result.reason
    assert planned.check.clear and planned.check.min_clearance >= world.radius
    path = planned.result.path  # in the caller's frame
    ends = world.to_local(np.array([POPLAR_START, POPLAR_GOAL]))
    assert np.allclose(path[[0, -1]], ends, atol=1e-6)
    w, h = world.extent
    assert (path >= -1e-6).all() and (path[:, 0] <= w).all() and (path[:, 1] <= h).all()
    assert np.allclose(planned.path_geo[[0, -1]], [POPLAR_START, POPLAR_GOAL], atol=1e-9)
    # the same mission on the window rasterised whole: the same way round Poplar Island
    chart_world.WHOLE_CELLS = 4_000_000
    whole = plan_on_chart(load_chart(CELL, bbox=POPLAR_BBOX, resolution=25), POPLAR_START,
                          POPLAR_GOAL, params=PARAMS)
    assert whole.ok
    assert path_length(path) == pytest.approx(path_length(whole.result.path), rel=0.03)
    metrics = planned.result.metrics
    assert metrics["total_ms"] >= metrics["chart_ms"] + metrics["vector_check_ms"]
    assert planned.timings["corridor_rounds"] >= 1


def test_the_first_mission_counts_the_chart_load_in_its_total(large):
    world = load_chart(CELL, bbox=POPLAR_BBOX, resolution=25)
    loaded = sum(world.timings[k] for k in ("read_s", "hazards_s", "rasterise_s"))
    first = chart_problem(world, POPLAR_START, POPLAR_GOAL)
    again = chart_problem(world, POPLAR_START, POPLAR_GOAL)
    assert first.seconds >= loaded > 0
    assert again.seconds < first.seconds
    assert first.world.whole and first.parent is world


def test_a_corridor_past_the_cap_names_the_bbox(large, monkeypatch):
    monkeypatch.setattr(budget, "MAX_WORK_CELLS", 5_000)
    world = load_chart(CELL, bbox=POPLAR_BBOX, resolution=25)
    with pytest.raises(BudgetError) as err:
        chart_problem(world, POPLAR_START, POPLAR_GOAL)
    assert err.value.field == "bbox"
    assert "over the limit" in err.value.message and "resolution" in err.value.message


def test_the_command_line_says_so_in_one_line_and_exits_2(large, monkeypatch, capsys):
    from app.cli import main

    monkeypatch.setattr(budget, "MAX_WORK_CELLS", 5_000)
    lon0, lat0, lon1, lat1 = POPLAR_BBOX
    argv = ["plan", "--chart", str(CELL), "--bbox", str(lon0), str(lat0), str(lon1),
            str(lat1), "--resolution", "25", "--start-geo", *map(str, POPLAR_START),
            "--goal-geo", *map(str, POPLAR_GOAL)]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "bbox" in err and "over the limit" in err
