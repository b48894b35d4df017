"""The coarse level: exact masks without distances, blocks that lose no gap, the corridor."""

from __future__ import annotations

import numpy as np
import pytest

from planner.world import lattice
from planner.world.coarse import (
    BLOCKED,
    FREE,
    MAYBE,
    clear_mask,
    coarse_any,
    coarse_classes,
    coarse_route,
)
from planner.world.geodesic import descend, march


def random_walls(rng: np.random.Generator, shape=(70, 90), density=None) -> np.ndarray:
    return rng.random(shape) < (rng.uniform(0.05, 0.35) if density is None else density)


@pytest.mark.parametrize("seed", range(12))
def test_the_dilated_mask_is_the_lattice_threshold(seed):
    rng = np.random.default_rng(seed)
    walls = random_walls(rng)
    res = float(rng.choice([1.0, 0.5, 0.2]))
    clearance = lattice.centres(lattice.wall_distance(walls, res, 4), 4)
    for c in (0.0, 0.3 * res, 0.5 * res, 0.71 * res, res, 1.58 * res, 2.0 * res, 3.3 * res):
        want = (clearance >= c) & (clearance > 0)
        np.testing.assert_array_equal(clear_mask(walls, res, c), want)


def test_a_door_narrower_than_a_block_is_not_lost():
    walls = np.zeros((40, 40), dtype=bool)
    walls[14:26, :] = True  # a wall over the whole block row 16-23 and more
    assert coarse_route(clear_mask(walls, 1.0, 0.5), 1.0, (5, 5), (35, 35), 8) is None
    walls[14:26, 13] = False  # a door one cell wide, inside the blocks of columns 8-15
    mask = clear_mask(walls, 1.0, 0.5)
    classes = coarse_classes(mask, 8)
    assert classes[2, 1] == MAYBE  # the door's block: partly blocked, resolved fine
    assert (classes[2, [0, 2, 3, 4]] == BLOCKED).all()
    assert classes[0, 0] == FREE
    assert coarse_route(mask, 1.0, (5, 5), (35, 35), 8) is not None
    assert np.isfinite(march(mask, 1.0, (5, 5))[35, 35])


def test_blocks_are_free_only_when_all_their_cells_are_open():
    rng = np.random.default_rng(3)
    mask = rng.random((37, 45)) > 0.1
    classes = coarse_classes(mask, 4)
    padded = np.zeros((40, 48), dtype=bool)
    padded[:37, :45] = mask
    blocks = padded.reshape(10, 4, 12, 4)
    np.testing.assert_array_equal(classes == FREE, blocks.all(axis=(1, 3)))
    np.testing.assert_array_equal(classes != BLOCKED, coarse_any(mask, 4))


@pytest.mark.parametrize("seed", range(8))
def test_the_corridor_holds_the_fine_optimum(seed):
    rng = np.random.default_rng(100 + seed)
    walls = random_walls(rng, (120, 150), 0.25)
    mask = clear_mask(walls, 1.0, 0.5)
    free = np.argwhere(mask)
    g, s = tuple(free[0]), tuple(free[-1])
    route = coarse_route(mask, 1.0, g, s, 4)
    full = march(mask, 1.0, g)
    if route is None:
        assert not np.isfinite(full[s])
        return
    if not np.isfinite(full[s]):
        return  # the blocks connect what the cells do not: the fine march says so
    corridor = route.corridor(1.05 * full[s] + 4 * route.cell)
    cells = np.asarray(descend(full, s))
    assert corridor[cells[:, 0], cells[:, 1]].all()
