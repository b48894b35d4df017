"""A plan's time in parts that add up, as the scene and the CLI show it.

The engine reports ``metrics["time_breakdown_ms"]`` (``planner.pipeline.time_breakdown``):
World / SDF, initial route, GPMP2, RRT, smoothing, verify and other, summing to
``metrics["total_ms"]``. Rounded one by one, the parts of a 2127 ms plan can show 2126 or
2128 ms; :func:`rounded_parts` rounds them so the shown numbers still add up.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

PARTS: tuple[tuple[str, str], ...] = (
    ("world", "World/SDF"), ("route", "route"), ("gpmp2", "GPMP2"), ("rrt", "RRT"),
    ("smoothing", "smoothing"), ("verify", "verify"), ("other", "other"),
)  # fmt: skip


def breakdown(metrics: Mapping) -> dict[str, float] | None:
    """The engine's breakdown (ms), or one made from ``total_ms`` for a result without it
    (an engine failure's); ``None`` without a total."""
    total = metrics.get("total_ms")
    if not isinstance(total, (int, float)) or not math.isfinite(total):
        return None
    parts = metrics.get("time_breakdown_ms")
    if not isinstance(parts, Mapping):
        from planner.pipeline import time_breakdown

        parts = time_breakdown(dict(metrics))
    return {key: float(parts.get(key, 0.0) or 0.0) for key, _ in PARTS}


def rounded_parts(parts: Mapping[str, float], decimals: int = 0) -> tuple[dict[str, float], float]:
    """``parts`` rounded to ``decimals`` so that they sum exactly to their rounded total
    (largest remainder: the parts rounded down, the units left over go to the parts that
    lost most)."""
    scale = 10**decimals
    total = round(sum(parts.values()) * scale)
    floors = {k: math.floor(v * scale) for k, v in parts.items()}
    left = total - sum(floors.values())
    order = sorted(parts, key=lambda k: floors[k] - parts[k] * scale)  # biggest remainder first
    for k in order[: max(left, 0)]:
        floors[k] += 1
    return {k: v / scale for k, v in floors.items()}, total / scale


def breakdown_text(metrics: Mapping, *, decimals: int = 0, sep: str = " + ") -> str:
    """``total 2127 ms = World/SDF 1840 + route 35 + GPMP2 71 + ...``: every part, the shown
    numbers adding up to the shown total; ``""`` without a total."""
    parts = breakdown(metrics)
    if parts is None:
        return ""
    shown, total = rounded_parts(parts, decimals)
    body = sep.join(f"{label} {shown[key]:.{decimals}f}" for key, label in PARTS)
    return f"total {total:.{decimals}f} ms = {body}"
