"""Shared test helpers: an independent brute-force clearance model of a maze."""

from __future__ import annotations

import numpy as np
import pytest


def wall_squares(maze) -> np.ndarray:
    """``(K, 4)`` boxes ``x0, y0, x1, y1`` of every wall cell, straight from the text grid."""
    rows, cols = np.nonzero(maze.blocked)
    res = maze.resolution
    x0 = cols * res
    y0 = (maze.height - 1 - rows) * res
    return np.stack([x0, y0, x0 + res, y0 + res], axis=1).astype(float)


def brute_clearance(maze, points, margin: float | None = None, chunk: int = 256) -> np.ndarray:
    """Distance from each point to the nearest wall square or to the outside of the map.

    Brute force: every wall square (or, with ``margin``, every square within ``margin`` of a
    chunk's bounding box, which gives exactly ``min(clearance, margin)``) against every point.
    Points outside the map get 0.
    """
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    squares = wall_squares(maze)
    w, h = maze.extent
    border = np.minimum.reduce([p[:, 0], w - p[:, 0], p[:, 1], h - p[:, 1]])
    out = np.maximum(border, 0.0)
    if margin is not None:
        out = np.minimum(out, margin)
    for k in range(0, len(p), chunk):
        q = p[k : k + chunk]
        sq = squares
        if margin is not None:
            lo = q.min(axis=0) - margin
            hi = q.max(axis=0) + margin
            keep = (sq[:, 2] >= lo[0]) & (sq[:, 0] <= hi[0]) & (sq[:, 3] >= lo[1])
            keep &= sq[:, 1] <= hi[1]
            sq = sq[keep]
        if not len(sq):
            continue
        qx, qy = q[:, None, 0], q[:, None, 1]
        dx = np.maximum(np.maximum(sq[None, :, 0] - qx, qx - sq[None, :, 2]), 0.0)
        dy = np.maximum(np.maximum(sq[None, :, 1] - qy, qy - sq[None, :, 3]), 0.0)
        out[k : k + chunk] = np.minimum(out[k : k + chunk], np.hypot(dx, dy).min(axis=1))
    return out


def sample_polyline(path, spacing: float) -> np.ndarray:
    """Points along a polyline at most ``spacing`` apart (vertices included), built here."""
    path = np.asarray(path, dtype=float).reshape(-1, 2)
    pieces = [path[:1]]
    for a, b in zip(path[:-1], path[1:], strict=True):
        n = max(int(np.ceil(np.hypot(*(b - a)) / spacing)), 1)
        t = np.arange(1, n + 1)[:, None] / n
        pieces.append(a * (1 - t) + b * t)
    return np.vstack(pieces)


def brute_path_clearance(maze, path, radius: float, spacing: float = 0.05) -> float:
    """Smallest brute-force clearance along a path sampled ``spacing`` apart (capped)."""
    pts = sample_polyline(path, spacing)
    margin = radius + 2.0 * maze.resolution
    return float(brute_clearance(maze, pts, margin=margin).min())


@pytest.fixture
def brute():
    """The brute-force helpers, as a namespace."""

    class Brute:
        clearance = staticmethod(brute_clearance)
        path_clearance = staticmethod(brute_path_clearance)
        sample = staticmethod(sample_polyline)
        squares = staticmethod(wall_squares)

    return Brute


def usv_demo_under_way(path) -> tuple:
    """A re-plan under way on usv-demo: ``(maze, changed, here, rest, heading_deg)``, the
    maze with a 12 x 12 m block halfway along ``path``, the boat a fifth of the way along
    heading along it (degrees), and the rest of the path from there."""
    from planner.usv.replan import paint_rectangle
    from planner.world.maze import bundled_maze_path, load_maze

    path = np.asarray(path, dtype=float)
    maze = load_maze(bundled_maze_path("usv-demo"))
    c = path[len(path) // 2]
    changed = paint_rectangle(maze, (c[0] - 6, c[1] - 6, c[0] + 6, c[1] + 6))
    k = len(path) // 5
    d = path[k + 3] - path[k]
    heading_deg = float(np.degrees(np.arctan2(d[1], d[0])))
    return maze, changed, path[k], path[k:], heading_deg


@pytest.fixture
def under_way():
    """:func:`usv_demo_under_way`, for the API and CLI warm re-plan tests."""
    return usv_demo_under_way

