"""The chart's raster on demand: tiles burned one by one against rasterio's whole-window
raster, and the coarse classes of the blocks against the fine cells they hold."""

from __future__ import annotations

import numpy as np
import pytest
from charts_helpers import CELL

from planner.charts_mission import load_chart
from planner.world.charts.raster import BLOCKED, FREE, TileRaster, coarse_classes

# St Michaels harbour at 5 m: 696 x 667 cells, land, piers, piles and shallows
HARBOUR = (-76.24, 38.77, -76.20, 38.80)


@pytest.fixture(scope="module")
def harbour():
    return load_chart(CELL, bbox=HARBOUR, resolution=5.0)


def test_tiles_burned_on_demand_equal_the_whole_window_raster(harbour):
    whole = harbour.maze.blocked
    h, w = whole.shape
    raster = TileRaster(harbour.hazards.geoms, w, h, 5.0)
    out = np.zeros_like(whole)
    rows = [0, 37, 128, 300, 301, h]  # uneven tiles, one a single row wide
    cols = [0, 64, 65, 250, 512, w]
    for r0, r1 in zip(rows, rows[1:]):
        for c0, c1 in zip(cols, cols[1:]):
            out[r0:r1, c0:c1] = raster.grid((r0, r1, c0, c1))
    assert whole.any() and not whole.all()
    assert np.array_equal(out, whole)  # bit for bit
    assert np.array_equal(raster.whole(), whole)


def test_a_box_outside_the_grid_is_refused(harbour):
    h, w = harbour.maze.shape
    raster = TileRaster(harbour.hazards.geoms, w, h, 5.0)
    with pytest.raises(ValueError, match="not inside"):
        raster.grid((0, h + 1, 0, 10))


@pytest.mark.parametrize("factor", [4, 16])
def test_coarse_classes_never_lose_a_free_cell_nor_a_hazard(harbour, factor):
    fine = harbour.maze.blocked
    h, w = fine.shape
    classes = coarse_classes(harbour.hazards.geoms, w, h, 5.0, factor)
    # the blocks run from the south-west corner: pad the fine grid to whole blocks, north
    hc, wc = classes.shape
    padded = np.ones((hc * factor, wc * factor), dtype=bool)
    padded[hc * factor - h :, :w] = fine
    blocks = padded.reshape(hc, factor, wc, factor).transpose(0, 2, 1, 3)
    inside = np.zeros((hc, wc), dtype=bool)
    inside[1:, : w // factor] = True  # blocks wholly inside the grid
    free = classes == FREE
    blocked = classes == BLOCKED
    assert free.any() and blocked.any() and (~free & ~blocked).any()
    assert not blocks[free & inside].any(), "a FREE block holds a blocked cell"
    assert blocks[blocked].all(), "a BLOCKED block holds a free cell"
