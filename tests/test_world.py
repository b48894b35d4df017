"""Tests for planner.world.world: the World's fields, its routes, and its window updates."""

from __future__ import annotations

import numpy as np
import pytest

from planner.world.collision import ClearanceChecker
from planner.world.geodesic import GeodesicError
from planner.world.maze import Maze, bundled_maze_path, load_maze
from planner.world.world import World, edits_between, world_for


def test_fields_match_a_world_built_the_plain_way(brute):
    maze = load_maze(bundled_maze_path("random-clutter"))
    world = World(maze, 0.4)
    iy, ix = np.nonzero(~world.blocked)
    pts = np.stack([(ix + 0.5) * maze.resolution, (iy + 0.5) * maze.resolution], axis=1)
    np.testing.assert_allclose(world.clearance[iy, ix], brute.clearance(maze, pts), atol=1e-5)
    expected = brute.clearance(maze, pts) >= 0.4
    np.testing.assert_array_equal(world.traversable(0.4)[iy, ix], expected)
    # the SDF reads the exact distance at lattice points (cell corners here), and the
    # outside of the map as wall
    corners = np.floor(pts[::7]) + np.array([1.0, 1.0]) * maze.resolution
    np.testing.assert_allclose(np.maximum(world.sdf.distance(corners), 0.0),
                               brute.clearance(maze, corners), atol=1e-5)
    assert world.sdf.distance(np.array([[-2.0, 5.0]]))[0] < 0


def test_the_world_checkers_agree_with_the_independent_one():
    maze = load_maze(bundled_maze_path("random-clutter"))
    world = World(maze, 0.4)
    rng = np.random.default_rng(2)
    pts = rng.uniform(0, 1, (20_000, 2)) * np.array(maze.extent)
    independent = ClearanceChecker(maze, 0.4)
    np.testing.assert_array_equal(world.checker.points_free(pts),
                                  independent.points_free(pts))
    path = pts[:200]
    assert world.checker.min_clearance(path) == pytest.approx(
        independent.min_clearance(path), abs=1e-9)
    assert world.verifier is not world.checker
    assert world.verifier._tables is not world.checker._tables  # nothing of the World's


@pytest.mark.parametrize(("rect", "value"), [((10, 3, 20, 8), True), ((0, 0, 6, 30), False),
                                             ((28, 0, 40, 4), True)])
def test_an_update_gives_the_fields_of_a_rebuild(rect, value):
    maze = load_maze(bundled_maze_path("random-clutter"))
    world = World(maze, 0.4)
    x0, y0, x1, y1 = rect
    new = world.update(x0, y0, x1, y1, value)
    blocked = world.blocked.copy()
    blocked[y0:y1, x0:x1] = value
    rebuilt = World(maze.with_blocked(blocked[::-1].copy()), 0.4)
    np.testing.assert_array_equal(new.blocked, rebuilt.blocked)
    np.testing.assert_allclose(new.sdf.values, rebuilt.sdf.values, atol=1e-6)
    np.testing.assert_allclose(new.clearance, rebuilt.clearance, atol=1e-6)
    assert new.key == rebuilt.key and new.stats.updates == 1


def test_an_erased_block_in_a_big_wall_still_matches_a_rebuild():
    """Erasing cells deep in a wall changes distances far from the rectangle; the window
    grows until every new value is decided inside it."""
    blocked = np.zeros((40, 60), bool)
    blocked[5:35, 10:50] = True
    world = World(Maze(blocked=blocked), 0.5)
    new = world.update(25, 15, 35, 25, False)
    grid = world.blocked.copy()
    grid[15:25, 25:35] = False
    rebuilt = World(Maze(blocked=grid[::-1].copy()), 0.5)
    np.testing.assert_allclose(new.sdf.values, rebuilt.sdf.values, atol=1e-6)


def assert_same_tables(a, b) -> None:
    for name in ("occ", "lower", "upper"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    np.testing.assert_array_equal(a.tree.data, b.tree.data)
    assert a.k == b.k


@pytest.mark.parametrize(("maze", "rect", "value"), [
    (load_maze(bundled_maze_path("random-clutter")), (10, 3, 20, 8), True),
    (load_maze(bundled_maze_path("random-clutter")), (0, 0, 6, 30), False),
    (load_maze(bundled_maze_path("open-field")), (40, 40, 52, 47), True),
])
def test_an_update_patches_the_verifiers_own_tables_as_a_rebuild_would(maze, rect, value):
    """The independent checker's tables, patched in a window by its own transform, equal
    those it builds from scratch for the edited maze; it never takes the World's."""
    world = World(maze, 0.4)
    old_tables = world.verifier._tables
    x0, y0, x1, y1 = rect
    new = world.update(x0, y0, x1, y1, value)
    rebuilt = ClearanceChecker(new.maze, 0.4)
    assert new.verifier._tables is not old_tables
    assert new.verifier._tables is not new.checker._tables
    assert_same_tables(new.verifier._tables, rebuilt._tables)
    rng = np.random.default_rng(0)
    pts = rng.uniform(0, 1, (5_000, 2)) * np.array(maze.extent)
    np.testing.assert_array_equal(new.verifier.points_free(pts), rebuilt.points_free(pts))


def test_a_deep_erase_patches_the_verifier_as_a_rebuild_would():
    blocked = np.zeros((40, 60), bool)
    blocked[5:35, 10:50] = True
    world = World(Maze(blocked=blocked), 0.5)
    old = world.verifier._tables  # built before the edit, so the edit patches it
    new = world.update(25, 15, 35, 25, False)
    assert new.verifier._tables is not old
    assert_same_tables(new.verifier._tables, ClearanceChecker(new.maze, 0.5)._tables)


def test_the_goal_field_is_cached_for_a_moved_start():
    maze = load_maze(bundled_maze_path("rooms"))
    world = World(maze, maze.robot_radius)
    goal = np.array(maze.goal)
    world.route(np.array(maze.start), goal, maze.robot_radius)
    marches = world.stats.marches
    near = np.array(maze.start) + np.array([2.0, 0.0])
    path = world.route(near, goal, maze.robot_radius)
    assert world.stats.marches == marches  # no new march
    np.testing.assert_allclose(path[[0, -1]], [near, goal])


def test_a_banded_march_gives_the_whole_march_inside_its_band():
    maze = load_maze(bundled_maze_path("rooms"))
    world = World(maze, maze.robot_radius)
    goal = np.array(maze.goal)
    whole = world.goal_field(goal, 2.0)
    fresh = World(maze, maze.robot_radius)
    banded = fresh.goal_field(goal, 2.0, reach_start=goal + np.array([5.0, 0.0]))
    seen = np.isfinite(banded)
    assert seen.sum() < np.isfinite(whole).sum()
    np.testing.assert_allclose(banded[seen], whole[seen], rtol=1e-9)


def test_the_lattice_route_takes_a_gap_between_cell_centres():
    """A wall with a two-cell gap and a robot radius of one cell: the gap's free line runs
    on the cells' shared edge, so no cell centre is a cell away from both sides."""
    blocked = np.zeros((21, 21), bool)
    blocked[10, :] = True
    blocked[10, 9:11] = False  # x in [9, 11]: centre line x = 10 is a cell edge
    world = World(Maze(blocked=blocked[::-1].copy()), 1.0)
    start, goal = np.array([10.0, 4.0]), np.array([10.0, 17.0])
    with pytest.raises(GeodesicError):
        world.route(start, goal, 1.0)
    route = world.lattice_route(start, goal, 1.0)
    assert ClearanceChecker(world.maze, 1.0).path_free(route)
    with pytest.raises(GeodesicError, match="0.0 cm"):
        world.lattice_route(start, goal, 1.0, slack=0.05)  # the gap has no room to spare


def test_no_path_exists_only_when_the_lattice_proves_it():
    blocked = np.zeros((21, 21), bool)
    blocked[10, :] = True
    blocked[10, 10] = False  # one cell: too narrow for a radius of 1 m
    world = World(Maze(blocked=blocked[::-1].copy()), 1.0)
    with pytest.raises(GeodesicError, match="no path exists"):
        world.lattice_route(np.array([10.5, 4.0]), np.array([10.5, 17.0]), 1.0)


def test_world_for_shares_worlds_by_content_and_radius():
    maze = load_maze(bundled_maze_path("narrow-door"))
    same = Maze(blocked=maze.blocked.copy(), resolution=maze.resolution)
    a, built = world_for(maze, 0.3)
    b, again = world_for(same, 0.3)
    assert b is a and not again
    c, _ = world_for(maze, 0.35)
    assert c is not a


def test_world_for_updates_the_world_of_the_maze_it_was_edited_from():
    maze = load_maze(bundled_maze_path("rooms"))
    base, _ = world_for(maze, 0.5)
    blocked = base.blocked.copy()
    blocked[10:14, 20:30] = True
    blocked[40:42, 5:9] = False
    edited = maze.with_blocked(blocked[::-1].copy())
    edits = ((20, 10, 30, 14, True), (5, 40, 9, 42, False))
    world, built = world_for(edited, 0.5, since=(base.key, edits))
    assert not built and world.stats.updates == 2 and world.maze is edited
    np.testing.assert_allclose(world.sdf.values, World(edited, 0.5).sdf.values, atol=1e-6)
    # edits that do not make the maze given are not trusted: the World is built anew
    other = maze.with_blocked(np.zeros_like(maze.blocked))
    fresh, built = world_for(other, 0.5, since=(base.key, edits))
    assert built and fresh.stats.updates == 0


def _box(shape, r0, r1, c0, c1) -> np.ndarray:
    out = np.zeros(shape, bool)
    out[r0:r1, c0:c1] = True
    return out


def test_edits_between_two_mazes_rebuild_the_second():
    maze = load_maze(bundled_maze_path("rooms"))
    grid = maze.blocked.copy()
    grid[5:9, 10:20] = True  # a painted rectangle
    grid[30, 3:6] = ~grid[30, 3:6]  # a stroke that flips cells both ways
    new = maze.with_blocked(grid)
    edits = edits_between(maze, new)
    base, _ = world_for(maze, 0.5)
    world, built = world_for(new, 0.5, since=(base.key, edits))
    assert not built and world.key == World(new, 0.5).key
    applied = base.blocked.copy()
    for x0, y0, x1, y1, value in edits:
        applied[y0:y1, x0:x1] = value
    np.testing.assert_array_equal(applied, World(new, 0.5).blocked)
    box = _box(maze.blocked.shape, 7, 11, 7, 12)
    assert not maze.blocked[box].any()
    rect = maze.with_blocked(maze.blocked | box)
    assert len(edits_between(maze, rect)) == 1  # a painted rectangle is one edit
    assert edits_between(maze, maze) == ()
    assert edits_between(maze, Maze(blocked=np.zeros((3, 3), bool))) is None


def test_a_corridor_march_on_its_bounding_box_equals_the_whole_maps():
    from planner.world.geodesic import march
    from planner.world.world import _cropped_march

    maze = load_maze(bundled_maze_path("usv-demo"))
    world = World(maze, 2.5)
    mask = world.traversable(2.5).copy()
    g, s = world.cell(np.array([400.0, 100.0])), world.cell(np.array([430.0, 160.0]))
    corridor = world._corridor(mask, g, s)
    assert corridor is not None and corridor.sum() < 0.2 * corridor.size
    whole = march(mask & corridor, world.res, g, np.inf)
    cropped = _cropped_march(mask & corridor, world.res, g)
    np.testing.assert_array_equal(np.isfinite(whole), np.isfinite(cropped))
    np.testing.assert_allclose(cropped[np.isfinite(whole)], whole[np.isfinite(whole)])


def test_a_route_asked_twice_from_one_start_is_the_same_and_descends_once(monkeypatch):
    """A re-plan's check and its plan ask the same route: the second gets the kept descent
    (a copy: changing it does not change the next answer)."""
    from planner.world import world as world_mod

    maze = load_maze(bundled_maze_path("paper-1"))
    world = World(maze, 2.5)
    start, goal = np.asarray(maze.start, float), np.asarray(maze.goal, float)
    calls = []
    real = world_mod.descend
    monkeypatch.setattr(world_mod, "descend", lambda d, s: calls.append(s) or real(d, s))
    first = world.route(start, goal, 3.0)
    again = world.route(start, goal, 3.0)
    np.testing.assert_array_equal(first, again)
    assert len(calls) == 1
    other = world.route(start + [3.0, 0.0], goal, 3.0)  # a new start descends anew
    assert len(calls) == 2 and not np.array_equal(other[:1], first[:1])


@pytest.mark.parametrize("factor", [2, 3, 4, 8])
def test_coarse_blocks_are_open_where_any_cell_is(factor):
    from planner.world.coarse import coarse_any as _coarse_any

    rng = np.random.default_rng(factor)
    mask = rng.random((37, 53)) < 0.03  # ragged edges: the last blocks are partly padding
    want = np.zeros((-(-37 // factor), -(-53 // factor)), bool)
    for iy, ix in zip(*np.nonzero(mask)):
        want[iy // factor, ix // factor] = True
    np.testing.assert_array_equal(_coarse_any(mask, factor), want)
