"""Compare planners over seeds: every chosen planner runs the same problem once per seed;
the runs are aggregated into medians and spread (:func:`aggregate`, pure, tested without a
browser), drawn as viser's own uPlot strip charts (:func:`strip_chart`: each planner's runs
as dots in its own colour, the median ringed), tabled, and every run's path drawn in the
planner's colour in the scene (:class:`CompareView`), like the paper's Figures 4 and 5."""

from __future__ import annotations

import html
import math
from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import viser

from app.timing import breakdown_text
from planner.core.planners import PLANNERS, SPECS
from planner.core.planners import TITLES as PLANNER_TITLES
from planner.core.result import PlanResult

from . import budget, style

# the Compare tab's planners: the engine's, by their names and titles (planner.core.planners)
KEYS = PLANNERS
TITLES = PLANNER_TITLES
SHORT = {name: spec.short for name, spec in SPECS.items()}
# RRT* refines its path until the time limit: off by default, it makes a comparison slow
DEFAULT_CHOSEN = ("rrt-gpmp2", "gpmp2", "rrt", "rrtconnect")
DEFAULT_SEEDS = 5
DRAW_ORDER = ("gpmp2", "rrt", "rrtconnect", "rrtstar", "rrt-gpmp2")  # bottom to top
COLOURS = style.COMPARE
# (metrics key, title, unit, over every run that returned: a failed run's time was spent
# too; lengths and turns are of the paths found)
METRICS: tuple[tuple[str, str, str, bool], ...] = (
    ("total_ms", "total time", "ms", True),
    ("path_length_m", "path length", "m", False),
    ("smoothness_deg_per_m", "smoothness", "deg/m", False),
    ("sharp_turns", "sharp turns", "", False),
)

Run = tuple[int, PlanResult | None]  # (seed, result; None: the job itself failed)
LOST = "the job itself failed (the server log says why)"


@dataclass(frozen=True)
class Spread:
    """Median, quartiles and range of ``n`` values."""

    n: int
    median: float
    q1: float
    q3: float
    lo: float
    hi: float

    @classmethod
    def of(cls, values: Sequence[float]) -> Spread | None:
        v = np.asarray(values, dtype=float)
        if v.size == 0:
            return None
        q1, med, q3 = np.percentile(v, [25, 50, 75])
        return cls(int(v.size), float(med), float(q1), float(q3), float(v.min()), float(v.max()))


@dataclass(frozen=True)
class PlannerSummary:
    """One planner's runs over the seeds: how many found a path, each metric's values (sorted)
    and spread, and the run whose total time is nearest the median (for its breakdown)."""

    key: str
    runs: int
    ok: int
    values: dict[str, tuple[float, ...]]
    stats: dict[str, Spread | None]
    median_seed: int | None
    median_run: PlanResult | None
    failures: tuple[tuple[str, int], ...] = ()  # why runs found no path, most often first

    @property
    def title(self) -> str:
        return TITLES.get(self.key, self.key)

    def why_not(self) -> str:
        """Why runs found no path: ``no collision-free path (5 of 5 runs)``; ``""`` if all
        found one."""
        if self.ok == self.runs:
            return ""
        return "; ".join(f"{why} ({n} of {self.runs} run{'s' if self.runs > 1 else ''})"
                         for why, n in self.failures)  # fmt: skip


def _metric(result: PlanResult, key: str) -> float | None:
    value = result.metrics.get(key)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    return float(value) if math.isfinite(value) else None


def aggregate(runs: Mapping[str, Sequence[Run]]) -> dict[str, PlannerSummary]:
    """Each planner's ``(seed, result)`` runs as medians and spread, in ``runs``' order."""
    out: dict[str, PlannerSummary] = {}
    for key, seeded in runs.items():
        returned = [(seed, r) for seed, r in seeded if r is not None]
        values: dict[str, tuple[float, ...]] = {}
        for name, _, _, every in METRICS:
            got = (_metric(r, name) for _, r in returned if every or r.ok)
            values[name] = tuple(sorted(v for v in got if v is not None))
        stats = {name: Spread.of(v) for name, v in values.items()}
        median_seed = median_run = None
        total = stats["total_ms"]
        if total is not None:
            timed = [(s, r) for s, r in returned if _metric(r, "total_ms") is not None]
            median_seed, median_run = min(
                timed, key=lambda sr: abs(_metric(sr[1], "total_ms") - total.median))  # type: ignore[operator]
        failed = Counter(LOST if r is None else (r.reason or r.status)
                         for _, r in seeded if r is None or not r.ok)  # fmt: skip
        out[key] = PlannerSummary(key, len(seeded), sum(r.ok for _, r in returned), values,
                                  stats, median_seed, median_run,
                                  tuple(failed.most_common()))  # fmt: skip
    return out


def _fmt(v: float) -> str:
    if abs(v) >= 10 or float(v).is_integer():
        return f"{v:.0f}"
    return f"{v:.2f}" if abs(v) < 1 else f"{v:.1f}"


def spread_text(s: Spread | None, unit: str = "") -> str:
    """``812 ms (640-990)``: the median and the range; ``-`` for no values."""
    if s is None:
        return "-"
    unit = f" {unit}" if unit else ""
    if s.lo == s.hi:
        return f"{_fmt(s.median)}{unit}"
    return f"{_fmt(s.median)}{unit} ({_fmt(s.lo)}-{_fmt(s.hi)})"


def _md(text: str) -> str:
    """``text`` safe in markdown: RRT*'s star is no emphasis."""
    return text.replace("*", "\\*")


# cells padded 4 px each side (the columns 8 px apart: ranges touched before), ranges never
# broken at their dash, the headers over three short lines: six columns fit the panel
CELL = "padding:3px 4px;text-align:right;white-space:nowrap;vertical-align:top"
HEAD = ("padding:2px 4px;text-align:right;vertical-align:bottom;font-weight:600;"
        "border-bottom:1px solid #bbb;line-height:1.2")
HEADERS = {"total_ms": "total<br>time<br>(ms)", "path_length_m": "path<br>length<br>(m)",
           "smoothness_deg_per_m": "smooth&shy;ness<br>(deg/m)",
           "sharp_turns": "sharp<br>turns"}


def table_html(summaries: Mapping[str, PlannerSummary]) -> str:
    """The comparison as a table, a planner a row: each metric's median (bold) and its
    range under it, in columns padded apart; a planner whose runs found no path gets a line
    saying why under its row."""
    head = "".join(f'<th style="{HEAD}">{HEADERS.get(name, title)}</th>'
                   for name, title, _, _ in METRICS)  # fmt: skip
    rows = [f'<tr><th style="{HEAD};text-align:left">planner</th><th style="{HEAD}">paths'
            f"</th>{head}</tr>"]
    for s in summaries.values():
        colour = "#c62828" if not s.ok else ("#8a4b00" if s.ok < s.runs else "inherit")
        cells = "".join(f'<td style="{CELL}">{spread_html(s.stats[name])}</td>'
                        for name, *_ in METRICS)  # fmt: skip
        name = html.escape(SHORT.get(s.key, s.key))
        rows.append(f'<tr style="border-top:1px solid #e4e4e4"><td style="{CELL};'
                    f'text-align:left;font-weight:600">{name}</td><td style="{CELL};'
                    f'color:{colour}">{s.ok}/{s.runs}</td>{cells}</tr>')
        if s.why_not():
            rows.append(f'<tr><td colspan="{2 + len(METRICS)}" style="padding:0 7px 4px;'
                        f'font-size:11px;color:{colour}">no path: '
                        f"{html.escape(s.why_not())}</td></tr>")
    return ('<table class="compare-table" style="border-collapse:collapse;width:100%;'
            'font-size:11.5px;line-height:1.35">' + "".join(rows) + "</table>")


def spread_html(s: Spread | None) -> str:
    """A table cell: the median in bold, the range under it."""
    if s is None:
        return "-"
    if s.lo == s.hi:
        return f"<b>{_fmt(s.median)}</b>"
    return (f"<b>{_fmt(s.median)}</b><br><span style=\"color:#555\">{_fmt(s.lo)}"
            f"\u2013{_fmt(s.hi)}</span>")


def breakdown_markdown(summaries: Mapping[str, PlannerSummary]) -> str:
    """Under the table: each planner's median run's time in parts that add up to its total."""
    out = ["Median (bold) and range over the seeds; time over every run, the rest over "
           "the paths found. The run nearest each median time, in parts:"]  # fmt: skip
    for s in summaries.values():
        if s.median_run is not None:
            out.append(f"- **{_md(s.title)}**, seed {s.median_seed}: "
                       f"{breakdown_text(s.median_run.metrics)}")  # fmt: skip
    return "\n".join(out)


def banner(summaries: Mapping[str, PlannerSummary]) -> tuple[str, str]:
    """The status line (the same medians as the table and charts, and why a planner found
    no path) and its kind: ``ok`` (every run found a path), ``partial`` (some planners found
    paths), ``error`` (none did)."""
    seeds = max((s.runs for s in summaries.values()), default=0)
    parts = []
    for s in summaries.values():
        part = (f"{SHORT.get(s.key, s.key)} {s.ok}/{s.runs} paths, median "
                f"{spread_text(s.stats['total_ms'], 'ms').split(' (')[0]}")
        if not s.ok and s.failures:
            part += f" (no path: {s.failures[0][0]})"
        parts.append(part)
    found = sum(s.ok > 0 for s in summaries.values())
    if all(s.ok == s.runs for s in summaries.values()):
        kind, lead = "ok", ""
    elif found:
        kind, lead = "partial", f"{found} of {len(summaries)} planners found paths; "
    else:
        kind, lead = "error", "no planner found a path; "
    return f"compared over {seeds} seed(s): {lead}" + " | ".join(parts), kind


RIGHT_ROOM_PER_CHAR = 0.075  # x units a tilted tick name's letter needs to the right


@dataclass(frozen=True)
class Chart:
    """A uPlot strip chart's arguments for ``gui.add_uplot`` (or its handle's props)."""

    data: tuple[np.ndarray, ...]
    series: tuple[dict, ...]
    scales: dict
    axes: tuple[dict, ...]
    title: str


def strip_chart(summaries: Mapping[str, PlannerSummary], metric: str) -> Chart:
    """One metric as a strip chart: planner ``p`` at x = ``p``, its runs' values sorted from
    left to right within ``p +- 0.25`` (dots in its colour: their height range is the spread)
    and its median ringed in black at x = ``p``.

    uPlot draws over NaN as if the point were not there, so each planner series has values
    only in its own slot and no line (a transparent stroke), only dots."""
    keys = list(summaries)
    title, unit = next((t, u) for name, t, u, _ in METRICS if name == metric)
    cells: dict[float, dict[int, float]] = {}  # x -> series column -> value
    for p, key in enumerate(keys):
        vals = summaries[key].values[metric]
        n = len(vals)
        for k, v in enumerate(vals):
            x = round(p + (0.0 if n == 1 else 0.5 * (k / (n - 1) - 0.5)), 6)
            cells.setdefault(x, {})[p + 1] = v
        stat = summaries[key].stats[metric]
        if stat is not None:
            cells.setdefault(float(p), {})[len(keys) + 1] = stat.median
    xs = sorted(cells) or [0.0]
    data = [np.asarray(xs, dtype=float)]
    for col in range(1, len(keys) + 2):
        data.append(np.array([cells.get(x, {}).get(col, np.nan) for x in xs], dtype=float))
    series: list[dict] = [{"label": "planner"}]
    for key in keys:
        colour = style.hex_colour(COLOURS.get(key, style.FINAL))
        series.append({"label": TITLES.get(key, key), "stroke": "rgba(0,0,0,0)", "width": 0.5,
                       "points": {"show": True, "size": 9, "fill": colour, "stroke": colour}})
    series.append({"label": "median", "stroke": "rgba(0,0,0,0)", "width": 0.5,
                   "points": {"show": True, "size": 17, "width": 2.5, "stroke": "#111111",
                              "fill": "rgba(0,0,0,0)"}})  # fmt: skip
    finite = np.concatenate([d[np.isfinite(d)] for d in data[1:]] or [np.zeros(0)])
    lo, hi = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
    pad = 0.1 * (hi - lo) if hi > lo else 0.1 * abs(hi) or 1.0
    y_lo = 0.0 if lo - pad < 0 or lo < 0.3 * hi else lo - pad
    many = len(keys) > 3  # five names side by side overlap in the panel: tilted
    names = tuple(SHORT.get(k, k) for k in keys)
    # a tilted name hangs right of its tick: room for the last one inside the chart
    right = len(keys) - 0.4 + (RIGHT_ROOM_PER_CHAR * max(map(len, names)) if many else 0.0)
    scales = {"x": {"range": (-0.6, right)}, "y": {"range": (y_lo, hi + pad)}}
    axes = ({"splits": tuple(float(p) for p in range(len(keys))),
             "values": names, "size": 62 if many else 30,
             **({"rotate": -30} if many else {})},
            {"label": unit or "count", "size": 50})  # fmt: skip
    return Chart(tuple(data), tuple(series), scales, axes, f"{title}" + (f" ({unit})" if unit
                                                                         else ""))


def legend_html(keys: Sequence[str]) -> str:
    """The compared planners' colours, as in the scene's paths and the charts' dots."""
    entries = tuple((TITLES.get(k, k), COLOURS.get(k, style.FINAL)) for k in keys)
    return style.legend_html(entries + (("median (ringed)", (17, 17, 17)),))


class CompareView:
    """Every compared run's path in its planner's colour: a planner's median run (the one
    its table row breaks down) drawn in full, its other runs thin and lighter (with
    ``budget.THINNING`` off, every run in full), each planner in two line sets under its
    legend group (``app.scene.layers``). ``on_layers(keys)``: the legend's layers drawn."""

    def __init__(self, scene: viser.SceneApi, *,
                 on_layers: Callable[[set[str]], None] | None = None) -> None:
        self.on_layers = on_layers
        # GPMP2 alone and RRT-GPMP2 often find the same path: GPMP2's drawn wide and lowest,
        # RRT-GPMP2's on top, so a shared path shows orange inside teal
        self.paths = {
            key: scene.add_line_segments(
                f"/compare/{key}/median", style.EMPTY_SEGMENTS, COLOURS[key],
                thickness=8.0 if key == "gpmp2" else 3.5, thickness_units="screen",
                visible=False,
            )
            for key in DRAW_ORDER
        }
        self.others = {
            key: scene.add_line_segments(
                f"/compare/{key}/others", style.EMPTY_SEGMENTS, COLOURS[key],
                thickness=1.5, thickness_units="screen", visible=False,
            )
            for key in DRAW_ORDER
        }

    def show(self, runs: Mapping[str, Sequence[Run]],
             medians: Mapping[str, int | None] | None = None) -> None:
        """Draw ``runs``; ``medians``: each planner's median seed (default: the run nearest
        the median total time, as :func:`aggregate` picks it)."""
        if medians is None:
            medians = {k: s.median_seed for k, s in aggregate(runs).items()}
        drawn: set[str] = set()
        for k, key in enumerate(self.paths):
            z = style.Z_COMPARE + 0.01 * k
            found = [(seed, r) for seed, r in runs.get(key, ()) if r is not None and r.ok]
            best = [r for seed, r in found if seed == medians.get(key)] or \
                [r for _, r in found[:1]]
            rest = [r for _, r in found if all(r is not b for b in best)]
            if not budget.THINNING:  # every run in full, as before issue 31
                best, rest = best + rest, []
            for handle, chosen, colour in ((self.paths[key], best, COLOURS[key]),
                                           (self.others[key], rest,
                                            style.faded(COLOURS[key], 0.6))):
                if not chosen:
                    handle.visible = False
                    continue
                handle.points = np.concatenate([style.polyline_segments(r.path, z)
                                                for r in chosen])  # fmt: skip
                handle.colors = np.array(colour, np.uint8)
                handle.visible = True
            if found:
                drawn.add(f"compare:{key}")
        if self.on_layers is not None:
            self.on_layers(drawn)

    def hide(self) -> None:
        for handle in (*self.paths.values(), *self.others.values()):
            handle.visible = False
        if self.on_layers is not None:
            self.on_layers(set())
