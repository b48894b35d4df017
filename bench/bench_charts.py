"""Missions on the bundled ENC cell (US4MD81M, Chesapeake Bay; NOT FOR NAVIGATION).

Each mission runs in a fresh process (its timings cold, its peak memory its own): the chart
read (the cell's layers through pyogrio, its updates applied), the hazards cut to the window
and rasterised, the plan (``planner.charts_mission.plan_on_chart``: RRT-GPMP2 on the raster,
seeded) and the check against the vector hazards. Per mission: the times, the peak resident
memory (``ru_maxrss``, taken before the reference optimum), the path's length against the
fast-marching optimum on the same raster (``planner.world.geodesic.geodesic_length``,
``refine`` 3) and the clearance verified against the vectors, with the robot radius.

Then the read alone: ``read_s57(cache=False)`` on the bundled cell in a fresh process, the
first read (GDAL's drivers loading) and the median of the next ones.

Targets: every mission verified clear against the vector hazards; length <= 1.05 x the optimum;
reading the bundled cell's layers <= 1 s.

``--size``: issue 30's missions at the chart's real size instead (``SIZE_MISSIONS``: a
harbour mission in a 17 km window at 5 m, and the longest across the whole cell at 5 m),
each ``--repeats`` times in a fresh process, the median of the wall time from opening the
chart to the verified path, of the JSON's ``metrics.total_ms`` and of the peak resident
memory (``ru_maxrss``, the imports included); with ``--baseline TREE`` (a clean worktree of
main) the same runs on that tree's code, interleaved, side by side. Targets: the harbour
<= 1.5 s, the whole cell <= 3 s, each <= 1 GB.

    PYTHONPATH=. python bench/bench_charts.py --seed 0
    PYTHONPATH=. python bench/bench_charts.py --seed 0 --only st-michaels poplar
    python bench/bench_charts.py --size --seed 0 --repeats 3 --baseline /work/wt-chartbase
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import os
import statistics
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TREE = Path(os.environ.get("BENCH_TREE", ROOT))  # whose planner a --size child runs
if str(TREE) not in sys.path:
    sys.path.insert(0, str(TREE))

CELL = ROOT / "mazes" / "charts" / "US4MD81M" / "US4MD81M.000"
LENGTH_TARGET = 1.05
READ_TARGET_S = 1.0


@dataclass(frozen=True)
class Mission:
    name: str
    what: str
    bbox: tuple[float, float, float, float] | None  # lon_min lat_min lon_max lat_max; None: all
    resolution: float
    start: tuple[float, float]  # lat, lon
    goal: tuple[float, float]
    draft: float | None = None  # None: the WAM-V's
    time_limit_s: float = 30.0


MISSIONS = [
    Mission("st-michaels", "harbour: the Miles River into St Michaels harbour",
            (-76.24, 38.77, -76.20, 38.80), 5.0, (38.7930, -76.2040), (38.7866, -76.2185)),
    Mission("poplar", "across the bay round Poplar Island",
            (-76.43, 38.73, -76.33, 38.80), 10.0, (38.765, -76.42), (38.765, -76.345)),
    Mission("flats-shallow", "WAM-V draft: across the 1.8 m flats west of Tilghman Island",
            (-76.42, 38.60, -76.28, 38.70), 10.0, (38.66, -76.41), (38.615, -76.31)),
    Mission("flats-deep", "the same for a 2 m draft: north of the flats (too shallow for it)",
            (-76.42, 38.60, -76.28, 38.70), 10.0, (38.66, -76.41), (38.615, -76.31), draft=2.0),
    Mission("long", "long: below the Bay Bridge, round Kent Point into Eastern Bay",
            (-76.45, 38.75, -76.20, 39.00), 20.0, (38.97, -76.42), (38.86, -76.27),
            time_limit_s=60.0),
]


# issue 30: the chart at its real size (5 m), the endpoints in navigable water
SIZE_MISSIONS = [
    Mission("harbour-17km", "harbour: into St Michaels from the water farthest from it in a "
            "17 km window (10 km by water)", (-76.32, 38.71, -76.124, 38.863), 5.0,
            (38.85503, -76.17841), (38.7866, -76.2185), time_limit_s=60.0),
    Mission("whole-cell", "the longest: the whole cell, from its south (38.401 N) up the bay "
            "to west of Poplar Island (47 km by water)", None, 5.0, (38.40076, -76.28828),
            (38.80, -76.40), time_limit_s=60.0),
]
HARBOUR_TARGET_S, WHOLE_TARGET_S, PEAK_TARGET_MB = 1.5, 3.0, 1024.0


def size_run(mission: Mission, seed: int, warm: bool = False) -> dict:
    """One of ``SIZE_MISSIONS`` in this process, on ``TREE``'s planner: the wall time from
    opening the chart to the verified path, the JSON's ``total_ms`` and the peak memory.
    ``warm``: a plan on paper-1 first, as a worker that has planned before (the engines'
    first calls, numba's cached kernels among them, are then paid)."""
    from planner.charts_mission import chart_vessel, load_chart, plan_on_chart
    from planner.core.metrics import path_length
    from planner.core.params import PlanParams

    if warm:
        from planner.pipeline import plan
        from planner.world.maze import load_maze_arg

        paper = load_maze_arg("paper-1")
        plan(paper, paper.start, paper.goal, PlanParams(seed=seed))
    t0 = time.perf_counter()
    row = {"mission": mission.name, "tree": str(TREE)}
    try:
        world = load_chart(CELL, bbox=mission.bbox, resolution=mission.resolution,
                           vessel=chart_vessel(draft=mission.draft))
        planned = plan_on_chart(world, mission.start, mission.goal,
                                params=PlanParams(seed=seed, time_limit_s=mission.time_limit_s))
    except Exception as exc:  # main refuses the window: that is its row
        row.update(status="refused", reason=str(exc).splitlines()[0], peak_mb=_peak_mb())
        return row
    wall = time.perf_counter() - t0
    result = planned.result
    row.update(status=result.status, reason=result.reason, wall_s=wall,
               total_ms=float(result.metrics.get("total_ms", float("nan"))),
               peak_mb=_peak_mb(), read_s=world.timings.get("read_s"),
               window=[world.window.width, world.window.height],
               rounds=planned.timings.get("corridor_rounds"),
               corridor=planned.timings.get("corridor_window"))
    if planned.ok:
        row.update(length_m=path_length(result.path),
                   vector_clearance_m=planned.check.min_clearance)
    return row


def _size_child(mission: str, seed: int, tree: Path, warm: bool) -> dict:
    """``size_run`` in a fresh interpreter on ``tree``'s code (its JSON row on stdout)."""
    env = {**os.environ, "BENCH_TREE": str(tree), "PYTHONPATH": str(tree)}
    out = subprocess.run([sys.executable, str(Path(__file__).resolve()), "--size-child",
                          mission, "--seed", str(seed), *(["--warm"] if warm else [])],
                         env=env, cwd=str(tree),
                         capture_output=True, text=True, check=False)
    lines = [ln for ln in out.stdout.splitlines() if ln.startswith("{")]
    if not lines:
        return {"mission": mission, "status": "error", "reason": out.stderr.strip()[-300:]}
    return json.loads(lines[-1])


def _median(rows: list[dict], key: str) -> float | None:
    values = [r[key] for r in rows if r.get(key) is not None]
    return statistics.median(values) if values else None


def size_main(args: argparse.Namespace) -> int:
    """``--size``: issue 30's chart missions, this tree against ``--baseline``, interleaved."""
    trees = [("branch", ROOT)] + ([("baseline", args.baseline)] if args.baseline else [])
    missions = [m for m in SIZE_MISSIONS if not args.only or m.name in args.only]
    print(f"bench_charts --size: {CELL.name} (NOT FOR NAVIGATION), seed {args.seed}, "
          f"{args.repeats} runs each{', warm workers' if args.warm else ''}, load "
          f"{os.getloadavg()[0]:.2f}")
    ok = True
    for m in missions:
        runs: dict[str, list[dict]] = {name: [] for name, _ in trees}
        for _ in range(args.repeats):
            for name, tree in trees:
                runs[name].append(_size_child(m.name, args.seed, Path(tree), args.warm))
        target = WHOLE_TARGET_S if m.bbox is None else HARBOUR_TARGET_S
        for name, _ in trees:
            rows = runs[name]
            done = [r for r in rows if r.get("status") == "success"]
            if not done:
                print(f"{m.name:13s} {name:8s} {rows[0].get('status')}: {rows[0].get('reason')} "
                      f"(peak {rows[0].get('peak_mb', float('nan')):.0f} MB)")
                ok &= name != "branch"
                continue
            r, wall, peak = done[0], _median(done, "wall_s"), _median(done, "peak_mb")
            each = ", ".join(f"{x['wall_s']:.2f}" for x in done)
            met = wall <= target and peak <= PEAK_TARGET_MB
            ok &= met or name != "branch"
            print(f"{m.name:13s} {name:8s} window {r['window'][0]} x {r['window'][1]} @ "
                  f"{m.resolution:g} m, corridor window {r.get('corridor')}, rounds "
                  f"{r.get('rounds')} | wall {wall:.2f} s (runs {each}), total_ms "
                  f"{_median(done, 'total_ms'):.0f}, read {_median(done, 'read_s'):.2f} s | "
                  f"peak {peak:.0f} MB | route {r['length_m'] / 1e3:.2f} km, vector clearance "
                  f"{r['vector_clearance_m']:.1f} m | target <= {target:g} s, "
                  f"<= {PEAK_TARGET_MB:.0f} MB: {'met' if met else 'NOT met'}")
    print(f"load after: {os.getloadavg()[0]:.2f}")
    return 0 if ok else 1


def _peak_mb() -> float:
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def run_mission(mission: Mission, seed: int) -> dict:
    """One mission, in this process: every figure of its row."""
    import numpy as np

    from planner.charts_mission import chart_vessel, load_chart, plan_on_chart
    from planner.core.metrics import path_length
    from planner.core.params import PlanParams
    from planner.world.geodesic import GeodesicError, geodesic_length

    vessel = chart_vessel(draft=mission.draft)
    t0 = time.perf_counter()
    world = load_chart(CELL, bbox=mission.bbox, resolution=mission.resolution, vessel=vessel)
    load_s = time.perf_counter() - t0
    params = PlanParams(seed=seed, time_limit_s=mission.time_limit_s)
    row = {"mission": mission.name, "what": mission.what, "cells": int(world.maze.blocked.size),
           "shape": list(world.maze.shape), "resolution": mission.resolution,
           "draft": vessel.draft, "radius": world.radius,
           "read_s": world.timings["read_s"],
           "rasterise_s": world.timings["hazards_s"] + world.timings["rasterise_s"],
           "load_s": load_s, "hazards": len(world.hazards)}
    planned = plan_on_chart(world, mission.start, mission.goal, params=params)
    row.update(status=planned.result.status, reason=planned.result.reason,
               plan_s=planned.timings["plan_s"], verify_s=planned.timings.get("verify_s"),
               peak_mb=_peak_mb())
    if planned.result.ok:
        path = planned.result.path
        row["length_m"] = path_length(path)
        row["vector_clearance_m"] = planned.check.min_clearance
        row["verified_clear"] = planned.check.clear
        row["nearest_hazard"] = planned.check.hazard_class
        t1 = time.perf_counter()
        try:
            row["optimum_m"] = geodesic_length(world.maze, path[0], path[-1], world.radius,
                                               refine=3)
        except GeodesicError as exc:
            row["optimum_m"] = None
            row["optimum_error"] = str(exc)
        row["optimum_s"] = time.perf_counter() - t1
        if row["optimum_m"]:
            row["ratio"] = row["length_m"] / row["optimum_m"]
        row["path_points"] = int(len(path))
        row["path"] = np.round(path, 3).tolist()
        row["start_end_geo"] = np.round(planned.path_geo[[0, -1]], 6).tolist()
    else:
        row["verified_clear"] = False
    return row


def _child(conn, mission: Mission, seed: int) -> None:
    try:
        conn.send(run_mission(mission, seed))
    except Exception as exc:  # report, do not hang the parent
        conn.send({"mission": mission.name, "status": "error", "reason": repr(exc),
                   "verified_clear": False})
    conn.close()


def _read_child(conn, repeats: int) -> None:
    t0 = time.perf_counter()
    from planner.world.charts.s57 import read_s57

    import_s = time.perf_counter() - t0
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        cell = read_s57(CELL, cache=False)
        times.append(time.perf_counter() - t)
    conn.send({"import_s": import_s, "first_s": times[0],
               "median_s": statistics.median(times[1:]) if len(times) > 1 else times[0],
               "records": len(cell.records), "update": cell.update})
    conn.close()


def in_process(target, *args):
    ctx = mp.get_context("spawn")
    parent, child = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=target, args=(child, *args))
    proc.start()
    child.close()
    out = parent.recv()
    proc.join()
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--only", nargs="*", help="mission names (default all)")
    ap.add_argument("--read-repeats", type=int, default=6)
    ap.add_argument("--json", type=Path, help="write the rows here")
    ap.add_argument("--size", action="store_true", help="issue 30's missions at 5 m")
    ap.add_argument("--repeats", type=int, default=3, help="--size: runs per mission and tree")
    ap.add_argument("--baseline", type=Path, help="--size: a clean worktree of main")
    ap.add_argument("--warm", action="store_true", help="--size: a plan on paper-1 first")
    ap.add_argument("--size-child", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.size_child:
        mission = next(m for m in SIZE_MISSIONS if m.name == args.size_child)
        print(json.dumps(size_run(mission, args.seed, args.warm)))
        return 0
    if args.size:
        return size_main(args)
    missions = [m for m in MISSIONS if not args.only or m.name in args.only]
    print(f"bench_charts: {CELL.name} (NOT FOR NAVIGATION), seed {args.seed}")
    rows = []
    for m in missions:
        row = in_process(_child, m, args.seed)
        rows.append(row)
        print(_line(row), flush=True)
    by_name = {r["mission"]: r for r in rows}
    a, b = by_name.get("flats-shallow"), by_name.get("flats-deep")
    if a and b and a.get("path") and b.get("path"):
        import shapely

        apart = shapely.hausdorff_distance(shapely.LineString(a["path"]),
                                           shapely.LineString(b["path"]))
        print(f"flats: the two drafts' routes are {apart:.0f} m apart (Hausdorff)")
    read = in_process(_read_child, args.read_repeats)
    print(f"read {CELL.name}: import {read['import_s']:.2f} s, first read "
          f"{read['first_s']:.2f} s, then median {read['median_s']:.2f} s "
          f"({read['records']} records, update {read['update']})")
    clear = all(r.get("verified_clear") for r in rows)
    ratios = [r.get("ratio") for r in rows]
    short = all(x is not None and x <= LENGTH_TARGET for x in ratios)
    fast = read["first_s"] <= READ_TARGET_S and read["median_s"] <= READ_TARGET_S
    print(f"targets: verified clear {'PASS' if clear else 'FAIL'}; length <= "
          f"{LENGTH_TARGET} x optimum {'PASS' if short else 'FAIL'} (worst "
          f"{max((x for x in ratios if x), default=float('nan')):.3f}); read <= "
          f"{READ_TARGET_S:g} s {'PASS' if fast else 'FAIL'}")
    if args.json:
        args.json.write_text(json.dumps({"seed": args.seed, "missions": rows, "read": read},
                                        indent=1) + "\n")
    return 0 if clear and short and fast else 1


def _line(r: dict) -> str:
    if r.get("status") != "success":
        return f"{r['mission']:14s} {r.get('status')}: {r.get('reason')}"
    h, w = r["shape"]
    return (f"{r['mission']:14s} {w}x{h} @ {r['resolution']:g} m, draft {r['draft']:g} m | "
            f"read {r['read_s']:.2f} s, rasterise {r['rasterise_s']:.2f} s, plan "
            f"{r['plan_s']:.2f} s, verify {r['verify_s']:.3f} s | peak {r['peak_mb']:.0f} MB | "
            f"length {r['length_m']:.0f} m / optimum {r['optimum_m']:.0f} m = "
            f"{r.get('ratio', float('nan')):.3f} | vector clearance "
            f"{r['vector_clearance_m']:.1f} m >= radius {r['radius']:.2f} m: "
            f"{'clear' if r['verified_clear'] else 'NOT CLEAR'}")


if __name__ == "__main__":
    raise SystemExit(main())
