"""Benchmark: wall-clock of a ~10-minute WAM-V mission (target: under 1 s).

Runs a hand-made serpentine route of ~1.3 km inside a corridor maze built around it (the
10-minute case, needs nothing but this package), then, if ``mazes/usv-demo.json`` exists, its
start/goal joined by a scipy grid path through cells with room for the hull. The seed sets the
route jitter and the current/wind directions; every figure printed is a median over the repeats.

    PYTHONPATH=. python bench/bench_usv.py --repeats 5 --seed 0
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from planner.maze import Maze, load_maze  # noqa: E402
from planner.usv import Disturbance, PolylinePath, SimSettings, simulate_mission  # noqa: E402
from planner.usv.guidance import cross_track_error  # noqa: E402

DEMO = ROOT / "mazes" / "usv-demo.json"


def serpentine(rng: np.random.Generator, legs: int = 5, leg: float = 212.0, gap: float = 60.0):
    """A boustrophedon route (``(N, 2)`` m) of about ``legs * leg + (legs - 1) * gap`` metres."""
    pts = [(20.0, 20.0)]
    x, y = 20.0, 20.0
    for i in range(legs):
        x += (1 if i % 2 == 0 else -1) * (leg + rng.uniform(-5.0, 5.0))
        pts.append((x, y))
        if i < legs - 1:
            y += gap + rng.uniform(-5.0, 5.0)
            pts.append((x, y))
    return np.array(pts)


def corridor_maze(path: np.ndarray, half_width: float = 7.0, res: float = 1.0) -> Maze:
    """Walls everywhere except within ``half_width`` m of the route."""
    w = int(math.ceil((path[:, 0].max() + 20.0) / res))
    h = int(math.ceil((path[:, 1].max() + 20.0) / res))
    xs = (np.arange(w) + 0.5) * res
    ys = (np.arange(h)[::-1] + 0.5) * res  # text row 0 is north
    gx, gy = np.meshgrid(xs, ys)
    d = cross_track_error(PolylinePath(path), np.column_stack([gx.ravel(), gy.ravel()]))
    return Maze(blocked=(d > half_width).reshape(h, w), resolution=res, name="bench-corridor")


def grid_path(maze: Maze, clearance: float) -> np.ndarray:
    """Shortest 8-connected path between the maze's start and goal over cells whose centre is at
    least ``clearance`` m from a wall or the map edge (scipy Dijkstra), reduced to its corners."""
    from scipy.ndimage import distance_transform_edt
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    occ = maze.occupancy  # [ix, iy]
    nx, ny = occ.shape
    free = distance_transform_edt(np.pad(~occ, 1))[1:-1, 1:-1] * maze.resolution >= clearance
    n = int(free.sum())
    ids = np.full(occ.shape, -1, dtype=np.int64)
    ids[free] = np.arange(n)
    rows, cols, wts = [], [], []
    for dx, dy in ((1, 0), (0, 1), (1, 1), (1, -1)):
        a = ids[: nx - dx, max(0, -dy) : ny - max(0, dy)]
        b = ids[dx:, max(0, dy) : ny - max(0, -dy)]
        ok = (a >= 0) & (b >= 0)
        rows.append(a[ok])
        cols.append(b[ok])
        wts.append(np.full(int(ok.sum()), math.hypot(dx, dy)))
    weights, rows, cols = np.concatenate(wts), np.concatenate(rows), np.concatenate(cols)
    graph = coo_matrix((weights, (rows, cols)), shape=(n, n)).tocsr()
    centres = (np.argwhere(free) + 0.5) * maze.resolution  # node k -> world (x, y)

    def node(p: tuple[float, float]) -> int:
        return int(np.argmin(((centres - np.asarray(p)) ** 2).sum(1)))

    s, g = node(maze.start), node(maze.goal)
    _, pred = dijkstra(graph, directed=False, indices=s, return_predecessors=True)
    if g != s and pred[g] < 0:
        raise SystemExit("usv-demo maze: no path with room for the hull")
    chain = [g]
    while chain[-1] != s:
        chain.append(int(pred[chain[-1]]))
    pts = np.vstack([maze.start, centres[chain[::-1]], maze.goal])
    d = np.diff(pts, axis=0)
    corner = np.ones(len(pts), dtype=bool)
    corner[1:-1] = np.abs(d[1:, 0] * d[:-1, 1] - d[1:, 1] * d[:-1, 0]) > 1e-9
    return pts[corner]


def run(name: str, path: np.ndarray, maze: Maze, disturbance, repeats: int, cruise: float) -> None:
    """Simulate ``repeats`` times and print the medians."""
    settings = SimSettings(max_time=1800.0, cruise_speed=cruise)
    walls, results = [], []
    for _ in range(max(1, repeats)):
        t0 = time.perf_counter()
        res = simulate_mission(path, maze=maze, settings=settings, disturbance=disturbance)
        walls.append(time.perf_counter() - t0)
        results.append(res)

    def med(values) -> float:
        return statistics.median(float(v) for v in values)

    wall = med(walls)
    mission = med(r.mission_time for r in results)
    reached = sum(r.reached_goal for r in results)
    collided = [r for r in results if r.hull_collision]
    print(f"== {name}: {PolylinePath(path).length:.0f} m, {len(path)} vertices")
    print(f"repeats            : {len(walls)} (dt {settings.dt} s, cruise {cruise} m/s)")
    print(f"wall-clock median  : {wall:.3f} s")
    print(
        f"mission time median: {mission:.1f} s ({mission / 60:.1f} min); "
        f"reached goal {reached}/{len(results)}"
    )
    print(f"speed-up median    : {mission / wall:.0f}x real time")
    print(
        f"cross-track median : mean {med(r.cross_track_mean for r in results):.2f} m, "
        f"max {med(r.cross_track_max for r in results):.2f} m"
    )
    print(
        f"wayfinding median  : {med(r.score for r in results):.3f} "
        f"(mean over {len(results[0].waypoints)} waypoints)"
    )
    print(
        f"hull collision     : {len(collided)}/{len(results)}"
        + (f" (first at {collided[0].collision_time:.1f} s)" if collided else "")
    )
    print(
        f"wall / 1 s target  : {wall:.3f} (scaled to a 10-min mission: "
        f"{wall * 600.0 / mission:.3f})"
    )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--calm", action="store_true", help="no current and no wind")
    ap.add_argument("--no-demo", action="store_true", help=f"skip {DEMO.name}")
    ap.add_argument("--maze", help=f"maze JSON with start/goal (default {DEMO.name} if present)")
    ap.add_argument("--cruise", type=float, default=2.2, help="cruise speed, m/s")
    ap.add_argument("--clearance", type=float, default=8.0, help="grid path wall clearance, m")
    args = ap.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    disturbance = None
    if not args.calm:
        heading = float(rng.uniform(-math.pi, math.pi))
        disturbance = Disturbance(
            current=(0.1 * math.cos(heading), 0.1 * math.sin(heading)),
            wind_speed=3.0,
            wind_direction=float(rng.uniform(-math.pi, math.pi)),
        )
    print(f"seed {args.seed}; environment: {disturbance or 'calm'}")

    path = serpentine(rng)
    run(
        "serpentine in a corridor maze",
        path,
        corridor_maze(path),
        disturbance,
        args.repeats,
        args.cruise,
    )

    demo = Path(args.maze) if args.maze else DEMO
    if demo.exists() and not args.no_demo:
        maze = load_maze(demo)
        if maze.start is None or maze.goal is None:
            raise SystemExit(f"{demo} has no start/goal")
        path = grid_path(maze, clearance=args.clearance)
        run(f"{demo.name}, scipy grid path", path, maze, disturbance, args.repeats, args.cruise)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
