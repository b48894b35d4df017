"""Tests for planner.rrt: OMPL planning with the tree recorded in insertion order."""

from __future__ import annotations

import time

import numpy as np
import pytest

from planner.core.params import RRTSettings
from planner.repair.rrt import plan_rrt
from planner.world.collision import ClearanceChecker
from planner.world.maze import Maze

START = np.array([5.0, 5.0])
GOAL = np.array([35.0, 5.0])
STEP = 3.0


def wall_maze() -> Maze:
    """40 x 40 m; a wall at x in [20, 21] from y = 0 up to y = 35 (gap at the top)."""
    rows = ["." * 40 for _ in range(40)]
    return Maze.from_rows([r[:20] + "@" + r[21:] if i >= 5 else r for i, r in enumerate(rows)])


def split_maze() -> Maze:
    rows = ["." * 40 for _ in range(40)]
    return Maze.from_rows([r[:20] + "@" + r[21:] for r in rows])


@pytest.fixture(scope="module")
def checker() -> ClearanceChecker:
    return ClearanceChecker(wall_maze(), 0.5)


def run(checker, seed=1, algorithm="rrt", time_limit=2.0, **kw):
    settings = RRTSettings(algorithm=algorithm, step=STEP, seed=seed, time_limit=time_limit)
    return plan_rrt(checker, START, GOAL, settings, **kw)


def check_tree(result, checker, roots) -> None:
    v, parents = result.vertices, result.parents
    assert v.shape == (len(parents), 2)
    k = np.arange(len(parents))
    is_root = parents == -1
    assert np.flatnonzero(is_root).tolist() == list(range(len(roots)))
    for i, root in enumerate(roots):
        np.testing.assert_array_equal(v[i], root)
    assert np.all(parents[~is_root] < k[~is_root])  # insertion order
    assert np.all(parents[~is_root] >= 0)
    child = np.flatnonzero(~is_root)
    lengths = np.hypot(*(v[child] - v[parents[child]]).T)
    assert lengths.max() <= STEP + 1e-9
    assert lengths.min() > 0
    for c in child:
        assert checker.segment_free(v[parents[c]], v[c])
    assert checker.points_free(v).all()
    assert len({tuple(p) for p in v}) == len(v)  # no vertex twice


def test_path_and_tree(checker, brute):
    result = run(checker)
    assert result.solved and result.reason is None
    np.testing.assert_array_equal(result.path[0], START)
    np.testing.assert_array_equal(result.path[-1], GOAL)
    assert checker.path_free(result.path)
    assert brute.path_clearance(checker.maze, result.path, 0.5) >= 0.5
    assert len(result.vertices) > 10
    check_tree(result, checker, [START])
    # the path is a branch of the tree: every path vertex is a tree vertex
    tree = {tuple(p) for p in result.vertices}
    assert all(tuple(p) in tree for p in result.path)
    # it goes round the wall's top (y > 35)
    assert result.path[:, 1].max() > 35.0
    assert result.motion_checks >= len(result.vertices) - 1
    assert result.bounds == (0.0, 0.0, 40.0, 40.0)


def test_seeded_determinism(checker):
    a, b = run(checker, seed=7), run(checker, seed=7)
    np.testing.assert_array_equal(a.path, b.path)
    np.testing.assert_array_equal(a.vertices, b.vertices)
    np.testing.assert_array_equal(a.parents, b.parents)
    c = run(checker, seed=8)
    same = len(c.vertices) == len(a.vertices) and np.array_equal(c.vertices, a.vertices)
    assert not same
    assert not np.array_equal(a.vertices[1:3], c.vertices[1:3])  # different from the start


def test_bounds_restrict_vertices(checker):
    box = (0.0, 0.0, 40.0, 38.0)
    result = run(checker, bounds=box)
    assert result.solved
    assert result.bounds == box
    v = result.vertices
    assert np.all((v[:, 0] >= 0) & (v[:, 0] <= 40) & (v[:, 1] >= 0) & (v[:, 1] <= 38))
    # bounds beyond the map are clipped to it
    clipped = run(checker, bounds=(-10.0, -10.0, 60.0, 60.0))
    assert clipped.bounds == (0.0, 0.0, 40.0, 40.0)


def test_bounds_that_exclude_the_gap_make_it_unsolvable(checker):
    t0 = time.perf_counter()
    result = run(checker, bounds=(0.0, 0.0, 40.0, 30.0), time_limit=0.3)
    assert time.perf_counter() - t0 < 30  # it stops (slack for a loaded machine)
    assert not result.solved
    assert np.all(result.vertices[:, 1] <= 30.0)


def test_time_limit_on_an_unsolvable_problem():
    checker = ClearanceChecker(split_maze(), 0.5)
    t0 = time.perf_counter()
    result = plan_rrt(checker, START, GOAL, RRTSettings(step=STEP, time_limit=0.5, seed=0))
    elapsed = time.perf_counter() - t0
    assert not result.solved
    assert 0.4 <= elapsed < 30  # ran to its limit, and stopped (slack for load)
    assert result.time_ms == pytest.approx(elapsed * 1e3, rel=0.2)
    assert result.path.shape == (0, 2)
    assert "rrt reached no path to the goal in its 0.50 s budget" in result.reason
    assert "solution" not in result.reason  # OMPL's "Approximate solution" reads as found
    assert np.all(result.vertices[:, 0] < 20.0)  # the tree never crossed the wall
    check_tree(result, checker, [START])


@pytest.mark.parametrize("algorithm", ["rrtconnect", "rrtstar"])
def test_other_algorithms_run(checker, algorithm):
    result = run(checker, algorithm=algorithm, time_limit=0.5, seed=2)
    assert result.solved
    np.testing.assert_array_equal(result.path[0], START)
    np.testing.assert_array_equal(result.path[-1], GOAL)
    assert checker.path_free(result.path)
    roots = [START, GOAL] if algorithm == "rrtconnect" else [START]
    check_tree(result, checker, roots)


def test_settings_validation(checker):
    for bad in (
        RRTSettings(algorithm="prm"),
        RRTSettings(step=0.0),
        RRTSettings(step=float("inf")),
        RRTSettings(goal_bias=1.5),
        RRTSettings(time_limit=0.0),
    ):
        with pytest.raises(ValueError):
            plan_rrt(checker, START, GOAL, bad)


def test_simplify_shortens(checker):
    raw = run(checker, seed=4)
    simple = plan_rrt(checker, START, GOAL,
                      RRTSettings(step=STEP, seed=4, time_limit=2.0, simplify=True))
    assert simple.solved and checker.path_free(simple.path)
    length = lambda p: float(np.hypot(*np.diff(p, axis=0).T).sum())  # noqa: E731
    assert length(simple.path) < length(raw.path)


def test_simplify_keeps_the_raw_path_and_the_tree_as_grown(checker):
    raw = run(checker, seed=4)
    simple = plan_rrt(checker, START, GOAL,
                      RRTSettings(step=STEP, seed=4, time_limit=2.0, simplify=True))
    np.testing.assert_array_equal(raw.raw_path, raw.path)
    np.testing.assert_array_equal(simple.raw_path, raw.path)  # the same seed, the same RRT
    assert not np.array_equal(simple.path, simple.raw_path)
    # the simplifier's motion checks add nothing to the tree
    np.testing.assert_array_equal(simple.vertices, raw.vertices)
    np.testing.assert_array_equal(simple.parents, raw.parents)


def test_no_path_reason_never_reads_as_found():
    from planner.repair.rrt import no_path_reason

    text = no_path_reason("rrtconnect", 1.0068, "Approximate solution")
    assert text.startswith("rrtconnect reached no path to the goal in its 1.01 s budget")
    assert "solution" not in text and "found" not in text
