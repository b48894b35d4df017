"""The coarse-to-fine World (maps of ``TILED_CELLS`` or more): the route in its bounded
corridor is the whole map's, a plan on its tiles passes the whole map's independent check,
and painted edits keep the tiles no edit can change."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage

from planner.core.params import PlanParams
from planner.pipeline import plan
from planner.world import tiles
from planner.world import world as world_mod
from planner.world.collision import ClearanceChecker
from planner.world.geodesic import GeodesicError, march
from planner.world.maze import Maze
from planner.world.world import World


@pytest.fixture
def tiled(monkeypatch):
    """Worlds of any size are tiled, in tiles of 8 x 32 cells, over coarse blocks of 4."""
    monkeypatch.setattr(world_mod, "TILED_CELLS", 1)
    monkeypatch.setattr(world_mod, "COARSE_BLOCKS", 2000)
    monkeypatch.setattr(tiles, "TILE", (8, 32))


def organic(seed: int, shape=(160, 200)) -> np.ndarray:
    """``[iy, ix]`` walls: smoothed noise, about a third blocked, an open border."""
    rng = np.random.default_rng(seed)
    walls = ndimage.gaussian_filter(rng.random(shape), 2.0) > 0.52
    walls[:3], walls[-3:], walls[:, :3], walls[:, -3:] = False, False, False, False
    return walls


def maze_of(walls: np.ndarray) -> Maze:
    return Maze(blocked=walls[::-1].copy()).with_blocked(walls[::-1].copy())


def ends(world: World) -> tuple[np.ndarray, np.ndarray]:
    """Two far cell centres of the largest component traversable at the radius."""
    labels, _ = ndimage.label(world.traversable(world.radius))
    big = np.argmax(np.bincount(labels.ravel())[1:]) + 1
    cells = np.argwhere(labels == big)
    a, b = cells[np.argmin(cells.sum(1))], cells[np.argmax(cells.sum(1))]
    return (np.array([a[1] + 0.5, a[0] + 0.5]) * world.res,
            np.array([b[1] + 0.5, b[0] + 0.5]) * world.res)


@pytest.mark.parametrize("seed", range(6))
def test_the_corridor_route_is_the_whole_maps_route(tiled, seed):
    world = World(maze_of(organic(seed)), 1.0)
    assert world.tiled
    start, goal = ends(world)
    for clearance in (1.0, 1.5):
        dist = world.goal_field(goal, clearance, reach_start=start)
        mask = world.traversable(clearance).copy()
        mask[world.cell(goal)] = mask[world.cell(start)] = True
        full = march(mask, world.res, world.cell(goal))
        assert dist[world.cell(start)] == full[world.cell(start)]
    assert world.tiles_done == 0  # the route needs no fine field


def test_a_coarse_route_through_a_wall_is_widened_until_it_holds(tiled):
    walls = np.zeros((120, 160), dtype=bool)
    walls[58:62, :150] = True  # the blocks of rows 56-63 see open cells on both sides
    world = World(maze_of(walls), 1.0)
    start, goal = np.array([10.5, 20.5]), np.array([10.5, 100.5])
    dist = world.goal_field(goal, 1.0, reach_start=start)
    mask = world.traversable(1.0)
    full = march(mask, world.res, world.cell(goal))
    assert dist[world.cell(start)] == pytest.approx(full[world.cell(start)], abs=0)
    assert world.corridor_log[2] > 1  # the first corridor did not hold it


def test_no_path_is_said_at_the_fine_level(tiled):
    walls = np.zeros((120, 160), dtype=bool)
    walls[58:62, :] = True
    world = World(maze_of(walls), 1.0)
    with pytest.raises(GeodesicError):
        world.route(np.array([10.5, 20.5]), np.array([10.5, 100.5]), 1.0)


@pytest.mark.parametrize("seed", range(3))
def test_a_plan_on_the_tiles_passes_the_whole_maps_check(tiled, monkeypatch, seed):
    maze = maze_of(organic(40 + seed, (180, 220)))
    world = World(maze, 1.0)
    start, goal = ends(world)
    params = PlanParams(robot_radius=1.0, seed=seed, trace=False)
    res = plan(maze, start, goal, params)
    assert res.ok, res.reason
    assert world_mod.world_for(maze, 1.0)[0].tiled
    assert ClearanceChecker(maze, 1.0).path_free(res.path)
    monkeypatch.setattr(world_mod, "TILED_CELLS", 10**9)  # the same plan on a whole World
    world_mod._CACHE.clear()
    whole = plan(maze, start, goal, params)
    assert not world_mod.world_for(maze, 1.0)[0].tiled
    assert res.metrics["path_length_m"] <= 1.01 * whole.metrics["path_length_m"]
    assert res.metrics["sharp_turns"] <= whole.metrics["sharp_turns"] + 1
    world_mod._CACHE.clear()


def test_a_painted_edit_keeps_only_the_tiles_it_cannot_change(tiled):
    maze = maze_of(organic(50, (180, 220)))
    world = World(maze, 1.0)
    world._grid_tiles.ensure_all()
    edited = world.update(100, 80, 110, 90, True)
    kept = int(edited._grid_tiles.done.sum())
    assert 0 < kept < world._grid_tiles.done.size
    fresh = World(edited.maze, 1.0)
    edited._grid_tiles.ensure_all()
    fresh._grid_tiles.ensure_all()
    np.testing.assert_array_equal(edited._outside, fresh._outside)
    np.testing.assert_array_equal(edited._signed, fresh._signed)


def test_a_plan_after_a_painted_wall_goes_round_it(tiled):
    maze = maze_of(organic(60, (180, 220)))
    world, _ = world_mod.world_for(maze, 1.0)
    start, goal = ends(world)
    first = plan(maze, start, goal, PlanParams(robot_radius=1.0, trace=False))
    assert first.ok
    mid = first.path[len(first.path) // 2]
    x, y = int(mid[0]), int(mid[1])
    edited = world.update(x - 4, y - 4, x + 5, y + 5, True)
    res = plan(edited.maze, start, goal, PlanParams(robot_radius=1.0, trace=False))
    assert res.ok, res.reason
    assert ClearanceChecker(edited.maze, 1.0).path_free(res.path)
    assert not ClearanceChecker(edited.maze, 1.0).path_free(first.path)
