"""When a plan's later rounds run, and which of their paths are kept: the margin round,
the final pass and the detour rounds (``pipeline`` runs them).

Pure rules over plain data: the plan's ``PlanParams`` and the metrics of its paths
(``path_metrics``). Each round has a rule for when it applies and one for when its path
replaces the path kept so far.
"""

from __future__ import annotations

import numpy as np

from .hybrid import POLISH_SLACK
from .problem import PlanParams, PlanResult

# ----------------------------------------------------------------------------- margin round
MARGIN_SQUEEZE = 1.05  # a route at the margin this much longer than the path: it squeezes
MARGIN_ROUND_FACTOR = 0.5  # the margin round's safety margin, x the automatic one


def margin_round_applies(params: PlanParams, result: PlanResult) -> bool:
    """The margin round is for the geodesic RRT-GPMP2 with its smoothing and an automatic
    safety margin (never the paper's method, nor a margin the caller chose), where the
    margin squeezes the route: the initial route kept the margin (it comes no closer to the
    walls than the radius plus the round's margin) and is over ``MARGIN_SQUEEZE`` x the
    final path. In corridors a few robot widths wide that route runs on the centre lines,
    and GPMP2 pulls the path only part of the way back (the bundled small-perfect: route
    145 m, path 129 m, the optimum 117 m). A route found at the robot radius, because a door
    or gap leaves no room for the margin, is not squeezed by it, and a round there changed
    nothing but the time (4.2 s on Moving AI random512-40-0#30)."""
    if not (params.planner == "rrt-gpmp2" and params.init == "geodesic" and params.smooth
            and params.safety_margin is None and result.ok):
        return False
    m = result.metrics
    kept_margin = m["init_clearance_m"] > params.robot_radius + MARGIN_ROUND_FACTOR * m[
        "safety_margin_m"]
    return kept_margin and m["init_length_m"] > MARGIN_SQUEEZE * m["path_length_m"]


def margin_round_kept(candidate: dict, kept: dict) -> bool:
    """The margin round's path replaces the first when it is shorter, has no more sharp
    turns and, if it has any, turns no more sharply at its sharpest."""
    if candidate["path_length_m"] >= kept["path_length_m"]:
        return False
    if candidate["sharp_turns"] > kept["sharp_turns"]:
        return False
    return bool(candidate["sharp_turns"] == 0
                or candidate["curvature_max_deg_per_m"] <= kept["curvature_max_deg_per_m"])


def final_pass_applies(params: PlanParams, result: PlanResult) -> bool:
    """The final pass is for the geodesic RRT-GPMP2 with its smoothing and ``final_pass`` on
    (never the paper's method), where the kept path still turns sharply."""
    return (params.planner == "rrt-gpmp2" and params.init == "geodesic" and params.smooth
            and params.final_pass and result.ok and result.metrics["sharp_turns"] > 0)


FINAL_PASS_KEYS = ("path_length_m", "curvature_max_deg_per_m", "sharp_turns")


def final_pass_kept(candidate: dict, kept: dict) -> bool:
    """A final pass's path replaces the kept one when it is better on one of length, the
    sharpest turn and the number of sharp turns, and worse on none. In room maps a pass
    often makes the path a few per cent shorter and its sharpest turn gentler while hugging
    more corners (33 -> 50 sharp turns on 8room_000#37): that path is not kept."""
    worse = any(candidate[k] > kept[k] for k in FINAL_PASS_KEYS)
    better = any(candidate[k] < kept[k] for k in FINAL_PASS_KEYS)
    return bool(better and not worse)


DETOUR_SLACK = 1.02  # a detour's path may be at most 2 % longer than the first's
DETOUR_ROUTE_SLACK = 1.045  # and at most 4.5 % longer than the first's route (shortest, taut)
DETOUR_AVOID = 1.0  # cells: the radius of the disk a detour keeps away from, per sharp turn
DETOUR_MAX_SHARP = 12  # a path with more sharp turns gets no detour rounds
DETOUR_SEVERE = POLISH_SLACK  # turns over this times the limit are avoided first


def detours_apply(params: PlanParams, result: PlanResult) -> bool:
    """Detour rounds are for the geodesic RRT-GPMP2 (never the paper's method) with turns
    to avoid, at most ``DETOUR_MAX_SHARP`` of them. In the benchmark every kept detour
    started from at most 8 sharp turns; from 30 to 218 (8room, random512-40) no round was
    ever kept, and five rounds cost 3-10 s there."""
    return (params.planner == "rrt-gpmp2" and params.init == "geodesic"
            and params.detour_rounds > 0 and result.ok
            and 0 < result.metrics["sharp_turns"] <= DETOUR_MAX_SHARP)


def detour_length_cap(first: dict) -> float:
    """The longest path a detour may keep (m): ``DETOUR_SLACK`` times the first path, and
    ``DETOUR_ROUTE_SLACK`` times the first's route, the shortest grid route pulled taut. The
    route is within about 1 % of the optimum, so a detour keeps the length target (1.05 x)
    even where the first path already came close to it."""
    return min(DETOUR_SLACK * first["path_length_m"],
               DETOUR_ROUTE_SLACK * first["init_length_m"])


def detour_better(candidate: dict, best: dict, first: dict) -> bool:
    """A detour's path replaces the best so far when it is at most ``detour_length_cap``
    long and has no sharp turn, or only mild ones (at most ``DETOUR_SEVERE`` times the
    limit), a gentler sharpest turn and no more sharp turns than the best. A route through
    other doors that turns at 32 deg/m where the first turned at 49 is worth keeping: a
    later round or the final pass may widen it under the limit. One that still turns at
    60 deg/m is not worth any length."""
    if not candidate.get("success"):
        return False
    if candidate["path_length_m"] > detour_length_cap(first):
        return False
    if candidate["sharp_turns"] == 0:
        return True
    sharpest = candidate["curvature_max_deg_per_m"]
    return bool(sharpest <= DETOUR_SEVERE * candidate["sharp_turn_limit_deg_per_m"]
                and sharpest < best["curvature_max_deg_per_m"]
                and candidate["sharp_turns"] <= best["sharp_turns"])


def turns_to_avoid(sharp: np.ndarray, limit_deg: float) -> np.ndarray:
    """The sharp turns (rows ``[x, y, deg/m, clearance]``) a detour round keeps away from:
    the severe ones, over ``DETOUR_SEVERE`` times the limit (``limit_deg``, deg/m), when there
    are any, else all. A mild sharp turn often lies on the route a detour should find (a
    door it must pass anyway), and polishing widens it; closing it closes that route too."""
    sharp = np.asarray(sharp, dtype=float).reshape(-1, 4)
    severe = sharp[sharp[:, 2] > DETOUR_SEVERE * limit_deg]
    return severe if len(severe) else sharp


def places_to_avoid(points: np.ndarray, start: np.ndarray, goal: np.ndarray,
                    radius: float) -> np.ndarray:
    """Sharp-turn places ``(K, 2)`` a detour can keep away from: those farther than twice the
    avoid ``radius`` from the start and the goal (a forced turn there has no way round)."""
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    far = ((np.hypot(*(points - start).T) > 2 * radius)
           & (np.hypot(*(points - goal).T) > 2 * radius))
    return points[far]
