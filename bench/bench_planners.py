"""Reproduce the paper's Tables 2-5 and compare initialisations and baselines, side by side.

For each problem and seed, every planner runs on the same maze in the same process, the
planners interleaved seed by seed:

- ``rrt-gpmp2 (geodesic)``: the default (grid-geodesic initialisation, final smoothing);
- ``rrt-gpmp2 (no curvature)``: the default without its curvature factors;
- ``rrt-gpmp2 (no detours)``: the default without its detour rounds;
- ``rrt-gpmp2 (no final pass)``: the default without its final pass;
- ``rrt-gpmp2 (no margin round)``: the default with its automatic safety margin given
  explicitly, which turns the margin round off;
- ``rrt-gpmp2 (paper)``: the paper's exact method (straight-line initialisation, no
  smoothing), and ``rrt-gpmp2 (paper+smooth)`` with the final GPMP2 smoothing pass;
- ``rrt global``: OMPL RRT start -> goal, the paper's baseline (raw path);
- ``rrtconnect+simplify``: OMPL RRTConnect with OMPL's path simplifier.

Every reported path was verified by the planner's independent fine-resolution check and is
re-verified here. Lengths are also given as a ratio to the reference optimum: the shorter
of the fast-marching geodesic length for the robot's radius on a refined grid (``--optimum-
refine``, default 5x; it overestimates a little, as its mask is conservative by part of a
sub-cell and its marching by a fraction of a percent) and the shortest verified path of any
planner in the run. The "reference optimum" table says which it was.

    python bench/bench_planners.py --seeds 50                 # paper-1, paper-2
    python bench/bench_planners.py --movingai --seeds 5       # + Moving AI maps
    python bench/bench_planners.py --bundled --no-paper       # the other bundled mazes
    python bench/bench_planners.py --write docs/benchmarks.md
    python bench/bench_planners.py --seeds 5 --ompl-log out/paper.log   # Planner Arena
    python bench/bench_planners.py --no-paper --movingai --benchmr out/movingai.json
    python bench/bench_planners.py --executor ray --workers 2          # or --ray-address

Results others can read: ``--ompl-log`` writes OMPL's benchmark log (one experiment per
problem), which ``ompl_benchmark_statistics`` (the ``ompl`` wheel's own reader) loads into the
SQLite database Planner Arena opens; ``--benchmr`` writes Bench-MR's JSON results (one run per
problem and seed, paths in Bench-MR's grid frame). Each plan is a task of plain data (maze id,
planner, params, seed) run by ``--executor``: ``serial`` here, or ``ray`` (``executors.py``).
"""

from __future__ import annotations

import argparse
import gc
import json
import statistics
import sys
import time
from dataclasses import dataclass, replace
from functools import lru_cache
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from planner.core.params import PlanParams
from planner.pipeline import (  # noqa: E402
    path_metrics,
    plan,
    safety_margin,
    sharp_turn_limit,
)
from planner.world.collision import ClearanceChecker
from planner.world.geodesic import geodesic_length, grid_path, pull_taut
from planner.world.maze import Maze, bundled_maze_names, bundled_maze_path, load_maze

MOVINGAI = ROOT.parent / "shared" / "benchmarks" / "movingai"


@dataclass(frozen=True)
class Problem:
    """One start-goal problem. ``maze_id`` names the maze so another process can load it
    (``maze_from_id``); ``scenario`` is the Moving AI ``.scen`` line it came from, if any."""

    name: str
    maze: Maze
    start: tuple[float, float]
    goal: tuple[float, float]
    radius: float
    step: float
    maze_id: str = ""
    scenario: tuple | None = None  # (bucket, map, width, height, sx, sy, gx, gy, optimal)


@lru_cache(maxsize=16)
def maze_from_id(maze_id: str) -> Maze:
    """``bundled:NAME``, ``file:PATH`` or ``generate:{json kwargs of planner.world.generate}``."""
    kind, _, rest = maze_id.partition(":")
    if kind == "bundled":
        return load_maze(bundled_maze_path(rest))
    if kind == "file":
        return load_maze(rest)
    if kind == "generate":
        from planner.world.generate import generate

        kwargs = json.loads(rest)
        return generate(kwargs.pop("kind"), **kwargs)
    raise ValueError(f"unknown maze id {maze_id!r}")


@lru_cache(maxsize=16)
def _checker(maze_id: str, radius: float) -> ClearanceChecker:
    return ClearanceChecker(maze_from_id(maze_id), radius)


_WARMED: set = set()


def task_params(task: dict) -> PlanParams:
    """The planner ``task["label"]`` with the task's radius, RRT step and seed."""
    maze = maze_from_id(task["maze"])
    params = planners(task["time_limit"], task.get("margin"))[task["label"]]
    params = replace(params, robot_radius=task["radius"], seed=task["seed"],
                     rrt=replace(params.rrt, step=task["step"]))
    return with_margin(task["label"], params, maze)


def run_task(task: dict) -> dict:
    """One timed plan from plain data: ``{"maze", "start", "goal", "radius", "step",
    "label", "seed", "time_limit", "margin"?}`` -> ``{"ok", "wall_ms", "metrics", "path"}``.

    The first task of a (maze, planner) in a process warms the per-maze caches with a short
    untimed run, as every process has its own; ``ok`` is re-verified by the checker here."""
    maze = maze_from_id(task["maze"])
    params = task_params(task)
    key = (task["maze"], task["label"], task["radius"])
    if key not in _WARMED:
        plan(maze, task["start"], task["goal"],
             replace(params, seed=10_000, time_limit_s=min(params.time_limit_s, 1.0)))
        _WARMED.add(key)
    gc.collect()  # the previous planner's garbage is not this one's to collect
    t = time.perf_counter()
    res = plan(maze, task["start"], task["goal"], params)
    wall = (time.perf_counter() - t) * 1e3
    ok = res.ok and _checker(task["maze"], task["radius"]).path_free(res.path)
    out = res.to_dict(include_trace=False)
    return {"ok": bool(ok), "wall_ms": wall, "metrics": out["metrics"], "path": out["path"]}


def tasks_for(prob: Problem, labels: list[str], seeds: int, time_limit: float,
              margin: float | None) -> list[dict]:
    """The problem's tasks, planners interleaved seed by seed."""
    return [{"maze": prob.maze_id, "start": list(prob.start), "goal": list(prob.goal),
             "radius": prob.radius, "step": prob.step, "label": label, "seed": seed,
             "time_limit": time_limit, "margin": margin, "problem": prob.name}
            for seed in range(seeds) for label in labels]


NO_MARGIN_ROUND = "rrt-gpmp2 (no margin round)"


def with_margin(label: str, params: PlanParams, maze: Maze) -> PlanParams:
    """``params``, for ``NO_MARGIN_ROUND`` with the automatic safety margin made explicit
    (the margin round runs only for an automatic one)."""
    if label != NO_MARGIN_ROUND or params.safety_margin is not None:
        return params
    return replace(params, safety_margin=safety_margin(params, maze.resolution))


def planners(time_limit: float, margin: float | None = None) -> dict[str, PlanParams]:
    base = PlanParams(time_limit_s=time_limit, trace=False, safety_margin=margin)
    return {
        "rrt-gpmp2 (geodesic)": base,
        "rrt-gpmp2 (no curvature)": replace(base, turning_radius=0.0),
        "rrt-gpmp2 (no detours)": replace(base, detour_rounds=0),
        "rrt-gpmp2 (no final pass)": replace(base, final_pass=False),
        NO_MARGIN_ROUND: base,  # its margin is set per problem (``with_margin``)
        "rrt-gpmp2 (paper)": replace(base, init="straight", smooth=False),
        "rrt-gpmp2 (paper+smooth)": replace(base, init="straight", smooth=True),
        "rrt global": replace(base, planner="rrt"),
        "rrtconnect+simplify": replace(base, planner="rrtconnect"),  # simplified (its spec)
    }


PAPER = ("paper-1", "paper-2")


def bundled_problem(name: str) -> Problem:
    """A bundled maze with its own start, goal and robot radius. The RRT step is the
    paper's 10 m, or a twentieth of the maze's longer side where that is less (OMPL's own
    default range is a fifth of the space's extent)."""
    maze = load_maze(bundled_maze_path(name))
    step = 10.0 if name in PAPER else min(10.0, max(maze.extent) / 20)
    return Problem(name, maze, maze.start, maze.goal, maze.robot_radius, step,
                   maze_id=f"bundled:{name}")


def paper_problems() -> list[Problem]:
    return [bundled_problem(name) for name in PAPER]


def bundled_problems() -> list[Problem]:
    """Every other bundled maze (``mazes/``), as the app opens it."""
    return [bundled_problem(name) for name in bundled_maze_names() if name not in PAPER]


def movingai_problems(per_map: int, seed: int, root: Path = MOVINGAI) -> list[Problem]:
    """Long problems (top buckets) from each Moving AI map (``root/*.map`` with its
    ``.map.scen``), radius 0.4 cells."""
    rng = np.random.default_rng(seed)
    out = []
    for path in sorted(Path(root).glob("*.map")):
        maze = load_maze(path)
        scen = path.with_suffix(".map.scen")
        rows = [ln.split("\t") for ln in scen.read_text().splitlines()[1:] if ln.strip()]
        top = max(int(r[0]) for r in rows)
        long_rows = [r for r in rows if int(r[0]) >= top - 5]
        for k in rng.choice(len(long_rows), size=min(per_map, len(long_rows)), replace=False):
            r = long_rows[int(k)]
            sx, sy, gx, gy = (int(v) for v in r[4:8])
            h = maze.height
            start = (sx + 0.5, h - sy - 0.5)
            goal = (gx + 0.5, h - gy - 0.5)
            scenario = (int(r[0]), r[1], int(r[2]), int(r[3]), sx, sy, gx, gy, float(r[8]))
            out.append(Problem(f"{path.stem}#{int(k)}", maze, start, goal, 0.4, 10.0,
                               maze_id=f"file:{path}", scenario=scenario))
    return out


def run(problems: list[Problem], seeds: int, time_limit: float,
        only: list[str] | None = None, refine: int = 5,
        margin: float | None = None, executor=None,
        records: list | None = None) -> tuple[dict, dict]:
    """Every planner on every problem and seed, as tasks of ``executor`` (default: serial,
    planners interleaved seed by seed, so a slower spell of the machine weighs on all of them
    alike). Also returns, per problem, the reference optimum's candidates (``optimum_row``).
    ``records``, if given, receives one dict per plan (task, result and the problem's
    optimum), for ``--ompl-log`` and ``--benchmr``."""
    from executors import SerialExecutor

    executor = executor or SerialExecutor()
    table: dict = {}
    optima: dict = {}
    for prob in problems:
        fmm = geodesic_length(prob.maze, np.array(prob.start), np.array(prob.goal),
                              prob.radius, refine=refine)
        checker = ClearanceChecker(prob.maze, prob.radius)
        reference = reference_row(prob, checker)
        labels = [label for label in planners(time_limit, margin) if not only or label in only]
        rows: dict[str, list] = {label: [] for label in labels}
        tasks = tasks_for(prob, labels, seeds, time_limit, margin)
        results = executor.map(run_task, tasks)
        for task, out in zip(tasks, results):  # JSON's None back to the tables' NaN
            metrics = {k: float("nan") if v is None else v for k, v in out["metrics"].items()}
            rows[task["label"]].append((out["ok"], out["wall_ms"], metrics))
        found = [(m["path_length_m"], label) for label, rs in rows.items()
                 for ok, _, m in rs if ok]
        if reference[0]:
            found.append((reference[2]["path_length_m"], REFERENCE))
        best, by = min(found, default=(float("inf"), "-"))
        optimum = min(fmm, best)
        optima[prob.name] = (fmm, best, by, optimum)
        if records is not None:
            records += [{"problem": prob, "task": task, "optimum": optimum, **out}
                        for task, out in zip(tasks, results)]
        table[(prob.name, REFERENCE)] = ([reference], optimum)
        print(summary_line(prob.name, REFERENCE, [reference], optimum), flush=True)
        for label in labels:
            table[(prob.name, label)] = (rows[label], optimum)
            print(summary_line(prob.name, label, rows[label], optimum), flush=True)
    return table, optima


def optimum_table(optima: dict, refine: int) -> str:
    """Where each problem's reference optimum came from."""
    out = [f"| problem | fast marching ({refine}x grid) m | shortest verified path m (by) | "
           "optimum used m |\n", "|---|---|---|---|\n"]
    for name, (fmm, best, by, used) in optima.items():
        out.append(f"| {name} | {fmm:.1f} | {best:.1f} ({by}) | {used:.1f} |\n")
    return "".join(out)


REFERENCE = "taut shortest (geometry)"


def reference_row(prob: Problem, checker: ClearanceChecker) -> tuple[bool, float, dict]:
    """The shortest grid path for the radius pulled taut: a polyline that hugs every corner.

    Not a planner (no smoothing, not timed): the floor on the total turning per metre of any
    path near the optimum length, since each of its corners must be turned anyway.
    """
    raw = grid_path(prob.maze, np.array(prob.start), np.array(prob.goal), prob.radius,
                    max_cells=10**8)
    taut = pull_taut(raw, checker)
    limit = sharp_turn_limit(PlanParams(robot_radius=prob.radius))
    return (checker.path_free(taut), 0.0, path_metrics(taut, checker, limit))


def med(values: list[float]) -> float:
    return statistics.median(values) if values else float("nan")


def summarise(rows, optimum) -> dict:
    good = [m for ok, _, m in rows if ok]
    return {
        "success": sum(ok for ok, _, _ in rows) / len(rows),
        "gpmp2_ms": med([m.get("gpmp2_ms", 0.0) for m in good]),
        "rrt_ms": med([m.get("rrt_ms", 0.0) for m in good]),
        "smoothing_ms": med([m.get("smoothing_ms", 0.0) for m in good]),
        "paper_total_ms": med([m.get("paper_total_ms", 0.0) for m in good]),
        "total_ms": med([w for ok, w, _ in rows if ok]),
        "length": med([m["path_length_m"] for m in good]),
        "ratio": med([m["path_length_m"] for m in good]) / optimum,
        "smooth": med([m["smoothness_deg_per_m"] for m in good]),
        "curv95": med([m["curvature_p95_deg_per_m"] for m in good]),
        "curvmax": med([m["curvature_max_deg_per_m"] for m in good]),
        "curvopen": med([m["curvature_max_open_deg_per_m"] for m in good]),
        "parts": med([m.get("replanned_parts", 0) for m in good]),
        "sharp": med([m.get("sharp_turns", float("nan")) for m in good]),
    }


def summary_line(name, label, rows, optimum) -> str:
    s = summarise(rows, optimum)
    return (f"{name:18s} {label:27s} ok {s['success']:.0%} total {s['total_ms']:8.1f} ms "
            f"gpmp2 {s['gpmp2_ms']:6.1f} rrt {s['rrt_ms']:8.1f} len {s['length']:7.1f} "
            f"({s['ratio']:.3f}x opt) smooth {s['smooth']:.2f} curvmax {s['curvmax']:.1f}")


HEADER = ("| problem | planner | success | GPMP2 ms | RRT ms | smoothing ms | total ms | "
          "length m | / optimum | smoothness deg/m | curvature p95 / max deg/m | "
          "curvature max with a cell of room deg/m | sharp turns | parts |\n"
          "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n")


def markdown(table: dict) -> str:
    lines = [HEADER]
    for (name, label), (rows, optimum) in table.items():
        s = summarise(rows, optimum)
        lines.append(
            f"| {name} | {label} | {s['success']:.0%} | {s['gpmp2_ms']:.1f} | {s['rrt_ms']:.1f} "
            f"| {s['smoothing_ms']:.1f} | {s['total_ms']:.1f} | {s['length']:.1f} | "
            f"{s['ratio']:.3f} | {s['smooth']:.2f} | {s['curv95']:.1f} / {s['curvmax']:.1f} | "
            f"{s['curvopen']:.1f} | {s['sharp']:.0f} | {s['parts']:.0f} |\n"
        )
    return "".join(lines)


def ratios(table: dict) -> str:
    """The paper's two ratios, and the issue's targets, per problem."""
    out = ["| problem | comparison | time ratio | length ratio | smoothness ratio (RRT / it) "
           "| smoothness floor (RRT / taut shortest) |\n",
           "|---|---|---|---|---|---|\n"]
    names = sorted({name for name, _ in table})
    for name in names:
        rrt = table.get((name, "rrt global"))
        if not rrt:
            continue
        r = summarise(*rrt)
        floor = summarise(*table[(name, REFERENCE)])["smooth"] if (name, REFERENCE) in table \
            else float("nan")
        for label in ("rrt-gpmp2 (paper)", "rrt-gpmp2 (paper+smooth)",
                      "rrt-gpmp2 (no curvature)", "rrt-gpmp2 (no detours)",
                      "rrt-gpmp2 (no final pass)", "rrt-gpmp2 (geodesic)"):
            if (name, label) not in table:
                continue
            s = summarise(*table[(name, label)])
            out.append(f"| {name} | {label} vs rrt global | {s['total_ms'] / r['total_ms']:.2%} "
                       f"| {s['length'] / r['length']:.2%} | {r['smooth'] / s['smooth']:.1f}x "
                       f"| {r['smooth'] / floor:.1f}x |\n")
    return "".join(out)


def _max(values: list[float]) -> float:
    return max(values) if values else float("nan")


def overall(table: dict) -> str:
    """Per planner over all problems: solved, median wall time counting failures (they run to
    the time limit), median length / optimum and worst curvature of the solved."""
    labels = [label for label in planners(1.0) if any(k[1] == label for k in table)]
    out = ["| planner | solved | median ms (failures at their time) | length / optimum, median "
           "(worst) | curvature max deg/m, median (worst) | curvature max with a cell of room "
           "deg/m, median (worst) | solved without a sharp turn |\n",
           "|---|---|---|---|---|---|---|\n"]
    for label in labels:
        runs = [(rows, opt) for (name, lab), (rows, opt) in table.items() if lab == label]
        walls = [w for rows, _ in runs for _, w, _ in rows]
        ratios = [m["path_length_m"] / opt for rows, opt in runs for ok, _, m in rows if ok]
        curv = [m["curvature_max_deg_per_m"] for rows, _ in runs for ok, _, m in rows if ok]
        roomy = [m["curvature_max_open_deg_per_m"] for rows, _ in runs for ok, _, m in rows if ok]
        solved = sum(ok for rows, _ in runs for ok, _, _ in rows)
        clean = sum(m.get("sharp_turns", 1) == 0 for rows, _ in runs for ok, _, m in rows if ok)
        out.append(f"| {label} | {solved} / {len(walls)} | {med(walls):.0f} | "
                   f"{med(ratios):.3f} ({_max(ratios):.3f}) | "
                   f"{med(curv):.1f} ({_max(curv):.1f}) | "
                   f"{med(roomy):.1f} ({_max(roomy):.1f}) | {clean} / {len(walls)} |\n")
    return "".join(out)


def write_ompl_logs(target: Path, records: list, time_limit: float,
                    extra: dict | None = None) -> list[Path]:
    """One OMPL log per problem: ``target`` itself for one, ``<stem>-<problem>.log`` for
    several (an OMPL log holds one experiment)."""
    import re

    from result_formats import ompl_log

    names = list(dict.fromkeys(r["problem"].name for r in records))
    target.parent.mkdir(parents=True, exist_ok=True)
    written = []
    for name in names:
        recs = [r for r in records if r["problem"].name == name]
        path = target if len(names) == 1 else target.with_name(
            f"{target.stem}-{re.sub(r'[^A-Za-z0-9_.-]+', '_', name)}{target.suffix or '.log'}")
        path.write_text(ompl_log(recs, time_limit=time_limit,
                                 extra=(extra or {}).get(name)))
        written.append(path)
    return written


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, default=50, help="seeds per planner and problem")
    ap.add_argument("--time-limit", type=float, default=20.0, help="seconds per plan")
    ap.add_argument("--movingai", action="store_true", help="also run the Moving AI maps")
    ap.add_argument("--per-map", type=int, default=2, help="Moving AI problems per map")
    ap.add_argument("--no-paper", action="store_true", help="skip paper-1 / paper-2")
    ap.add_argument("--bundled", action="store_true",
                    help="also run every other bundled maze (mazes/) with its own start, goal "
                         "and robot radius")
    ap.add_argument("--seed", type=int, default=0, help="seed for choosing Moving AI problems")
    ap.add_argument("--write", type=Path, help="write the markdown tables to this file")
    ap.add_argument("--planners", nargs="+", metavar="LABEL", choices=list(planners(1.0)),
                    help="run only these planners (default: all, side by side)")
    ap.add_argument("--safety-margin", type=float, default=None, metavar="M",
                    help="GPMP2's safety distance beyond the robot radius, m (default: the "
                    "planner's own, max(radius / 2, min(resolution, 1.25 radius)))")
    ap.add_argument("--optimum-refine", type=int, default=5, metavar="K",
                    help="odd grid refinement of the fast-marching reference optimum")
    ap.add_argument("--ompl-log", type=Path, metavar="FILE",
                    help="write OMPL's benchmark log (Planner Arena: ompl_benchmark_statistics "
                    "FILE -d benchmark.db); with several problems, one FILE-<problem>.log each")
    ap.add_argument("--benchmr", type=Path, metavar="FILE",
                    help="write Bench-MR's JSON results (one run per problem and seed)")
    ap.add_argument("--executor", choices=("serial", "ray"), default="serial",
                    help="run the plans here one by one (default) or as Ray tasks")
    ap.add_argument("--workers", type=int, default=None,
                    help="Ray CPUs on this machine (default: all cores)")
    ap.add_argument("--ray-address", default=None, metavar="ADDR",
                    help="join this Ray cluster (e.g. auto or ray://head:10001) instead of "
                    "starting Ray here")
    args = ap.parse_args()
    problems = [] if args.no_paper else paper_problems()
    if args.bundled:
        problems += bundled_problems()
    if args.movingai:
        problems += movingai_problems(args.per_map, args.seed)
    if args.optimum_refine < 1 or args.optimum_refine % 2 == 0:
        ap.error("--optimum-refine must be odd and >= 1 (a sub-cell centre on every cell's)")
    from executors import make_executor

    try:
        executor = make_executor(args.executor, workers=args.workers, address=args.ray_address)
    except ValueError as exc:
        ap.error(str(exc))
    records: list = []
    try:
        table, optima = run(problems, args.seeds, args.time_limit, args.planners,
                            args.optimum_refine, args.safety_margin, executor, records)
    finally:
        executor.close()
    if args.ompl_log:
        for path in write_ompl_logs(args.ompl_log, records, args.time_limit):
            print(f"OMPL benchmark log written to {path}")
    if args.benchmr:
        from result_formats import benchmr_json

        args.benchmr.parent.mkdir(parents=True, exist_ok=True)
        args.benchmr.write_text(json.dumps(benchmr_json(records, time_limit=args.time_limit),
                                           allow_nan=False) + "\n")
        print(f"Bench-MR results written to {args.benchmr}")
    text = (markdown(table) + "\n" + ratios(table) + "\n" + overall(table) + "\n"
            + "Reference optimum:\n\n" + optimum_table(optima, args.optimum_refine))
    print("\n" + text)
    if args.write:
        args.write.parent.mkdir(parents=True, exist_ok=True)
        args.write.write_text(
            f"<!-- generated by: python bench/bench_planners.py {' '.join(sys.argv[1:])}"
            " (2-core machine) -->\n\n" + text
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
