"""Load benchmark of the REST API against a real uvicorn on 127.0.0.1 (started and stopped here).

Phases, in one run:

1. paired, one at a time: ``planner.pipeline.plan`` in this process on the exact job the
   server builds for the request (``app.schemas.to_plan_job``, caches warm), alternating
   with the same request to the API from one client: the engine-direct p50, the API p50 and
   the API's overhead (HTTP, JSON, validation, the hop to a worker process and back);
3. load: ``--clients`` concurrent clients planning for ``--seconds``: throughput, p50/p95
   latency, errors by kind (503s counted apart), and ``/api/health`` latency meanwhile.

With more clients than workers, load latency includes queueing (about clients / workers
plans); the overhead figure therefore comes from the sequential phase.

    python bench/bench_api.py                      # 4 clients, 30 s, paper-1, seed 0
    python bench/bench_api.py --clients 8 --seconds 10 --workers 2 --seed 3
"""

from __future__ import annotations

import argparse
import os
import socket
import subprocess
import sys
import tempfile
import threading
import time
from collections import Counter
from pathlib import Path

import httpx

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))


def percentile(values: list[float], q: float) -> float:
    """``q``-th percentile (0..100) by linear interpolation; NaN for no values."""
    if not values:
        return float("nan")
    data = sorted(values)
    k = (len(data) - 1) * q / 100.0
    lo = int(k)
    hi = min(lo + 1, len(data) - 1)
    return data[lo] + (data[hi] - data[lo]) * (k - lo)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Server:
    """``uvicorn app.main:app`` in a subprocess with a temporary data dir, run from ``root``
    (another checkout serves its own code)."""

    def __init__(self, workers: int, queue_size: int, root: Path = ROOT) -> None:
        self.port = free_port()
        self.base = f"http://127.0.0.1:{self.port}"
        self._tmp = tempfile.TemporaryDirectory(prefix="rrt-gpmp2-bench-")
        env = {**os.environ, "RRT_GPMP2_DATA_DIR": self._tmp.name,
               "RRT_GPMP2_WORKERS": str(workers), "RRT_GPMP2_QUEUE_SIZE": str(queue_size)}
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "uvicorn", "app.main:app", "--host", "127.0.0.1",
             "--port", str(self.port), "--log-level", "warning", "--no-access-log"],
            cwd=root, env=env,
        )

    def wait(self, timeout: float = 60.0) -> None:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"uvicorn exited with {self.proc.returncode}")
            try:
                if httpx.get(f"{self.base}/api/health", timeout=1).status_code == 200:
                    return
            except httpx.HTTPError:
                pass
            time.sleep(0.1)
        raise RuntimeError("uvicorn did not answer /api/health in time")

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(20)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(5)
        self._tmp.cleanup()


def engine_job(request: dict):
    """The job the server builds for ``request`` (same conversion code, same maze file)."""
    from app.routes.common import resolver
    from app.schemas import PlanRequest, to_plan_job
    from app.settings import Settings
    from app.store import MazeStore

    settings = Settings()
    store = MazeStore(Path(tempfile.gettempdir()) / "rrt-gpmp2-bench-none")
    return to_plan_job(PlanRequest.model_validate(request), resolver(store),
                       cap=settings.cell_cap, max_time_limit_s=settings.max_time_limit_s)


def paired(base: str, request: dict, repeats: int) -> tuple[list[float], list[float], list[float]]:
    """Alternate one engine-direct plan (in this process) and one API request (one client).

    Interleaving cancels drift from other load on the machine. Returns the engine ms, the
    API latency ms and the engine ms the server reported in ``Server-Timing``.
    """
    from app.jobs import run_plan

    job = engine_job(request)
    run_plan(job)  # warm the caches (SDF, clearance tables), as a warm worker has them
    engine, api, inside = [], [], []
    with httpx.Client(base_url=base, timeout=120) as client:
        for _ in range(repeats):
            t0 = time.perf_counter()
            result = run_plan(job)
            engine.append((time.perf_counter() - t0) * 1e3)
            if not result.ok:
                raise RuntimeError(f"engine failed on the benchmark problem: {result.reason}")
            t0 = time.perf_counter()
            r = client.post("/api/plan", json=request)
            api.append((time.perf_counter() - t0) * 1e3)
            if r.status_code != 200 or r.json()["status"] != "success":
                raise RuntimeError(f"API request failed: {r.status_code} {r.text[:200]}")
            for part in r.headers.get("server-timing", "").split(","):
                name, _, dur = part.strip().partition(";dur=")
                if name == "engine":
                    inside.append(float(dur))
    return engine, api, inside


def load(base: str, request: dict, clients: int, seconds: float) -> dict:
    """``clients`` threads posting back to back for ``seconds``; health polled meanwhile."""
    lock = threading.Lock()
    latencies: list[float] = []
    errors: Counter = Counter()
    health: list[float] = []
    stop_at = time.monotonic() + seconds
    done = threading.Event()

    def client_loop() -> None:
        with httpx.Client(base_url=base, timeout=120) as client:
            while time.monotonic() < stop_at:
                t0 = time.perf_counter()
                try:
                    r = client.post("/api/plan", json=request)
                except httpx.HTTPError as exc:
                    with lock:
                        errors[f"transport:{type(exc).__name__}"] += 1
                    continue
                ms = (time.perf_counter() - t0) * 1e3
                with lock:
                    if r.status_code == 503:
                        errors["503"] += 1
                    elif r.status_code != 200:
                        errors[f"http {r.status_code}"] += 1
                    elif r.json()["status"] != "success":
                        errors[f"failure: {r.json()['reason']}"] += 1
                    else:
                        latencies.append(ms)
                if r.status_code == 503:
                    time.sleep(float(r.headers.get("retry-after", "1")))

    def health_loop() -> None:
        with httpx.Client(base_url=base, timeout=10) as client:
            while not done.is_set():
                t0 = time.perf_counter()
                try:
                    client.get("/api/health")
                    health.append((time.perf_counter() - t0) * 1e3)
                except httpx.HTTPError:
                    with lock:
                        errors["health transport"] += 1
                done.wait(0.25)

    t0 = time.perf_counter()
    threads = [threading.Thread(target=client_loop) for _ in range(clients)]
    watcher = threading.Thread(target=health_loop)
    watcher.start()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    elapsed = time.perf_counter() - t0
    done.set()
    watcher.join()
    return {"latencies": latencies, "errors": errors, "health": health, "elapsed": elapsed}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--clients", type=int, default=4)
    parser.add_argument("--seconds", type=float, default=30.0)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--maze", default="paper-1")
    parser.add_argument("--workers", type=int, default=2, help="server worker processes")
    parser.add_argument("--queue-size", type=int, default=None,
                        help="server queue (default: clients, so no 503 is expected)")
    parser.add_argument("--repeats", type=int, default=15,
                        help="engine-direct and sequential API samples")
    args = parser.parse_args(argv)
    request = {"maze_id": args.maze, "seed": args.seed}
    queue_size = args.clients if args.queue_size is None else args.queue_size

    server = Server(args.workers, queue_size)
    try:
        server.wait()
        with httpx.Client(base_url=server.base, timeout=120) as client:  # warm every worker
            warm = [threading.Thread(target=client.post, args=("/api/plan",),
                                     kwargs={"json": request}) for _ in range(args.workers * 2)]
            for t in warm:
                t.start()
            for t in warm:
                t.join()
        engine, api_seq, api_engine = paired(server.base, request, args.repeats)
        run = load(server.base, request, args.clients, args.seconds)
    finally:
        server.stop()

    eng_p50, seq_p50 = percentile(engine, 50), percentile(api_seq, 50)
    overhead = seq_p50 / eng_p50 - 1.0
    lat = run["latencies"]
    errors = run["errors"]
    other = sum(v for k, v in errors.items() if k != "503")
    print(f"## API load benchmark: {args.maze}, seed {args.seed}, {args.clients} clients, "
          f"{args.workers} workers, {args.seconds:g} s\n")
    print("| metric | value |")
    print("|---|---|")
    print(f"| engine direct p50 (in-process, warm, n={len(engine)}) | {eng_p50:.1f} ms |")
    print(f"| API sequential p50 (1 client) | {seq_p50:.1f} ms |")
    print(f"| API overhead at p50 (target < 10 %) | {overhead * 100:+.1f} % "
          f"({seq_p50 - eng_p50:+.1f} ms) |")
    if len(api_engine) == len(api_seq):
        diffs = [a - e for a, e in zip(api_seq, api_engine, strict=True)]
        print(f"| engine time inside the server (Server-Timing), p50 | "
              f"{percentile(api_engine, 50):.1f} ms |")
        print(f"| API latency minus its own engine time, p50 | {percentile(diffs, 50):.1f} ms "
              f"({percentile(diffs, 50) / percentile(api_engine, 50) * 100:.1f} %) |")
    print(f"| load: successful plans | {len(lat)} |")
    print(f"| load: throughput | {len(lat) / run['elapsed']:.2f} plans/s |")
    print(f"| load: latency p50 / p95 | {percentile(lat, 50):.1f} / "
          f"{percentile(lat, 95):.1f} ms |")
    print(f"| load: 503 (deliberate back-pressure) | {errors.get('503', 0)} |")
    print(f"| load: other errors | {other} |")
    print(f"| /api/health under load p50 / max | {percentile(run['health'], 50):.1f} / "
          f"{max(run['health'], default=float('nan')):.1f} ms |")
    for kind, count in sorted(errors.items()):
        if kind != "503":
            print(f"| error: {kind} | {count} |")
    print(f"\nLoad latency includes queueing: {args.clients} clients share {args.workers} "
          "workers, so a request waits for about clients / workers plans.")
    return 0 if other == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
