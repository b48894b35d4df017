"""Warm and moved-start plans on paper-1, in-process and through the API, this tree beside a
baseline (issue 30: "Paper-1: warm <= 20 ms, moved start <= 15 ms").

- ``warm``: the maze's own problem planned again, the World cached (what the scene sends
  when nothing changed but a setting);
- ``moved``: the start dragged 1-4 m (seeded, a new place every repeat, each with room
  for the robot), the goal's field cached, the route new.

In-process, each tree runs in a child process of its own (``--child``), which plans with
the job the server builds for the request (``app.schemas.to_plan_job``, ``app.jobs.run_plan``,
as ``bench_api.py``). Through the API, each tree has a real uvicorn (one worker, so every
plan is warm in it). The trees take turns request by request, the order alternating, so
the machine's load falls on both alike; medians over ``--repeats``.

    python bench/bench_warm.py --repeats 15 --seed 0                  # this tree
    python bench/bench_warm.py --repeats 15 --seed 0 --baseline main  # and main beside it
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TARGETS_MS = {"warm": 20.0, "moved": 15.0}
MAZE = "paper-1"


def _child(root: Path) -> int:
    """Plan the requests read from stdin (one JSON per line) in this process, with the code
    of ``root``; answer each with a JSON line of its times and breakdown."""
    sys.path.insert(0, str(ROOT / "bench"))
    from bench_api import engine_job  # noqa: E402  (imports app lazily)

    sys.path.insert(0, str(root))  # the tree measured comes first
    from app.jobs import run_plan

    for line in sys.stdin:
        request = json.loads(line)
        job = engine_job(request)
        t, c = time.perf_counter(), time.process_time()
        result = run_plan(job)
        wall, cpu = (time.perf_counter() - t) * 1e3, (time.process_time() - c) * 1e3
        m = result.metrics
        print(json.dumps({"wall": wall, "cpu": cpu, "ok": result.ok,
                          "breakdown": m.get("time_breakdown_ms", {}),
                          "length": m.get("path_length_m"), "iterations":
                          m.get("gpmp2_iterations")}), flush=True)
    return 0


class Child:
    """A ``--child`` process planning with the code of ``root``."""

    def __init__(self, root: Path) -> None:
        self.proc = subprocess.Popen(
            [sys.executable, str(Path(__file__).resolve()), "--child", "--root", str(root)],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, cwd=root)

    def plan(self, request: dict) -> dict:
        self.proc.stdin.write(json.dumps(request) + "\n")
        self.proc.stdin.flush()
        return json.loads(self.proc.stdout.readline())

    def stop(self) -> None:
        self.proc.stdin.close()
        self.proc.wait(30)


def moved_starts(count: int, seed: int) -> list[list[float]]:
    """``count`` starts 1-4 m from paper-1's, each at least 0.5 m clear of the robot's
    radius (seeded)."""
    import numpy as np

    from planner.world.maze import bundled_maze_path, load_maze
    from planner.world.sdf import cached_sdf

    maze = load_maze(bundled_maze_path(MAZE))
    sdf = cached_sdf(maze)
    rng = np.random.default_rng(seed)
    out: list[list[float]] = []
    while len(out) < count:
        r, a = rng.uniform(1.0, 4.0), rng.uniform(0.0, 2.0 * np.pi)
        p = np.asarray(maze.start) + r * np.array([np.cos(a), np.sin(a)])
        if sdf.distance(p[None, :])[0] >= maze.robot_radius + 0.5:
            out.append([round(float(p[0]), 3), round(float(p[1]), 3)])
    return out


def api_plan(client, request: dict) -> dict:
    """One request's latency and the engine time the server reported (``Server-Timing``)."""
    t = time.perf_counter()
    r = client.post("/api/plan", json=request)
    wall = (time.perf_counter() - t) * 1e3
    if r.status_code != 200 or r.json()["status"] != "success":
        raise RuntimeError(f"API request failed: {r.status_code} {r.text[:200]}")
    engine = float("nan")
    for part in r.headers.get("server-timing", "").split(","):
        name, _, dur = part.strip().partition(";dur=")
        if name == "engine":
            engine = float(dur)
    return {"wall": wall, "engine": engine}


def median(rows: list[dict], key: str) -> float:
    return statistics.median(r[key] for r in rows)


def report(results: dict, trees: list[str], repeats: int) -> None:
    """The medians side by side, the ratio to the first tree and to the target."""
    print(f"\n{MAZE}, medians of {repeats} (ms); load average now "
          f"{', '.join(f'{v:.2f}' for v in os.getloadavg())}\n")
    head = "| case | path | " + " | ".join(trees)
    ratio = " | after / before" if len(trees) > 1 else ""
    print(head + ratio + " | target | last / target |")
    print("|---" * (len(trees) + 3 + (len(trees) > 1)) + "|")
    for case in ("warm", "moved"):
        for path, key in (("in-process wall", "wall"), ("in-process CPU", "cpu"),
                          ("API latency", "api"), ("API: engine in the server", "engine")):
            values = [median(results[t][case][key], "v") for t in trees]
            cells = " | ".join(f"{v:.1f}" for v in values)
            rat = f" | {values[-1] / values[0]:.2f}" if len(trees) > 1 else ""
            target = TARGETS_MS[case]
            print(f"| {case} | {path} | {cells}{rat} | {target:.0f} | "
                  f"{values[-1] / target:.2f} |")
    print()
    for t in trees:
        for case in ("warm", "moved"):
            parts = [r["breakdown"] for r in results[t][case]["plan"]]
            keys = parts[0].keys()
            text = ", ".join(f"{k} {statistics.median(p[k] for p in parts):.1f}" for k in keys)
            its = {r["iterations"] for r in results[t][case]["plan"]}
            lengths = sorted({round(r["length"], 3) for r in results[t][case]["plan"]})
            print(f"{t} {case}: in-process breakdown {text}; LM iterations {sorted(its)}; "
                  f"lengths {lengths[:3]}{' ...' if len(lengths) > 3 else ''}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=15)
    ap.add_argument("--seed", type=int, default=0, help="the plans' seed and the moved starts'")
    ap.add_argument("--baseline", metavar="REF",
                    help="a git ref (e.g. main) measured beside this tree, from a temporary "
                         "worktree")
    ap.add_argument("--no-api", action="store_true", help="in-process only")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--root", type=Path, default=ROOT, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        return _child(args.root)
    sys.path.insert(0, str(ROOT))
    sys.path.insert(0, str(ROOT / "bench"))
    import httpx
    from bench_api import Server

    tmp = tempfile.TemporaryDirectory(prefix="bench-warm-") if args.baseline else None
    roots = {"this tree": ROOT}
    if args.baseline:
        base = Path(tmp.name) / "baseline"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", "-q", str(base),
                        args.baseline], check=True)
        roots = {args.baseline: base, "this tree": ROOT}
    trees = list(roots)
    print(f"load average at the start {', '.join(f'{v:.2f}' for v in os.getloadavg())}",
          flush=True)
    warm = {"maze_id": MAZE, "seed": args.seed}
    starts = moved_starts(args.repeats, args.seed)
    children, servers, clients = {}, {}, {}
    results = {t: {c: {"wall": [], "cpu": [], "api": [], "engine": [], "plan": []}
                   for c in ("warm", "moved")} for t in trees}
    try:
        for t, root in roots.items():
            children[t] = Child(root)
            if not args.no_api:
                servers[t] = Server(1, 4, root=root)
        for t in trees:
            for _ in range(2):  # the World, the goal's field, the kernels: built or loaded
                children[t].plan(warm)
            if not args.no_api:
                servers[t].wait()
                clients[t] = httpx.Client(base_url=servers[t].base, timeout=120)
                for _ in range(2):
                    api_plan(clients[t], warm)
        for k in range(args.repeats):
            order = trees if k % 2 == 0 else trees[::-1]
            for case, request in (("warm", warm), ("moved", {**warm, "start": starts[k]})):
                for t in order:
                    row = children[t].plan(request)
                    if not row["ok"]:
                        raise RuntimeError(f"{t}: {case} plan failed")
                    res = results[t][case]
                    res["wall"].append({"v": row["wall"]})
                    res["cpu"].append({"v": row["cpu"]})
                    res["plan"].append(row)
                    if not args.no_api:
                        a = api_plan(clients[t], request)
                        res["api"].append({"v": a["wall"]})
                        res["engine"].append({"v": a["engine"]})
    finally:
        for c in clients.values():
            c.close()
        for s in servers.values():
            s.stop()
        for c in children.values():
            c.stop()
        if args.baseline:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force",
                            str(roots[args.baseline])], check=False)
            tmp.cleanup()
    if args.no_api:
        for t in trees:
            for case in results[t].values():
                case["api"] = case["engine"] = [{"v": float("nan")}]
    report(results, trees, args.repeats)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
