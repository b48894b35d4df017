"""app.scene.compare: per-planner runs over seeds as medians and spread, the strip charts'
data and the table, without a browser."""

from __future__ import annotations

import numpy as np
import pytest
from scene_helpers import cells

from app.scene import style
from app.scene.compare import (
    COLOURS,
    KEYS,
    Spread,
    aggregate,
    banner,
    breakdown_markdown,
    spread_text,
    strip_chart,
    table_html,
)
from app.scene.compare import LOST as LOST_TEXT
from planner.core.result import PlanResult
from planner.core.trace import Trace


def result(total: float, length: float | None = None, turns: int = 0) -> PlanResult:
    ok = length is not None
    metrics = {"total_ms": total, "time_breakdown_ms": {
        "world": 0.0, "route": 0.0, "gpmp2": total / 2, "rrt": total / 4, "smoothing": 0.0,
        "verify": 0.0, "other": total / 4}}  # fmt: skip
    if ok:
        metrics.update(path_length_m=length, smoothness_deg_per_m=length / 100,
                       sharp_turns=turns)  # fmt: skip
    return PlanResult("success" if ok else "failure", None if ok else "no path",
                      np.zeros((2, 2)), metrics, Trace(enabled=False))  # fmt: skip


RUNS = {
    "rrt-gpmp2": [(0, result(100, 50)), (1, result(300, 52, 1)), (2, result(200, 51)),
                  (3, result(900, 60, 3)), (4, result(400, 55))],
    "rrt": [(0, result(50, 80)), (1, result(70)), (2, None), (3, result(60, 90, 5))],
}  # fmt: skip


def test_aggregate_medians_and_spread() -> None:
    s = aggregate(RUNS)
    assert list(s) == ["rrt-gpmp2", "rrt"]
    a, b = s["rrt-gpmp2"], s["rrt"]
    assert (a.runs, a.ok) == (5, 5) and (b.runs, b.ok) == (4, 2)
    assert a.stats["total_ms"] == Spread(5, 300.0, 200.0, 400.0, 100.0, 900.0)
    assert a.values["path_length_m"] == (50, 51, 52, 55, 60)
    assert a.median_seed == 1 and a.median_run is RUNS["rrt-gpmp2"][1][1]
    # a failed run's time counts, its (missing) length does not; a lost job counts nowhere
    assert b.values["total_ms"] == (50, 60, 70) and b.stats["total_ms"].median == 60
    assert b.values["path_length_m"] == (80, 90) and b.stats["path_length_m"].median == 85
    assert b.stats["sharp_turns"] == Spread(2, 2.5, 1.25, 3.75, 0.0, 5.0)


def test_nothing_found_has_no_spread() -> None:
    s = aggregate({"gpmp2": [(0, result(10)), (1, None)]})["gpmp2"]
    assert s.ok == 0 and s.stats["path_length_m"] is None
    assert spread_text(s.stats["path_length_m"]) == "-"


def test_table_and_banner_quote_the_same_medians() -> None:
    s = aggregate(RUNS)
    rows = cells(table_html(s))
    assert rows[1] == ["RRT-GPMP2", "5/5", "300 100-900", "52 50-60", "0.52 0.50-0.60",
                       "0 0-3"]  # fmt: skip
    assert rows[2] == ["RRT", "2/4", "60 50-70", "85 80-90", "0.85 0.80-0.90", "2.5 0-5"]
    # the planner with runs that found no path says why, under its row
    assert rows[3] == ["no path: no path (1 of 4 runs); " + LOST_TEXT + " (1 of 4 runs)"]
    assert "- **RRT-GPMP2**, seed 1: total 300 ms = World/SDF 0 + route 0 + GPMP2 150" \
        in breakdown_markdown(s)
    text, kind = banner(s)
    assert text == ("compared over 5 seed(s): 2 of 2 planners found paths; RRT-GPMP2 5/5 "
                    "paths, median 300 ms | RRT 2/4 paths, median 60 ms")  # fmt: skip
    assert kind == "partial"  # not red: both found paths


def test_a_planner_that_found_nothing_says_why_and_only_then_is_the_banner_red() -> None:
    runs = {"gpmp2": [(k, result(10)) for k in range(5)],
            "rrt": [(k, result(20, 80)) for k in range(5)]}
    s = aggregate(runs)
    assert s["gpmp2"].why_not() == "no path (5 of 5 runs)"
    text, kind = banner(s)
    assert "GPMP2 0/5 paths, median 10 ms (no path: no path)" in text and kind == "partial"
    assert "1 of 2 planners found paths" in text
    assert banner(aggregate({"gpmp2": runs["gpmp2"]}))[1] == "error"
    assert banner(aggregate({"rrt": runs["rrt"]}))[1] == "ok"
    table = table_html(s)
    assert "no path: no path (5 of 5 runs)" in " ".join(sum(cells(table), []))


def test_table_columns_are_padded_apart() -> None:
    import re

    table = table_html(aggregate(RUNS))
    for cell in re.findall(r"<td style=\"([^\"]*)\"", table):
        if "colspan" in cell:
            continue
        assert re.search(r"padding:\d+px (\d+)px", cell), cell
        # each side padded: neighbouring columns at least 8 px apart
        assert int(re.search(r"padding:\d+px (\d+)px", cell).group(1)) >= 4
    assert "white-space:nowrap" in table  # a range never breaks at its dash


def test_strip_chart_puts_each_planners_runs_in_its_slot() -> None:
    s = aggregate(RUNS)
    chart = strip_chart(s, "total_ms")
    x, a, b, med = chart.data
    assert np.all(np.diff(x) > 0)  # uPlot wants x sorted
    assert np.all((x[np.isfinite(a)] >= -0.25) & (x[np.isfinite(a)] <= 0.25))
    assert np.all((x[np.isfinite(b)] >= 0.75) & (x[np.isfinite(b)] <= 1.25))
    np.testing.assert_array_equal(a[np.isfinite(a)], [100, 200, 300, 400, 900])  # sorted
    np.testing.assert_array_equal(b[np.isfinite(b)], [50, 60, 70])
    assert med[x == 0.0] == 300 and med[x == 1.0] == 60 and np.isfinite(med).sum() == 2
    lo, hi = chart.scales["y"]["range"]
    assert lo <= 50 and hi >= 900
    assert chart.axes[0]["values"] == ("RRT-GPMP2", "RRT")
    assert [se["label"] for se in chart.series] == ["planner", "RRT-GPMP2", "RRT global",
                                                    "median"]  # fmt: skip
    assert chart.series[1]["points"]["fill"] == style.hex_colour(COLOURS["rrt-gpmp2"])


def distance(a: style.Rgb, b: style.Rgb) -> float:
    return float(np.linalg.norm(np.subtract(a, b, dtype=float)))


@pytest.mark.parametrize("key", KEYS)
def test_each_planner_has_its_own_colour_apart_from_the_scenes(key: str) -> None:
    others = [COLOURS[k] for k in KEYS if k != key]
    assert min(distance(COLOURS[key], c) for c in others) > 60
    for taken in (style.GPMP2, style.RRT, style.GOAL, style.START, style.PART):
        assert distance(COLOURS[key], taken) > 80


def test_rrt_stars_star_is_no_markdown_emphasis() -> None:
    s = aggregate({"rrtstar": [(0, result(2000, 900))]})
    assert cells(table_html(s))[1][:2] == ["RRT*", "1/1"]
    assert "- **RRT\\* global**, seed 0" in breakdown_markdown(s)


def test_the_last_tilted_planner_name_has_room_in_the_chart() -> None:
    from app.scene.compare import RIGHT_ROOM_PER_CHAR

    runs = {k: [(0, result(10, 50))] for k in KEYS}
    chart = strip_chart(aggregate(runs), "total_ms")
    assert chart.axes[0]["rotate"] == -30
    right = chart.scales["x"]["range"][1]
    longest = max(len(v) for v in chart.axes[0]["values"])  # "RRTConnect"
    assert right - (len(KEYS) - 1) >= 0.4 + RIGHT_ROOM_PER_CHAR * longest


@pytest.mark.parametrize(("key", "algorithm"), [
    ("rrt-gpmp2", "rrt"), ("gpmp2", "rrt"), ("rrt", "rrt"), ("rrtconnect", "rrtconnect"),
    ("rrtstar", "rrtstar")])  # fmt: skip
def test_every_planner_choice_reaches_the_engine(key: str, algorithm: str) -> None:
    """A Compare key is the engine's planner name (its OMPL planner once resolved)."""
    from app.scene.plan_ctl import PlanForm
    from app.scene.tabs.plan import PLANNER_LABELS

    assert key in PLANNER_LABELS.values()  # the Plan tab offers it too
    params = PlanForm(planner=key, seed=3).params(seed=7)
    assert (params.planner, params.seed) == (key, 7)
    params.validate()
    assert params.resolved().rrt.algorithm == algorithm
