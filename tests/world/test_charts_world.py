"""A chart cut to a window: the frame, the conservative raster, the vector verifier and the
errors for a start or goal the vessel cannot be at."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from charts_helpers import CELL, POPLAR_BBOX, POPLAR_GOAL, POPLAR_START

from planner.charts_mission import chart_vessel, load_chart, plan_on_chart
from planner.world.charts import ChartError, ChartWorld
from planner.world.georef import GeoOrigin

POPLAR_ISLAND = (38.764, -76.383)  # lat, lon: on the island
SHALLOWS = (38.7521, -76.3610)  # the 0-1.8 m flats south-east of it, charted water


@pytest.fixture(scope="module")
def world() -> ChartWorld:
    return load_chart(CELL, bbox=POPLAR_BBOX, resolution=25)


def test_the_world_is_a_maze_with_a_geo_origin_and_provenance(world):
    maze = world.maze
    assert maze.origin == GeoOrigin(POPLAR_BBOX[1], POPLAR_BBOX[0])
    assert maze.resolution == 25 and maze.robot_radius == pytest.approx(world.radius)
    assert world.radius == pytest.approx(chart_vessel().radius)
    w, h = maze.extent  # the bbox: 0.1 deg of longitude, 0.07 deg of latitude
    assert 8650 < w <= 8725 and 7775 <= h <= 7800
    assert maze.blocked.any() and not maze.blocked.all()
    prov = world.provenance
    assert (prov["cell"], prov["edition"], prov["update"], prov["issue_date"], prov["scale"]) \
        == ("US4MD81M", 31, 3, "2025-09-23", 80000)
    assert maze.meta["notice"] == "NOT FOR NAVIGATION"
    assert maze.to_dict()["origin"] == {"lat": 38.73, "lon": -76.43, "heading_deg": 0.0}
    # the corners of the bbox lie in the grid, and the frames round-trip
    corners = np.array([[POPLAR_BBOX[1], POPLAR_BBOX[0]], [POPLAR_BBOX[3], POPLAR_BBOX[2]]])
    local = world.to_local(corners)
    assert np.allclose(local[0], 0, atol=1e-6) and maze.contains(local).all()
    assert np.allclose(world.to_lat_lon(local), corners, atol=1e-9)


def test_the_raster_holds_every_hazard(world):
    """Every point of every hazard (vertices, points along lines and outlines, points inside
    areas) lies in a blocked cell: the raster is conservative."""
    maze = world.maze
    samples = []
    rect = shapely.box(0, 0, *maze.extent)
    for g in world.hazards.geoms:
        g = shapely.intersection(g, rect)
        if g.is_empty:
            continue
        samples.append(shapely.get_coordinates(g))
        boundary = g.boundary if g.area > 0 else g
        if boundary.length > 0:
            samples.append(shapely.get_coordinates(shapely.line_interpolate_point(
                boundary, np.linspace(0, boundary.length, 200))))
        if g.area > 0:
            samples.append(shapely.get_coordinates(g.representative_point()))
    pts = np.concatenate(samples)
    pts = pts[maze.contains(pts)]
    # a point on a cell edge lies in the cells on both sides: one of them must be blocked
    hit = np.zeros(len(pts), dtype=bool)
    for dx in (-1e-6, 1e-6):
        for dy in (-1e-6, 1e-6):
            rows, cols = maze.cell_of(pts + [dx, dy])
            hit |= maze.blocked[rows, cols]
    assert hit.all()
    assert len(pts) > 1000


def test_the_verifier_agrees_with_shapely_brute_force(world):
    rng = np.random.default_rng(7)
    pts = rng.uniform([0, 0], world.maze.extent, size=(300, 2))
    fast = world.verifier.clearance(pts)
    brute = np.array([min(shapely.distance(shapely.Point(p), g) for g in world.hazards.geoms)
                      for p in pts])
    assert np.allclose(fast, brute, atol=1e-9)


def test_a_path_across_the_island_is_not_clear(world):
    s, g = world.to_local(np.array([POPLAR_START, POPLAR_GOAL]))
    check = world.check_path(np.array([s, g]))
    assert not check.clear and check.min_clearance == 0.0
    assert check.hazard_class in ("LNDARE", "DEPARE", "SLCONS")


def _nearest_by_brute_force(world, point):
    maze = world.maze
    gx, gy = np.meshgrid((np.arange(maze.width) + 0.5) * maze.resolution,
                         (np.arange(maze.height) + 0.5) * maze.resolution)
    centres = np.stack([gx.ravel(), gy.ravel()], axis=1)
    ok = world.navigable(centres)
    return float(np.hypot(*(centres[ok] - point).T).min())


def test_a_start_on_land_says_so_and_how_far_the_water_is(world):
    with pytest.raises(ChartError) as err:
        plan_on_chart(world, POPLAR_ISLAND, POPLAR_GOAL)
    message = str(err.value)
    assert message.startswith("start (38.76400 N, 76.38300 W) is on land (LNDARE)")
    assert "the nearest navigable water is" in message and "\n" not in message
    p = world.to_local(np.array([POPLAR_ISLAND]))[0]
    water = world.nearest_water(p)
    assert f"{water.distance:.0f} m away" in message
    assert water.distance == pytest.approx(_nearest_by_brute_force(world, p))
    assert world.navigable(np.array([water.point]))[0]
    assert world.verifier.clearance(np.array([water.point]))[0] >= world.radius


def test_a_goal_too_shallow_for_the_draft_says_so(world):
    with pytest.raises(ChartError) as err:
        plan_on_chart(world, POPLAR_START, SHALLOWS)
    message = str(err.value)
    assert message.startswith("goal (38.75210 N, 76.36100 W) is in water too shallow for the "
                              "draft (DEPARE: charted depth 0 m, the vessel needs 1.02 m")
    assert "the nearest navigable water is" in message


def test_a_start_outside_the_window(world):
    with pytest.raises(ChartError, match="start .* is outside the world's window"):
        plan_on_chart(world, (38.9, -76.42), POPLAR_GOAL)


def test_the_whole_cell_without_a_bbox():
    # 5 m per cell over 48 x 74 km: accepted, never rasterised whole (test_charts_corridor)
    assert not load_chart(CELL).whole
    world = load_chart(CELL, resolution=200)
    lon0, lat0, lon1, lat1 = world.window.bbox
    assert (lon0, lat0, lon1, lat1) == pytest.approx((-76.583, 38.367, -76.030, 39.033),
                                                     abs=1e-3)
    counts = world.hazard_counts()
    assert counts["LNDARE"] == 183 and counts["M_COVR"] >= 1


@pytest.mark.parametrize(("bbox", "expect"), [
    ((-75.0, 38.0, -74.9, 38.1), "lies outside the coverage of US4MD81M"),
    ((-76.3, 38.7, -76.4, 38.8), "LON_MIN < LON_MAX"),
    ((-76.4, 38.7, -76.3), "four finite numbers"),
    (("a", 1, 2, 3), "four numbers"),
    ((-76.4, 95.0, -76.3, 96.0), "latitudes"),
])
def test_a_bad_bbox_is_one_error(bbox, expect):
    with pytest.raises(ChartError, match=expect):
        load_chart(CELL, bbox=bbox, resolution=50)
