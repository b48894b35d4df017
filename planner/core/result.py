"""A plan's result as plain data: status, path, metrics and trace.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planner.core.trace import Trace


@dataclass(frozen=True)
class PlanResult:
    """``status`` is ``success`` or ``failure`` (with ``reason``); ``path`` is ``(N, 2)``.

    A path is only ever returned with ``success``, after the independent check passed.
    """

    status: str
    reason: str | None
    path: np.ndarray
    metrics: dict
    trace: Trace

    @property
    def ok(self) -> bool:
        return self.status == "success"

    def sharp_turns_text(self) -> str:
        """``2 turns sharper than 30 deg/m, the sharpest 63 deg/m at (412, 47)``, or ``""``."""
        points = self.metrics.get("sharp_turn_points") or []
        if not points:
            return ""
        x, y, deg, _ = max(points, key=lambda p: p[2])
        n = len(points)
        return (f"{n} turn{'s' if n > 1 else ''} sharper than "
                f"{self.metrics['sharp_turn_limit_deg_per_m']:.0f} deg/m, the sharpest "
                f"{deg:.0f} deg/m at ({x:.0f}, {y:.0f})")

    def detour_text(self) -> str:
        """``2 detour rounds, round 2 kept (1.2 s)``, or ``""`` when none ran."""
        rounds = self.metrics.get("detour_rounds") or 0
        if not rounds:
            return ""
        kept = self.metrics.get("detour_kept") or 0
        verdict = f"round {kept} kept" if kept else "the first path kept"
        return (f"{rounds} detour round{'s' if rounds > 1 else ''}, {verdict} "
                f"({self.metrics.get('detour_ms', 0.0) / 1e3:.1f} s)")

    def margin_round_text(self) -> str:
        """``margin round kept: safety margin 0.31 m (42 ms)``, or ``""`` when none ran."""
        ms = self.metrics.get("margin_round_ms") or 0.0
        if not ms:
            return ""
        took = f"{ms:.0f} ms" if ms < 1e3 else f"{ms / 1e3:.1f} s"
        if self.metrics.get("margin_round"):
            margin = self.metrics["safety_margin_m"]
            return f"margin round kept: safety margin {margin:.2f} m ({took})"
        return f"margin round not kept, nothing shorter and as smooth ({took})"

    def final_pass_text(self) -> str:
        """``final smoothing pass kept (2.1 s)``, or ``""`` when none ran."""
        ms = self.metrics.get("final_pass_ms") or 0.0
        if not ms:
            return ""
        verdict = "kept" if self.metrics.get("final_pass") else "not kept, nothing better"
        return f"final smoothing pass {verdict} ({ms / 1e3:.1f} s)"

    def raw_path_text(self) -> str:
        """``simplified from the raw path: 753 m, 19 sharp turns, 78 waypoints``, or ``""``
        when no simplifier ran (``rrtconnect``: OMPL's)."""
        m = self.metrics
        if "raw_length_m" not in m:
            return ""
        return (f"simplified from the raw path: {m['raw_length_m']:.0f} m, "
                f"{m['raw_sharp_turns']} sharp turns, {m['raw_waypoints']} waypoints")

    def to_dict(self, *, include_trace: bool = True) -> dict:
        return {
            "status": self.status,
            "reason": self.reason,
            "path": np.round(self.path, 4).tolist(),
            "metrics": {k: _finite(v) for k, v in self.metrics.items()},
            "trace": self.trace.to_dict() if include_trace and self.trace.enabled else None,
        }


def _finite(value):
    """JSON has no inf/nan: report them as None."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, (np.floating, np.integer, np.bool_)):
        return _finite(value.item())
    return value
