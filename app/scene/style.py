"""Colours (the paper's), line widths and drawing heights shared by the scene's views."""

from __future__ import annotations

import numpy as np

Rgb = tuple[int, int, int]

# The paper's colours: start green, goal red, GPMP2 purple, collision parts red,
# RRT tree cyan, RRT path blue. The rest are this app's additions.
START: Rgb = (0, 170, 60)
GOAL: Rgb = (220, 30, 30)
INITIAL: Rgb = (150, 150, 150)
GPMP2: Rgb = (140, 40, 200)
PART: Rgb = (235, 20, 20)
TREE: Rgb = (0, 190, 215)
TREE_DONE: Rgb = (150, 222, 234)  # a tree whose part has its local path: faded
RRT: Rgb = (25, 70, 235)
SPLICED: Rgb = (40, 40, 40)
SMOOTHING: Rgb = (235, 90, 210)
FINAL: Rgb = (255, 140, 0)
WAKE: Rgb = (0, 150, 90)
REFUSED: Rgb = (90, 90, 90)
WALL: Rgb = (38, 42, 50)
FREE: Rgb = (246, 246, 240)
GRID: Rgb = (205, 210, 220)
BRUSH: Rgb = (255, 120, 0)
SHARP: Rgb = (200, 0, 40)
AVOIDED: Rgb = (165, 115, 65)  # places a detour round keeps away from, closed like walls
REPLANNED: Rgb = (0, 170, 170)  # the path the sailing boat re-planned under way
# a chart (planner.world.charts.picture draws its colours): the legend's chart layers
CHART: Rgb = (222, 200, 150)  # its land
CHART_HAZARDS: Rgb = (170, 0, 170)  # its hazard points
CHART_EDGE: Rgb = (60, 60, 60)  # its coverage edge
NOT_FOR_NAVIGATION: Rgb = (198, 40, 40)

# The compared planners' paths (Compare tab): colour-blind-safe hues (Okabe-Ito), none of
# them the GPMP2 path's purple, the local re-plan's blue, the goal's red or the start's green.
COMPARE: dict[str, Rgb] = {
    "rrt-gpmp2": (230, 159, 0),  # orange
    "gpmp2": (0, 110, 140),  # teal
    "rrt": (86, 180, 233),  # sky blue
    "rrtconnect": (128, 128, 0),  # olive
    "rrtstar": (120, 70, 30),  # brown
}

# Heights above the maze plane (z = 0), so later layers draw on top.
Z_CHART = 0.01  # a chart's picture, over the (hidden) raster's tiles
Z_GRID = 0.05
Z_CHART_EDGE = 0.12
Z_CHART_POINTS = 0.15
Z_AVOIDED = 0.1
Z_TREE = 0.2
Z_INITIAL = 0.3
Z_GPMP2 = 0.4
Z_PART = 0.5
Z_RRT = 0.6
Z_SPLICED = 0.7
Z_SMOOTHING = 0.8
Z_FINAL = 0.9
Z_SHARP = 0.92
Z_COMPARE = 0.95
Z_WAKE = 1.0
Z_MARKER = 1.2
Z_BOAT = 1.5

def faded(rgb: Rgb, keep: float = 0.3) -> Rgb:
    """``rgb`` mixed into the floor colour, ``keep`` of it left: a stale path's colour."""
    return tuple(int(round(keep * c + (1 - keep) * f)) for c, f in zip(rgb, FREE, strict=True))  # type: ignore[return-value]


LEFT: Rgb = faded(FINAL, 0.45)  # the path the sailing boat left, as it fades


def hex_colour(rgb: Rgb) -> str:
    return "#{:02x}{:02x}{:02x}".format(*rgb)


def legend_html(entries: tuple[tuple[str, Rgb], ...]) -> str:
    """A compact two-column legend with colour swatches."""
    items = "".join(
        f'<div style="display:flex;align-items:center;gap:6px">'
        f'<span style="display:inline-block;width:18px;height:5px;border-radius:2px;'
        f'background:{hex_colour(rgb)}"></span><span>{label}</span></div>'
        for label, rgb in entries
    )
    return (
        '<div style="display:grid;grid-template-columns:1fr 1fr;gap:2px 10px;'
        f'font-size:12px;line-height:1.5;padding:2px 4px">{items}</div>'
    )


def polyline_segments(points: np.ndarray, z: float, *, dashed: bool = False) -> np.ndarray:
    """``(N, 2)`` world points to ``(N - 1, 2, 3)`` segments at height ``z``."""
    p = np.asarray(points, dtype=np.float32).reshape(-1, 2)
    if len(p) < 2:
        return np.zeros((0, 2, 3), dtype=np.float32)
    seg = np.empty((len(p) - 1, 2, 3), dtype=np.float32)
    seg[:, 0, :2] = p[:-1]
    seg[:, 1, :2] = p[1:]
    seg[:, :, 2] = z
    if dashed:
        seg = seg[::2]
    return seg


def tree_segments(vertices: np.ndarray, parents: np.ndarray, count: int, z: float) -> np.ndarray:
    """The first ``count`` vertices' edges to their parents, in insertion order."""
    v = np.asarray(vertices, dtype=np.float32).reshape(-1, 2)[:count]
    par = np.asarray(parents, dtype=np.int64).reshape(-1)[:count]
    keep = par >= 0
    child, parent = v[keep], np.asarray(vertices, dtype=np.float32).reshape(-1, 2)[par[keep]]
    seg = np.empty((len(child), 2, 3), dtype=np.float32)
    seg[:, 0, :2] = parent
    seg[:, 1, :2] = child
    seg[:, :, 2] = z
    return seg


EMPTY_SEGMENTS = np.zeros((1, 2, 3), dtype=np.float32)


def or_placeholder(segments: np.ndarray) -> np.ndarray:
    """viser wants at least one segment: a degenerate one stands in for none."""
    return segments if len(segments) else EMPTY_SEGMENTS
