"""The work a problem implies, sized before anything of that size is allocated.

Every table the engine builds for a robot radius covers the map padded by the radius's reach
in cells on each side (``k = ceil(radius / resolution) + 1``): the clearance checker's bounds,
the World's tables, the exact window round a point near a wall (``(2k + 1)^2`` cells). A
one-cell maze at 1 mm per cell with a 10 m radius asked for 400 M padded cells (20 GB). The
collision checks along a path sample it every ``resolution / 20``: a 2-point path 10 km long
at 1 m per cell is 200 k samples, at 1 mm 200 M. One budget, checked by every entry point
(``plan``, the checkers and the World themselves, the API's store, export and simulate, the
scene's upload, the CLI), turns such a request into a ``BudgetError`` naming the field, at
once, whatever the caller.

Only numpy here: the API imports it without loading the engines.
"""

from __future__ import annotations

import math

import numpy as np

from planner.core.errors import BudgetError
from planner.world.maze import MAX_CELLS

MAX_WORK_CELLS = 4 * MAX_CELLS  # the map padded by the robot's reach, cells (~45 B each)
MAX_REACH_CELLS = 500  # the robot radius (plus margin) in cells: its exact window is (2k+1)^2
MAX_PATH_SAMPLES = 4_000_000  # points a path's collision check samples (16 B each, x ~8)
SAMPLES_PER_CELL = 20  # the checker's default step is resolution / 20


def reach_cells(radius: float, resolution: float) -> int:
    """``k``: how many cells a table for ``radius`` pads the map by on each side."""
    return int(math.ceil(float(radius) / float(resolution))) + 1


def padded_cells(width: int, height: int, resolution: float, radius: float) -> int:
    """Cells of a ``width`` x ``height`` map padded by the reach of ``radius``."""
    k = reach_cells(radius, resolution)
    return (int(width) + 2 * k) * (int(height) + 2 * k)


def check_radius(width: int, height: int, resolution: float, radius: float, *,
                 field: str = "robot_radius", margin: float | None = None,
                 margin_field: str = "safety_margin", whole: bool = True) -> None:
    """A ``BudgetError`` unless a robot of ``radius`` (plus ``margin``) fits the map and its
    tables fit the budget (``whole=False``: only their reach, the map is never whole).

    - No point of the map is farther than half its shorter side from its edges, so a larger
      radius has no problem to solve (and built clearance tables of 0.5 GB before the start
      was found too close to a wall).
    - The reach in cells and the padded map stay within ``MAX_REACH_CELLS`` and
      ``MAX_WORK_CELLS``.
    """
    radius = float(radius)
    if not (math.isfinite(radius) and radius >= 0):
        raise BudgetError(field, "must be a finite number >= 0")
    w_m, h_m = width * resolution, height * resolution
    fits = 0.5 * min(w_m, h_m)
    if radius > fits:
        raise BudgetError(field, f"{radius:g} m: no point of the {w_m:g} x {h_m:g} m map is "
                          "that far from its edges")
    total, name = radius, field
    if margin is not None:
        total = radius + float(margin)
        if total > fits:
            raise BudgetError(margin_field, f"{margin:g} m beyond the robot radius of "
                              f"{radius:g} m: no point of the {w_m:g} x {h_m:g} m map is that "
                              "far from its edges")
        name = margin_field if margin else field
    if whole:
        check_tables(width, height, resolution, total, field=name)
    else:
        check_reach(total, resolution, field=name)


def check_reach(radius: float, resolution: float, *, field: str = "robot_radius") -> None:
    """A ``BudgetError`` when ``radius`` reaches over ``MAX_REACH_CELLS`` cells."""
    k = reach_cells(radius, resolution)
    if k > MAX_REACH_CELLS:
        raise BudgetError(field, f"{radius:g} m is {k} cells at {resolution:g} m per cell, over "
                          f"the limit of {MAX_REACH_CELLS} cells: use a coarser resolution")


def check_chart_window(width: int, height: int, resolution: float, radius: float) -> None:
    """A chart window's budget before it is read (``check_radius`` without the padded
    map's cap): its cells are not capped, as a window over the cells rasterised whole is
    planned in the window of the route's corridor, which must fit ``MAX_WORK_CELLS``
    (``planner.world.charts.world.ChartWorld.cut``: a ``BudgetError`` at ``bbox``)."""
    check_radius(width, height, resolution, radius, whole=False)


def check_tables(width: int, height: int, resolution: float, radius: float, *,
                 field: str = "robot_radius") -> None:
    """A ``BudgetError`` when the tables for ``radius`` are over the budget: a reach of more
    than ``MAX_REACH_CELLS`` cells, or a padded map of more than ``MAX_WORK_CELLS``. The
    checkers and the World call it themselves, whoever made them."""
    check_reach(radius, resolution, field=field)
    cells = padded_cells(width, height, resolution, radius)
    if cells > MAX_WORK_CELLS:
        raise BudgetError(field, f"{radius:g} m pads the {width} x {height} map to {cells} "
                          f"cells, over the limit of {MAX_WORK_CELLS}")


def check_maze_radius(maze, radius: float, **kwargs) -> None:
    """``check_radius`` for a ``planner.world.maze.Maze``."""
    check_radius(maze.width, maze.height, maze.resolution, radius, **kwargs)


def path_samples(path: np.ndarray, step: float) -> int:
    """How many points a collision check every ``step`` metres takes along ``path``."""
    p = np.asarray(path, dtype=float).reshape(-1, 2)
    if len(p) < 2:
        return len(p)
    seg = np.hypot(*np.diff(p, axis=0).T)
    return int(np.maximum(np.ceil(seg / step), 1).sum()) + 1


def check_path(path: np.ndarray, resolution: float, *, field: str = "path",
               step: float | None = None) -> None:
    """A ``BudgetError`` when checking ``path`` every ``step`` (default: a twentieth of a
    cell) would take over ``MAX_PATH_SAMPLES`` points, or when it is not finite."""
    p = np.asarray(path, dtype=float).reshape(-1, 2)
    if not np.isfinite(p).all():
        raise BudgetError(field, "must be finite numbers")
    step = float(step) if step else resolution / SAMPLES_PER_CELL
    n = path_samples(p, step)
    if n > MAX_PATH_SAMPLES:
        length = float(np.hypot(*np.diff(p, axis=0).T).sum())
        raise BudgetError(field, f"is {length:.6g} m long: checking it every {step:g} m takes "
                          f"{n} samples, over the limit of {MAX_PATH_SAMPLES}")
