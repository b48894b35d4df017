"""What a plan reports beyond its path: the stage metrics every candidate has
(``StageMetrics``), a path's measurements (``path_metrics``), the start heading's error, and
where the time went (``time_breakdown``).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from planner.core.metrics import path_length, sharp_places, smoothness_of, turns_at
from planner.world.collision import ClearanceChecker


@dataclass
class StageMetrics:
    """The time and work of each stage of one GPMP2-based candidate, 0 for a stage it did
    not run: the initial route, GPMP2's global run (LM iterations, refine steps, whether a
    curvature step was kept: the smoothing pass's, where one ran), RRT, the smoothing pass,
    and the colliding parts (found, put back from the initial path, re-planned by RRT).
    ``to_dict``: the metrics' keys, in this order."""

    init_ms: float = 0.0
    gpmp2_ms: float = 0.0
    gpmp2_iterations: int = 0
    refine_steps: int = 0
    turns_polished: bool = False
    rrt_ms: float = 0.0
    smoothing_ms: float = 0.0
    replanned_parts: int = 0
    initial_repaired_parts: int = 0
    rrt_parts: int = 0

    def to_dict(self) -> dict:
        return asdict(self)


def path_metrics(path: np.ndarray, checker: ClearanceChecker, limit: float | None = None) -> dict:
    """Length, smoothness/curvature and minimum clearance of a path.

    ``curvature_max_open_deg_per_m``: the sharpest turn per metre where the path has at least
    a cell of room (outside passages under two cells wide, where the walls force turns).
    With a sharp-turn ``limit`` (rad/m): ``sharp_turns``, how many places turn more sharply,
    and ``sharp_turn_points``, each as ``[x, y, deg/m, clearance m]`` (``metrics.sharp_turns``;
    clearance as ``ClearanceChecker.clearance``: exact near walls, a lower bound far off).
    """
    out = {"path_length_m": path_length(path)}
    points, turns = turns_at(path)  # the 1 m resampling every curvature figure uses
    out.update(smoothness_of(turns, out["path_length_m"]))
    open_ = checker.clearance(points) >= checker.res
    out["curvature_max_open_deg_per_m"] = (float(np.degrees(turns[open_].max()))
                                           if open_.any() else 0.0)
    out["min_clearance_m"] = checker.min_clearance(path)
    out["waypoints"] = int(len(path))
    if limit is not None:
        where, turn = sharp_places(points, turns, limit)
        room = checker.clearance(where)
        out["sharp_turn_limit_deg_per_m"] = float(np.degrees(limit))
        out["sharp_turns"] = int(len(where))
        out["sharp_turn_points"] = [[round(float(x), 3), round(float(y), 3),
                                     round(float(np.degrees(k)), 2), round(float(c), 3)]
                                    for (x, y), k, c in zip(where, turn, room)]
    return out


def raw_path_metrics(path: np.ndarray, limit: float) -> dict:
    """The raw path's figures, before OMPL's simplifier (``raw_length_m``, ``raw_sharp_turns``
    over the sharp-turn ``limit`` rad/m, ``raw_waypoints``), measured as ``path_metrics``."""
    points, turns = turns_at(path)
    return {"raw_length_m": path_length(path),
            "raw_sharp_turns": int(len(sharp_places(points, turns, limit)[0])),
            "raw_waypoints": int(len(path))}


def heading_error(path: np.ndarray, heading: float, reach: float = 1.0) -> float:
    """Degrees between ``heading`` and the path's direction over its first ``reach`` m."""
    legs = np.hypot(*np.diff(path, axis=0).T)
    along = np.cumsum(legs)
    k = min(int(np.searchsorted(along, reach)), len(path) - 2)
    d = path[k + 1] - path[0]
    diff = np.arctan2(d[1], d[0]) - heading
    return float(abs(np.degrees(np.arctan2(np.sin(diff), np.cos(diff)))))


BREAKDOWN = (("world", "world_ms"), ("route", "init_ms"), ("gpmp2", "gpmp2_ms"),
             ("rrt", "rrt_ms"), ("smoothing", "smoothing_ms"), ("verify", "verify_ms"))


def time_breakdown(metrics: dict) -> dict[str, float]:
    """Where a plan's ``total_ms`` went, as parts that add up to it: the World (built for
    this plan, else 0), the initial routes, GPMP2, RRT, the smoothing passes and the
    independent checks, summed over every candidate tried (``spent_ms``), and ``other``
    (endpoint checks, the waypoint finder, splicing, the metrics) as the rest."""
    spent = metrics.get("spent_ms", {})
    parts = {name: float(spent.get(key, metrics.get(key, 0.0)) or 0.0)
             for name, key in BREAKDOWN}
    parts["world"] = float(metrics.get("world_ms", 0.0))
    parts["other"] = max(0.0, float(metrics["total_ms"]) - sum(parts.values()))
    return {k: round(v, 3) for k, v in parts.items()}
