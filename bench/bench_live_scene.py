"""Where a live re-plan's time goes in the scene, end to end, on paper-1 (500 x 500).

A real viser server, the scene (``app.scene.SceneApp``), the process pool ``rrt-gpmp2 serve``
uses (``app.jobs.JobPool``) and a websocket client standing in for the browser. After a
first plan warms the worker's World, each round paints a short wall stroke across the drawn
path, as the browser's pointer events would, and times from the stroke's end (pointer up) to
the new result drawn, split into: waiting to submit (the debounce), the pool round trip
(pickling the job and the result, the worker's World update and plan), the plan itself
(``total_ms``, inside the round trip) and drawing (the session's scene messages). Seeded,
medians printed side by side.

    python bench/bench_live_scene.py --rounds 6
"""

from __future__ import annotations

import argparse
import pickle
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests" / "scene"))

import viser  # noqa: E402
from scene_helpers import FakeBrowser, session_of, wait_for  # noqa: E402

from app.jobs import JobPool, PlanJob  # noqa: E402
from app.scene import SceneApp  # noqa: E402
from planner.maze import bundled_maze_path, load_maze  # noqa: E402

KEYS = ("submit_ms", "pool_ms", "plan_ms", "draw_ms", "total_ms")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=6)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    maze = load_maze(bundled_maze_path("paper-1"))
    pool = JobPool(workers=1, queue_size=8)
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    app = SceneApp(server, pool, maze=maze, plan_on_connect=True, live=True)
    browser = FakeBrowser(server.get_port())
    try:
        s = session_of(app)
        wait_for(lambda: s.result is not None, timeout=120, what="the first plan")
        rows = []
        for k in range(args.rounds):
            path = s.result.path
            x, y = path[int(rng.integers(len(path) // 5, 4 * len(path) // 5))]
            before = s.result
            for phase, dx in (("start", -3.0), ("move", 0.0), ("end", 3.0)):
                s.post(s.stroke, phase, (float(x + dx), float(y)))
            wait_for(lambda b=before: s.result is not b and not s.stale, timeout=60,
                     what="the re-plan")  # fmt: skip
            t = dict(s.live_timing)
            job = PlanJob(s.maze(), s.start, s.goal, s.form.params())
            t["job_kb"] = len(pickle.dumps(job)) / 1024
            t["result_kb"] = len(pickle.dumps(s.result)) / 1024
            parts = s.result.metrics.get("time_breakdown_ms", {})
            rows.append(t)
            print("  plan in parts: " + ", ".join(f"{k} {v:.0f}" for k, v in parts.items()))
            print(f"round {k}: " + ", ".join(f"{key} {t[key]:.0f}" for key in KEYS)
                  + f", trace events {t['trace_events']:.0f}, job {t['job_kb']:.0f} kB, "
                  f"result {t['result_kb']:.0f} kB", flush=True)
            time.sleep(0.3)
        print("median: " + ", ".join(f"{key} {statistics.median(r[key] for r in rows):.0f}"
                                     for key in (*KEYS, "job_kb", "result_kb")))
    finally:
        browser.close()
        app.close()
        server.stop()
        pool.shutdown()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
