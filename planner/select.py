"""One score for every candidate path, and the route variations a plan tries after the first.

A plan solves one candidate route after another (``pipeline``): the geodesic route, then,
where the first path asks for it, the same route at a smaller safety margin, routes that
keep away from its sharp turns (detours), and a last pass from the best path so far. Every
candidate is judged by ``Score``: one comparison of typed metrics, the same for all.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .problem import PlanResult
from .tuning import TUNING, Tuning

__all__ = ["TUNING", "Score", "Tuning", "length_cap", "places_to_avoid", "squeezed",
           "turns_to_avoid"]




@dataclass(frozen=True)
class Score:
    """What a candidate is judged by: whether it verified, its sharp turns, its sharpest
    turn (deg/m) and its length (m)."""

    ok: bool
    sharp_turns: int = 0
    sharpest: float = 0.0
    length: float = float("inf")

    @classmethod
    def of(cls, result: PlanResult) -> Score:
        if not result.ok:
            return cls(False)
        m = result.metrics
        return cls(True, int(m["sharp_turns"]), float(m["curvature_max_deg_per_m"]),
                   float(m["path_length_m"]))

    def key(self) -> tuple:
        """Fewer sharp turns first; among paths with some, the gentler sharpest; then the
        shorter."""
        return (self.sharp_turns, self.sharpest if self.sharp_turns else 0.0, self.length)

    def beats(self, other: Score | None, cap: float = float("inf")) -> bool:
        """Whether this candidate replaces ``other`` (the best so far): it verified, is no
        longer than ``cap`` (m) and ranks before it by ``key``."""
        if not self.ok or self.length > cap:
            return False
        return other is None or not other.ok or self.key() < other.key()

    @property
    def done(self) -> bool:
        """Nothing more to look for: a verified path without a sharp turn."""
        return self.ok and self.sharp_turns == 0


def length_cap(first: PlanResult, tuning: Tuning = TUNING) -> float:
    """The longest path a later candidate may replace a path with (m)."""
    m = first.metrics
    return min(tuning.length_slack * m["path_length_m"],
               tuning.route_slack * m.get("init_length_m", float("inf")))


def squeezed(first: PlanResult, radius: float, tuning: Tuning = TUNING) -> bool:
    """The first route kept the automatic margin (no closer to the walls than the radius
    plus the smaller margin) and is over ``margin_squeeze`` x the path: in corridors a few
    robot widths wide it runs on the centre lines, and GPMP2 pulls the path only part of the
    way back. A route found at the radius (a door leaves no room) is not squeezed."""
    m = first.metrics
    if not first.ok:
        return False
    kept = m["init_clearance_m"] > radius + tuning.margin_factor * m["safety_margin_m"]
    return bool(kept and m["init_length_m"] > tuning.margin_squeeze * m["path_length_m"])


def turns_to_avoid(sharp: np.ndarray, limit_deg: float, tuning: Tuning = TUNING) -> np.ndarray:
    """The sharp turns (rows ``[x, y, deg/m, clearance]``) a detour keeps away from: the
    severe ones when there are any, else all."""
    sharp = np.asarray(sharp, dtype=float).reshape(-1, 4)
    severe = sharp[sharp[:, 2] > tuning.detour_severe * limit_deg]
    return severe if len(severe) else sharp


def places_to_avoid(points: np.ndarray, start: np.ndarray, goal: np.ndarray,
                    radius: float) -> np.ndarray:
    """Sharp-turn places ``(K, 2)`` a detour can keep away from: those farther than twice the
    avoid ``radius`` from the start and the goal (a forced turn there has no way round)."""
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    far = ((np.hypot(*(points - start).T) > 2 * radius)
           & (np.hypot(*(points - goal).T) > 2 * radius))
    return points[far]
