"""Cold plan cost against map size: one new generated map per run, in a fresh process, so
the peak resident memory printed (read before the independent re-check) is the plan's own,
with its time breakdown.

Two peaks: ``peak RSS`` is the process's high-water mark over the whole run (the map's
generation included: about 280 MB at 2000 x 2000, before the plan starts); ``plan peak``
is the high-water mark from the plan's start (Linux's ``clear_refs``: the imports, the map
and everything the plan holds at once).

    python bench/bench_scaling.py --size 2000          # organic obstacles, radius 1 m
    for n in 500 1000 2000; do python bench/bench_scaling.py --size $n; done
"""

from __future__ import annotations

import argparse
import resource
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from map_families import FAMILIES, far_endpoints  # noqa: E402

from planner.core.params import PlanParams
from planner.pipeline import plan  # noqa: E402
from planner.world.collision import ClearanceChecker
from planner.world.maze import Maze


def reset_peak() -> None:
    """Reset the process's resident high-water mark (``VmHWM``) to its current size."""
    with open("/proc/self/clear_refs", "w") as f:
        f.write("5")


def status_mb(field: str) -> float:
    """A ``/proc/self/status`` memory field (MB)."""
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(field + ":"):
                return int(line.split()[1]) / 1024
    return float("nan")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--size", type=int, default=2000, help="map side, cells of 1 m")
    ap.add_argument("--family", choices=sorted(FAMILIES), default="organic")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    grid = FAMILIES[args.family](args.size, rng)
    start, goal = far_endpoints(grid, 1.0, rng)
    maze = Maze(blocked=grid)
    del grid
    reset_peak()
    t, c = time.perf_counter(), time.process_time()
    res = plan(maze, start, goal, PlanParams(robot_radius=1.0, trace=False, time_limit_s=60))
    wall, cpu = (time.perf_counter() - t) * 1e3, (time.process_time() - c) * 1e3
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # before the re-check
    plan_peak = status_mb("VmHWM")
    ok = res.ok and ClearanceChecker(maze, 1.0).path_free(res.path)
    parts = ", ".join(f"{k} {v:.0f}" for k, v in res.metrics.get("time_breakdown_ms", {}).items())
    print(f"{args.family} {args.size} x {args.size}: {'verified' if ok else res.status}, "
          f"wall {wall:.0f} ms, cpu {cpu:.0f} ms ({parts} ms), peak RSS {peak:.0f} MB, "
          f"plan peak {plan_peak:.0f} MB, length {res.metrics.get('path_length_m', 0):.2f} m")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
