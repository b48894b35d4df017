"""Fine fields in tiles: each tile, computed in a window of its halo, is the whole map's
transform capped at the halo (and is not with a smaller window); the verifier's own tiled
tables decide every point as the whole map's do."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage

from planner.world import lattice, tiles
from planner.world import world as world_mod
from planner.world.collision import ClearanceChecker, _tables, tables_from_clearance
from planner.world.maze import Maze
from planner.world.sdf import _Keyed
from planner.world.world import PAD, World


def organic(seed: int, shape=(150, 170), density=0.45) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return ndimage.gaussian_filter(rng.random(shape), 2.5) > 0.5 + 0.04 * (density - 0.45) * 10


@pytest.fixture
def tiled(monkeypatch):
    """Worlds of any size are tiled, in tiles of 8 x 32 cells."""
    monkeypatch.setattr(world_mod, "TILED_CELLS", 1)
    monkeypatch.setattr(tiles, "TILE", (8, 32))


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("radius", [0.4, 1.0])
def test_every_tile_is_the_whole_maps_field_capped(tiled, seed, radius):
    walls = organic(seed)
    world = World(Maze(blocked=walls.T), radius)
    world._grid_tiles.ensure_all()
    cap = np.float32(world.cap)
    yx = world.blocked
    outside = lattice.wall_distance(yx, 1.0, PAD)
    signed = lattice.signed_distance(yx, 1.0, PAD, outside)
    np.testing.assert_array_equal(world._outside, np.minimum(outside, cap))
    np.testing.assert_array_equal(world._signed, np.clip(signed, -cap, cap))


def test_a_halo_short_of_the_cap_gets_it_wrong():
    walls = organic(7)
    grid = np.pad(walls, PAD, constant_values=True)  # (any grid: the frame is the test's)
    full = lattice.wall_distance(walls, 1.0, PAD)
    cap = np.float32(9.0)
    wrong = 0
    for r in range(0, grid.shape[0], 16):
        for c in range(0, grid.shape[1], 16):
            box = (r, min(r + 16, grid.shape[0]), c, min(c + 16, grid.shape[1]))
            where, out, _ = tiles.lattice_tile(grid, 1.0, box, 4)  # halo 4: exact to 3 only
            wrong += int(np.sum(np.minimum(out, cap) != np.minimum(full[where], cap)))
    assert wrong > 0


@pytest.mark.parametrize("seed", range(3))
def test_the_world_tables_are_the_whole_maps_of_the_capped_clearance(tiled, seed):
    walls = organic(10 + seed)
    world = World(Maze(blocked=walls.T), 1.0)
    table = world.tables(3)  # made before any tile: filled as the tiles come
    world._grid_tiles.ensure_all()
    full = tables_from_clearance(world.blocked, world.clearance, 1.0, 3)
    np.testing.assert_array_equal(table.lower[3:-3, 3:-3], full.lower[3:-3, 3:-3])
    np.testing.assert_array_equal(table.upper[3:-3, 3:-3], full.upper[3:-3, 3:-3])


@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("radius", [0.45, 1.0, 2.3])
def test_the_verifiers_tiles_decide_as_the_whole_maps_tables(tiled, seed, radius):
    walls = organic(20 + seed)
    maze = Maze(blocked=walls.T)
    local = ClearanceChecker(maze, radius, tables=tiles.own_tables(maze, radius))
    whole = ClearanceChecker(maze, radius)
    rng = np.random.default_rng(seed)
    pts = rng.uniform(0, 1, (4000, 2)) * np.array(maze.extent)
    np.testing.assert_array_equal(local.points_free(pts), whole.points_free(pts))
    # exact up to the reach (beyond it each answers a lower bound of its own)
    np.testing.assert_array_equal(np.minimum(local.clearance(pts), local.reach),
                                  np.minimum(whole.clearance(pts), whole.reach))
    # and the bounds themselves, where the whole map's centre distance is within the cap
    k = local.k
    full = _tables(_Keyed(maze), k)
    local._tables.grid.ensure_all()
    near = full.centre <= (k + 2) * maze.resolution
    np.testing.assert_array_equal(local._tables.lower[near], full.lower[near])
    np.testing.assert_array_equal(local._tables.upper[near], full.upper[near])
    assert local._tables.grid.filled == local._tables.grid.done.size


def test_a_checker_computes_only_the_tiles_round_what_it_reads(tiled):
    walls = organic(30, (200, 200))
    maze = Maze(blocked=walls.T)
    verifier = World(maze, 1.0).verifier
    verifier.points_free(np.array([[5.5, 5.5]]))
    grid = verifier._tables.grid
    assert 1 <= grid.filled <= 4 < grid.done.size
