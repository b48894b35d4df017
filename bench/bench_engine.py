"""The engine's speed on new and known mazes, side by side with OMPL's RRT and RRTConnect.

Per map family, a few long problems on 512 x 512 maps (radius 0.4 cells for the Moving AI
families, 1 m for the generated open and organic ones), every figure measured in one run:

- ``cold``: a new maze, nothing cached (no World, no checker tables): the CLI's case;
- ``warm``: the same problem again, the World built: the server's and the scene's case;
- ``moved``: the start moved a few cells, the same World and goal field;
- ``painted``: a 10 x 10-cell wall painted across the path (``World.update``) and the plan
  on the updated World, the two timed together;
- ``rrt`` / ``rrtconnect``: OMPL RRT (the paper's baseline, raw path) and RRTConnect with
  OMPL's simplifier, on the warm World's checker (their own setup is not counted);
  ``rrt cold``: RRT on a new maze, its World (the checker it validates motions with) built
  first, as the CLI runs it.

Medians over the problems of a family, and the ratios to RRT's median; every path is
re-verified by the independent checker. Reproducible with ``--seed``.

    python bench/bench_engine.py                    # every family, 3 problems each
    python bench/bench_engine.py --families islands maze512 --problems 5
    python bench/bench_engine.py --families organic --size 2000 --problems 1   # scaling
"""

from __future__ import annotations

import argparse
import gc
import resource
import statistics
import sys
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from map_families import FAMILIES, far_endpoints  # noqa: E402

from planner.core.params import PlanParams
from planner.pipeline import plan  # noqa: E402
from planner.world import collision, sdf, world
from planner.world.collision import ClearanceChecker
from planner.world.maze import Maze, load_maze

MOVINGAI = ROOT.parent / "shared" / "benchmarks" / "movingai"
MOVINGAI_FAMILIES = {"maze512": "maze512-*.map", "room": "*room_000.map",
                     "random512": "random512-*.map"}


@dataclass(frozen=True)
class Problem:
    family: str
    name: str
    maze: Maze
    start: tuple[float, float]
    goal: tuple[float, float]
    radius: float


def movingai(family: str, count: int, rng: np.random.Generator) -> list[Problem]:
    out = []
    paths = sorted(MOVINGAI.glob(MOVINGAI_FAMILIES[family]))
    for k in range(count):
        path = paths[k % len(paths)]
        maze = load_maze(path)
        rows = [ln.split("\t") for ln in path.with_suffix(".map.scen").read_text()
                .splitlines()[1:] if ln.strip()]
        top = max(int(r[0]) for r in rows)
        r = rows[int(rng.choice([i for i, r in enumerate(rows) if int(r[0]) >= top - 5]))]
        sx, sy, gx, gy = (int(v) for v in r[4:8])
        h = maze.height
        out.append(Problem(family, f"{path.stem}", maze, (sx + 0.5, h - sy - 0.5),
                           (gx + 0.5, h - gy - 0.5), 0.4))
    return out


def generated(family: str, count: int, rng: np.random.Generator, size: int) -> list[Problem]:
    out = []
    for k in range(count):
        grid = FAMILIES[family](size, rng)
        start, goal = far_endpoints(grid, 1.0, rng)
        out.append(Problem(family, f"{family}-{k}", Maze(blocked=grid, name=f"{family}-{k}"),
                           start, goal, 1.0))
    return out


def forget_everything() -> None:
    """A new maze: no World, no checker tables, no SDF cached."""
    world._CACHE.clear()
    collision._tables.cache_clear()
    sdf._cached_sdf.cache_clear()
    gc.collect()


def timed(fn):
    t = time.perf_counter()
    out = fn()
    return out, (time.perf_counter() - t) * 1e3


def moved_start(prob: Problem, w: world.World) -> tuple[float, float]:
    """A start a few cells from the first, still free for the robot."""
    x, y = prob.start
    for dx, dy in ((3, 0), (0, 3), (-3, 0), (0, -3), (2, 2), (-2, -2)):
        p = np.array([[x + dx, y + dy]])
        if w.maze.contains(p).all() and w.verifier.clearance(p)[0] >= prob.radius + 0.1:
            return (x + dx, y + dy)
    return prob.start


def painted(prob: Problem, path: np.ndarray, w: world.World) -> world.World:
    """The World with a 10 x 10-cell wall painted on the path's middle (clear of the
    start and goal)."""
    mid = path[len(path) // 2]
    ix, iy = int(mid[0] // w.res), int(mid[1] // w.res)
    return w.update(ix - 5, iy - 5, ix + 5, iy + 5, True)


def run_problem(prob: Problem, seed: int, time_limit: float) -> dict:
    base = PlanParams(robot_radius=prob.radius, seed=seed, time_limit_s=time_limit,
                      trace=False)
    verify = ClearanceChecker(prob.maze, prob.radius)
    out: dict = {}
    forget_everything()
    cold, out["cold"] = timed(lambda: plan(prob.maze, prob.start, prob.goal, base))
    out["cold_ok"] = cold.ok and verify.path_free(cold.path)
    out["length"] = cold.metrics.get("path_length_m", float("nan"))
    out["lm_runs"] = cold.metrics.get("lm_runs", 0)
    warm, out["warm"] = timed(lambda: plan(prob.maze, prob.start, prob.goal, base))
    out["warm_ok"] = warm.ok and verify.path_free(warm.path)
    w, _ = world.world_for(prob.maze, prob.radius)
    start2 = moved_start(prob, w)
    moved, out["moved"] = timed(lambda: plan(prob.maze, start2, prob.goal, base, world=w))
    out["moved_ok"] = moved.ok and verify.path_free(moved.path)
    if cold.ok:
        def paint_and_plan():
            w2 = painted(prob, cold.path, w)
            return w2, plan(w2.maze, prob.start, prob.goal, base, world=w2)
        (w2, res), out["painted"] = timed(paint_and_plan)
        out["painted_ok"] = (not res.ok) or ClearanceChecker(w2.maze, prob.radius).path_free(
            res.path)
    forget_everything()  # RRT on a new maze too: it builds the World its checks use
    res, out["rrt_cold"] = timed(lambda: plan(prob.maze, prob.start, prob.goal,
                                              replace(base, planner="rrt")))
    w, _ = world.world_for(prob.maze, prob.radius)
    for label, params in (("rrt", replace(base, planner="rrt")),
                          ("rrtconnect", replace(base, planner="rrtconnect"))):
        res, out[label] = timed(lambda params=params: plan(prob.maze, prob.start, prob.goal,
                                                           params, world=w))
        out[f"{label}_ok"] = res.ok and verify.path_free(res.path)
        out[f"{label}_length"] = res.metrics.get("path_length_m", float("nan"))
    return out


def med(rows: list[dict], key: str) -> float:
    vals = [r[key] for r in rows if key in r]
    return statistics.median(vals) if vals else float("nan")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    fams = list(MOVINGAI_FAMILIES) + list(FAMILIES)
    ap.add_argument("--families", nargs="+", choices=fams, default=fams)
    ap.add_argument("--problems", type=int, default=3, help="problems per family")
    ap.add_argument("--size", type=int, default=512, help="generated maps' side (cells)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--time-limit", type=float, default=20.0)
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    print("| family | problems | solved | cold ms | warm ms | moved start ms | painted ms | "
          "RRT ms (solved) | RRT cold ms | RRTConnect+simplify ms | cold / RRT cold | "
          "warm / RRT | LM runs |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    every: list[dict] = []
    for family in args.families:
        if family in MOVINGAI_FAMILIES:
            probs = movingai(family, args.problems, rng)
        else:
            probs = generated(family, args.problems, rng, args.size)
        rows = [run_problem(p, args.seed, args.time_limit) for p in probs]
        every += rows
        rrt = med(rows, "rrt")
        solved = sum(r["cold_ok"] for r in rows)
        print(f"| {family} | {len(rows)} | {solved} | {med(rows, 'cold'):.0f} | "
              f"{med(rows, 'warm'):.0f} | {med(rows, 'moved'):.0f} | "
              f"{med(rows, 'painted'):.0f} | {rrt:.0f} ({sum(r['rrt_ok'] for r in rows)}) | "
              f"{med(rows, 'rrt_cold'):.0f} | {med(rows, 'rrtconnect'):.0f} | "
              f"{med(rows, 'cold') / med(rows, 'rrt_cold'):.2f} | "
              f"{med(rows, 'warm') / rrt:.2f} | {med(rows, 'lm_runs'):.0f} |", flush=True)
    print(f"\nall: cold {med(every, 'cold'):.0f} ms, warm {med(every, 'warm'):.0f} ms, moved "
          f"{med(every, 'moved'):.0f} ms, painted {med(every, 'painted'):.0f} ms, RRT "
          f"{med(every, 'rrt'):.0f} ms; failures: "
          f"{sum(not r['cold_ok'] for r in every)} cold, "
          f"{sum(not r.get('painted_ok', True) for r in every)} painted unverified; peak RSS "
          f"{resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
