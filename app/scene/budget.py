"""How much the scene draws at most, so a laptop without a GPU (software WebGL) keeps up
(issue 31: an RRT* tree of 10 s of growth froze such a page for 14 s, sailing made a paint
stroke take 25 s).

- RRT trees: at most ``MAX_TREE_SEGMENTS`` edges drawn at once, all trees together (a
  tree over its share is thinned to every k-th edge in insertion order: its spread and
  density stay, and the step label and the legend say how many are drawn), growing over at
  most ``TREE_GROWTH_STEPS`` replay steps;
- the boat's wake: sent in pieces of ``WAKE_PIECE`` states that are never sent again (only
  the piece being sailed is resent each frame), and the Sail tab's text at most
  ``SAIL_TEXT_HZ`` times a second of replay;
- compared paths: each planner's median run drawn in full, its other runs thin;
- a chart: one picture of at most ``CHART_MAX_PX`` pixels a side (a PNG of ~100-250 kB),
  at most ``CHART_MAX_POINTS`` hazard points and ``CHART_MAX_EDGE_SEGMENTS`` segments of
  its coverage edge (more are thinned to every k-th), sent once per window and vessel.

``THINNING = False`` draws everything as before issue 31 (bench/bench_scene_volume.py's
``--no-thinning``, to measure the difference side by side). Read at the time of drawing.
"""

from __future__ import annotations

import math

THINNING = True
MAX_TREE_SEGMENTS = 4000  # RRT tree edges drawn at once, every tree together
MIN_TREE_SHARE = 400  # a tree's share of them, however many trees are drawn
TREE_GROWTH_STEPS = 8  # a tree grows over at most this many replay steps (25 unthinned)
UNTHINNED_GROWTH_STEPS = 25
WAKE_PIECE = 120  # boat states per wake piece sent once
SAIL_TEXT_HZ = 4.0  # Sail tab text updates per second of replay
CHART_MAX_PX = 2048  # a chart picture's longer side
CHART_MAX_POINTS = 3000  # hazard points drawn
CHART_MAX_EDGE_SEGMENTS = 2000  # coverage edge segments drawn


def tree_share(n_trees: int) -> int | None:
    """The edges one of ``n_trees`` trees drawn at once may show (``None``: all)."""
    if not THINNING:
        return None
    return max(MIN_TREE_SHARE, MAX_TREE_SEGMENTS // max(1, n_trees))


def tree_stride(edges: int, share: int | None) -> int:
    """Draw every ``k``-th of a tree's ``edges`` to keep within ``share``."""
    if share is None or edges <= share:
        return 1
    return int(math.ceil(edges / share))


def growth_steps() -> int:
    return TREE_GROWTH_STEPS if THINNING else UNTHINNED_GROWTH_STEPS
