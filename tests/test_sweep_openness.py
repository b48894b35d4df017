"""The openness sweep: its settings make solvable mazes, and its ratios are the paper's."""

from __future__ import annotations

import sys
from pathlib import Path
from types import SimpleNamespace

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))

import sweep_openness as sw  # noqa: E402


def test_every_setting_makes_a_solvable_maze():
    probs, meta = sw.problems(1)
    assert len(probs) == len(sw.settings())  # none skipped
    for p in probs:
        assert p.maze.extent == (500.0, 500.0) and p.radius == 2.5
        assert 0.3 < meta[p.name]["openness"] < 1.0
    opens = [meta[p.name]["openness"] for p in probs if meta[p.name]["family"] == "random"]
    assert opens == sorted(opens, reverse=True)  # denser walls, less open


def rec(name: str, label: str, seconds: float, length: float, ok: bool = True) -> dict:
    return {"problem": SimpleNamespace(name=name), "task": {"label": label, "seed": 0},
            "ok": ok, "wall_ms": seconds * 1e3, "metrics": {"path_length_m": length}}


def test_ratios_are_medians_of_successful_plans_over_rrts():
    records = [rec("m", sw.PAPER, t, 105.0) for t in (0.5, 0.6, 9.0)]
    records += [rec("m", sw.PAPER, 10.0, 0.0, ok=False)]
    records += [rec("m", sw.DEFAULT, 2.0, 99.0)] * 2
    records += [rec("m", sw.RRT, t, 100.0) for t in (1.0, 1.0, 1.0, 1.0)]
    meta = {"m": {"family": "random", "axis": "wall density", "level": 0.05,
                  "openness": 0.9}}
    plans = sw.plan_rows(records, meta)
    assert plans[0] == {"problem": "m", **meta["m"], "planner": sw.PAPER, "seed": 0,
                        "ok": True, "time_s": 0.5, "length_m": 105.0}
    rows = [r for r in sw.ratios(sw.per_maze(plans), meta) if r["level"] == 0.05
            and r["family"] == "random"]
    paper, default = rows
    assert paper["time_ratio"] == pytest.approx(0.6) and paper["length_ratio"] == 1.05
    assert paper["success"] == 0.75 and paper["rrt_success"] == 1.0
    assert sw.holds(paper) and not sw.holds(default)


def test_verdict_names_where_the_claim_holds():
    rows = [{"family": "random", "axis": "wall density", "level": 0.05, "method": sw.PAPER,
             "time_ratio": 0.5, "length_ratio": 1.05},
            {"family": "random", "axis": "wall density", "level": 0.4, "method": sw.PAPER,
             "time_ratio": 0.9, "length_ratio": 1.0},
            {"family": "braid", "axis": "corridor width m", "level": 15, "method": sw.DEFAULT,
             "time_ratio": 3.0, "length_ratio": 0.8}]
    text = sw.verdict(rows)
    assert "**rrt-gpmp2 (paper)**: the claim holds on 1 of 2 settings (random wall density " \
           "0.05)" in text
    assert "on 1 more (random wall density 0.4)" in text
    assert "**rrt-gpmp2 (geodesic)**: the claim holds on 0 of 1 settings;" in text
