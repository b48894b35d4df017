"""Benchmark results others read: OMPL's benchmark log (Planner Arena) and Bench-MR's JSON.

Both take the benchmark's records: one dict per plan with ``problem`` (a ``Problem``),
``task`` (its plain task: label, seed, ...), ``optimum`` (m), ``ok``, ``wall_ms``, ``metrics``
and ``path``.

- OMPL log (https://ompl.kavrakilab.org/benchmark.html, "The benchmark logfile format"): one
  experiment per file; each planner's runs carry OMPL's ``time``, ``solved``, ``status`` and
  ``solution length / smoothness / clearance`` plus this project's ``length over optimum``,
  ``sharp turns``, ``seed``, ``gpmp2 time``, ``rrt time``, ``curvature max`` and ``correct
  solution`` (the independent check). ``ompl_benchmark_statistics`` loads it into SQLite.
- Bench-MR (robot-motion/bench-mr, ``utils/PathEvaluation.hpp``): ``{"globals", "settings",
  "runs": [{"environment", "optimalDistance", "plans": {planner: {"path", "trajectory",
  "stats", "intermediary_solutions"}}}]}``, one run per problem and seed. Bench-MR's grid frame
  is the Moving AI one (x = column, y = row, cell units), so ``y`` is flipped from ours.
"""

from __future__ import annotations

import math
import platform
from collections import defaultdict
from datetime import datetime, timezone

import numpy as np

# ompl::base::PlannerStatus, in its order (the log's enum values are indices into it)
OMPL_STATUS = ("unknown status", "invalid start", "invalid goal", "unrecognized goal type",
               "timeout", "approximate solution", "exact solution", "crash", "abort",
               "infeasible")
RUN_PROPERTIES = (
    ("time", "REAL"), ("solved", "BOOLEAN"), ("status", "ENUM"),
    ("correct solution", "BOOLEAN"), ("solution length", "REAL"),
    ("solution smoothness", "REAL"), ("solution clearance", "REAL"),
    ("length over optimum", "REAL"), ("sharp turns", "INTEGER"), ("seed", "INTEGER"),
    ("gpmp2 time", "REAL"), ("rrt time", "REAL"), ("curvature max", "REAL"),
    ("replanned parts", "INTEGER"),
)


def _num(value: object) -> str:
    """A log value: empty for missing or non-finite (the reader stores NULL)."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return "1" if value else "0"
    if isinstance(value, int):
        return str(value)
    value = float(value)  # type: ignore[arg-type]
    return repr(value) if math.isfinite(value) else ""


def ompl_status(rec: dict) -> int:
    if rec["ok"]:
        return OMPL_STATUS.index("exact solution")
    reason = str(rec["metrics"].get("reason") or "") + " " + str(rec.get("reason") or "")
    if rec["metrics"].get("timed_out") or rec["metrics"].get("gpmp2_timed_out") \
            or "time limit" in reason:
        return OMPL_STATUS.index("timeout")
    return OMPL_STATUS.index("unknown status")


def run_values(rec: dict) -> list[str]:
    m, ok = rec["metrics"], rec["ok"]
    found = bool(m.get("success"))
    length = m.get("path_length_m") if found else None
    return [
        _num(rec["wall_ms"] / 1e3), _num(found), str(ompl_status(rec)), _num(ok if found else None),
        _num(length), _num(m.get("smoothness_deg_per_m") if found else None),
        _num(m.get("min_clearance_m") if found else None),
        _num(length / rec["optimum"] if found and rec["optimum"] > 0 else None),
        _num(m.get("sharp_turns") if found else None), _num(int(rec["task"]["seed"])),
        _num((m.get("gpmp2_ms") or 0.0) / 1e3), _num((m.get("rrt_ms") or 0.0) / 1e3),
        _num(m.get("curvature_max_deg_per_m") if found else None),
        _num(m.get("replanned_parts") if found else None),
    ]


def ompl_log(records: list[dict], *, time_limit: float, extra: dict | None = None,
             date: datetime | None = None, host: str | None = None,
             version: str = "0.1.0") -> str:
    """The OMPL benchmark log of one problem's records (one experiment).

    ``extra``: experiment properties ``{name: value}`` (numbers; e.g. the sweep's maze
    parameters), stored as columns of the ``experiments`` table."""
    if not records:
        raise ValueError("no records to log")
    prob = records[0]["problem"]
    if any(r["problem"].name != prob.name for r in records):
        raise ValueError("an OMPL log holds one experiment: give one problem's records")
    date = date or datetime.now(timezone.utc).replace(microsecond=0)
    by_label: dict[str, list[dict]] = defaultdict(list)
    for rec in records:
        by_label[rec["task"]["label"]].append(rec)
    width, height = prob.maze.extent
    props = {"maze_width_m": width, "maze_height_m": height, "resolution_m":
             prob.maze.resolution, "robot_radius_m": prob.radius, "rrt_step_m": prob.step,
             "optimum_m": records[0]["optimum"], **(extra or {})}
    out = [f"rrt-gpmp2 version {version}", f"Experiment {prob.name}",
           f"{len(props)} experiment properties"]
    for name, value in props.items():
        kind = "INTEGER" if isinstance(value, int) and not isinstance(value, bool) else "REAL"
        out.append(f"{name.replace(' ', '_')} {kind} = {_num(value)}")
    seeds = sorted({int(r["task"]["seed"]) for r in records})
    out += [
        f"Running on {host or platform.node() or 'localhost'}",
        f"Starting at {date.strftime('%Y-%m-%d %H:%M:%S')}",
        "<<<|",
        f"maze {prob.name} ({prob.maze_id}): {prob.maze.width} x {prob.maze.height} cells of "
        f"{prob.maze.resolution:g} m",
        f"start {list(prob.start)} goal {list(prob.goal)} robot radius {prob.radius:g} m",
        "|>>>",
        "<<<|",
        f"{platform.machine()} {platform.processor() or ''}".strip(),
        "|>>>",
        f"{seeds[0]} is the random seed",
        f"{_num(float(time_limit))} seconds per run",
        "0 MB per run",
        f"{max(len(v) for v in by_label.values())} runs per planner",
        f"{_num(sum(r['wall_ms'] for r in records) / 1e3)} seconds spent to collect the data",
        "1 enum types",
        "status|" + "|".join(OMPL_STATUS),
        f"{len(by_label)} planners",
    ]
    for label, recs in by_label.items():
        task = recs[0]["task"]
        common = {"robot_radius": task["radius"], "rrt_step": task["step"],
                  "time_limit": task["time_limit"], "safety_margin": task.get("margin")}
        out.append(label)
        out.append(f"{len(common)} common properties")
        out += [f"{k} = {v}" for k, v in common.items()]
        out.append(f"{len(RUN_PROPERTIES)} properties for each run")
        out += [f"{name} {kind}" for name, kind in RUN_PROPERTIES]
        out.append(f"{len(recs)} runs")
        out += ["".join(v + "; " for v in run_values(rec)) for rec in recs]
        out.append(".")
    return "\n".join(out) + "\n"


# --------------------------------------------------------------------------- Bench-MR
LINEAR_STEERING = 4  # Bench-MR's steer function index of "linear" (straight segments)


def benchmr_environment(prob) -> dict:
    """Bench-MR's ``GridMaze::to_json``: the grid as a '0'/'1' string, row y = 0 first,
    where y is the Moving AI row (our text row), in cells."""
    maze = prob.maze
    res = maze.resolution
    start = _to_benchmr(maze, np.array([prob.start]))[0]
    goal = _to_benchmr(maze, np.array([prob.goal]))[0]
    sc = prob.scenario
    return {
        "type": "grid",
        "generator": f"moving_ai {sc[1]}" if sc else "rrt-gpmp2",
        "width": maze.width,
        "height": maze.height,
        "obstacleRatio": float(maze.blocked.mean()),
        "seed": 0,
        "start": [float(start[0]), float(start[1]), 0.0],
        "goal": [float(goal[0]), float(goal[1]), 0.0],
        "map": "".join("".join("1" if b else "0" for b in row) for row in maze.blocked),
        "name": prob.name,
        "voxel_size": res,
        "distance_computation_method": "none",
    }


def _to_benchmr(maze, path: np.ndarray) -> np.ndarray:
    """Our metres (y north) to Bench-MR's cells (y = text row, down the page)."""
    p = np.asarray(path, dtype=float).reshape(-1, 2) / maze.resolution
    return np.stack([p[:, 0], maze.height - p[:, 1]], axis=1)


def _trajectory(maze, path: list) -> list[list[float]]:
    if not path:
        return []
    p = _to_benchmr(maze, np.asarray(path))
    d = np.diff(p, axis=0)
    yaw = np.arctan2(d[:, 1], d[:, 0]) if len(d) else np.zeros(0)
    yaw = np.append(yaw, yaw[-1] if len(yaw) else 0.0)
    return [[float(x), float(y), float(t)] for (x, y), t in zip(p, yaw)]


def benchmr_stats(rec: dict) -> dict:
    """Bench-MR's ``PathStatistics`` for one plan. Its curvature, smoothness and clearance
    statistics are computed differently from ours and are left ``null`` (what Bench-MR writes
    for NaN) rather than filled with numbers that mean something else; ours are added under
    their own names."""
    m, prob = rec["metrics"], rec["problem"]
    res = prob.maze.resolution
    found = bool(m.get("success"))
    curv = m.get("curvature_max_deg_per_m") if found else None
    return {
        "planner": rec["task"]["label"],
        "planner_settings": {"seed": rec["task"]["seed"], "step": rec["task"]["step"],
                             "robot_radius": rec["task"]["radius"]},
        "planning_time": rec["wall_ms"] / 1e3,
        "collision_time": None,
        "steering_time": None,
        "path_found": found,
        "path_collides": found and not rec["ok"],
        "exact_goal_path": found,
        "path_length": m["path_length_m"] / res if found else None,
        "max_curvature": math.radians(curv) * res if curv is not None else None,
        "normalized_curvature": None,
        "curvature": None,
        "aol": None,
        "smoothness": None,
        "mean_clearing_distance": None,
        "median_clearing_distance": None,
        "min_clearing_distance": m.get("min_clearance_m") / res if found else None,
        "max_clearing_distance": None,
        "cusps": [],
        "collisions": [],
        # ours
        "seed": rec["task"]["seed"],
        "length_over_optimum": (m["path_length_m"] / rec["optimum"]
                                if found and rec["optimum"] > 0 else None),
        "sharp_turns": m.get("sharp_turns") if found else None,
        "smoothness_deg_per_m": m.get("smoothness_deg_per_m") if found else None,
    }


def benchmr_json(records: list[dict], *, time_limit: float,
                 date: datetime | None = None) -> dict:
    """Bench-MR's result object for all records: one run per (problem, seed)."""
    date = date or datetime.now(timezone.utc).replace(microsecond=0)
    runs: dict[tuple, dict] = {}
    for rec in records:
        prob = rec["problem"]
        key = (prob.name, rec["task"]["seed"])
        run = runs.get(key)
        if run is None:
            sc = prob.scenario
            run = runs[key] = {
                "environment": benchmr_environment(prob),
                "optimalDistance": sc[8] if sc else rec["optimum"] / prob.maze.resolution,
                "plans": {},
            }
        traj = _trajectory(prob.maze, rec["path"])
        run["plans"][rec["task"]["label"]] = {
            "path": traj, "trajectory": traj, "stats": benchmr_stats(rec),
            "intermediary_solutions": [],
        }
    return {
        "globals": {"time": date.strftime("%Y-%m-%d %H:%M:%S")},
        "settings": {"max_planning_time": time_limit,
                     "steer": {"steering_type": LINEAR_STEERING},
                     "benchmark": {"moving_ai": {"active": True}},
                     "generator": "rrt-gpmp2 bench/bench_planners.py"},
        "runs": list(runs.values()),
    }
