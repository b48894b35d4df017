"""RRT-GPMP2 against RRT global on the same problem: both paths in the scene and the paper's
metrics (time per stage, path length, smoothness) as a bar chart, like its Figures 4 and 5."""

from __future__ import annotations

import io
import logging

import numpy as np
import viser

from planner.problem import PlanResult

from . import style

log = logging.getLogger(__name__)

PLANNERS = ("rrt-gpmp2", "rrt")
TITLES = {"rrt-gpmp2": "RRT-GPMP2", "rrt": "RRT global", "gpmp2": "GPMP2"}
COLOURS = {"rrt-gpmp2": style.GPMP2, "rrt": style.RRT, "gpmp2": style.SMOOTHING}
STAGES = (("gpmp2_ms", "GPMP2", style.GPMP2), ("rrt_ms", "RRT", style.TREE),
          ("smoothing_ms", "smoothing", style.SMOOTHING))  # fmt: skip


def _m(result: PlanResult | None, key: str) -> float:
    if result is None:
        return 0.0
    value = result.metrics.get(key)
    return float(value) if isinstance(value, (int, float)) and np.isfinite(value) else 0.0


def chart_png(results: dict[str, PlanResult | None], *, width_px: int = 640) -> np.ndarray:
    """Three bar panels (stage times stacked, path length, smoothness) as an RGB array."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure
    from PIL import Image

    names = list(results)
    labels = [TITLES.get(n, n) for n in names]
    fig = Figure(figsize=(width_px / 100, 2.6), dpi=100)
    axes = fig.subplots(1, 3)
    x = np.arange(len(names))
    bottom = np.zeros(len(names))
    for key, label, colour in STAGES:
        values = np.array([_m(results[n], key) for n in names])
        axes[0].bar(x, values, bottom=bottom, color=style.hex_colour(colour), label=label)
        bottom += values
    axes[0].set_title("time per stage (ms)", fontsize=9)
    axes[0].legend(fontsize=7, frameon=False)
    for ax, key, title in (
        (axes[1], "path_length_m", "path length (m)"),
        (axes[2], "smoothness_deg_per_m", "smoothness (deg/m)"),
    ):
        values = [_m(results[n], key) for n in names]
        colours = [style.hex_colour(COLOURS.get(n, style.FINAL)) for n in names]
        ax.bar(x, values, color=colours)
        ax.set_title(title, fontsize=9)
        for xi, v, n in zip(x, values, names, strict=True):
            r = results[n]
            text = f"{v:.0f}" if v >= 10 else f"{v:.2f}"
            ax.text(xi, v, text if r is not None and r.ok else "failed", ha="center",
                    va="bottom", fontsize=7)
    for ax in axes:
        ax.set_xticks(x, labels, fontsize=7)
        ax.tick_params(axis="y", labelsize=7)
        ax.spines[["top", "right"]].set_visible(False)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return np.asarray(Image.open(io.BytesIO(buf.getvalue())).convert("RGB"))


def metrics_markdown(results: dict[str, PlanResult | None]) -> str:
    """The comparison as a markdown table."""
    rows = [
        ("status", lambda r: r.status),
        ("GPMP2 (ms)", lambda r: f"{_m(r, 'gpmp2_ms'):.0f}"),
        ("RRT (ms)", lambda r: f"{_m(r, 'rrt_ms'):.0f}"),
        ("smoothing (ms)", lambda r: f"{_m(r, 'smoothing_ms'):.0f}"),
        ("paper total (ms)", lambda r: f"{_m(r, 'paper_total_ms'):.0f}"),
        ("length (m)", lambda r: f"{_m(r, 'path_length_m'):.1f}" if r.ok else "-"),
        ("smoothness (deg/m)", lambda r: f"{_m(r, 'smoothness_deg_per_m'):.2f}" if r.ok else "-"),
        ("max turn (deg)", lambda r: f"{_m(r, 'max_turn_deg'):.0f}" if r.ok else "-"),
        ("curvature max (deg/m)",
         lambda r: f"{_m(r, 'curvature_max_deg_per_m'):.0f}" if r.ok else "-"),
        ("sharp turns", lambda r: f"{_m(r, 'sharp_turns'):.0f}" if r.ok else "-"),
    ]
    names = list(results)
    out = ["| | " + " | ".join(TITLES.get(n, n) for n in names) + " |",
           "|---|" + "---|" * len(names)]  # fmt: skip
    for title, get in rows:
        cells = ["error" if results[n] is None else get(results[n]) for n in names]
        out.append(f"| {title} | " + " | ".join(cells) + " |")
    return "\n".join(out)


class CompareView:
    """The compared planners' final paths, one line-segments handle each."""

    def __init__(self, scene: viser.SceneApi) -> None:
        self.paths = {
            name: scene.add_line_segments(
                f"/compare/{name}", style.EMPTY_SEGMENTS, COLOURS[name], thickness=3.5,
                thickness_units="screen", visible=False,
            )
            for name in PLANNERS
        }

    def show(self, results: dict[str, PlanResult | None]) -> None:
        for k, (name, handle) in enumerate(self.paths.items()):
            r = results.get(name)
            if r is None or not r.ok:
                handle.visible = False
                continue
            handle.points = style.polyline_segments(r.path, style.Z_COMPARE + 0.01 * k)
            handle.visible = True

    def hide(self) -> None:
        for handle in self.paths.values():
            handle.visible = False
