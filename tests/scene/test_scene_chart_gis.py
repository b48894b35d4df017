"""GIS layers and nav2 maps in the scene's Chart tab (issue 29's Scene part): a GeoJSON or a
GeoPackage of land polygons stored as ``PUT /api/charts/{id}`` leaves it opens on a default
window round its extent (cut to a few km, the raster kept modest), drawn as land over water
with no depth bands (the legend says so), and is planned on and checked against its vectors;
a nav2 map, which has no latitudes, opens as a plain maze in metres. The GIS files are made
here with pyogrio."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from pyogrio.raw import write
from pyproj import Transformer
from scene_helpers import plan_and_wait, session_of, wait_for

from app.chart_store import ChartStore
from app.scene import SceneApp
from app.scene.charts import (
    CHARTS_DIR,
    DEFAULT_SPAN_M,
    GIS_CELLS,
    ChartSource,
    harbour,
    store_charts,
)
from planner.world.charts import write_nav2
from planner.world.charts.picture import LAND, WATER

CENTRE = (-76.30, 38.80)  # lon, lat: islands made up in the bay


def _write_layer(path, polygons_m, crs: str, driver: str) -> None:
    """``polygons_m``: shapely polygons in metres from CENTRE, written in ``crs``."""
    to = Transformer.from_crs(4326, crs, always_xy=True)
    x0, y0 = to.transform(*CENTRE)
    geoms = [shapely.affinity.translate(g, x0, y0) for g in polygons_m]
    write(path, np.array([shapely.to_wkb(g) for g in geoms], dtype=object),
          [np.array(["land"] * len(geoms), dtype=object)], ["kind"], driver=driver, crs=crs,
          geometry_type="Polygon")


def _island(half: float) -> shapely.Polygon:
    return shapely.box(-half, -half, half, half)


@pytest.fixture
def store(tmp_path) -> ChartStore:
    """A chart store holding, as uploads leave them: ``island`` (a GeoJSON in Web Mercator:
    a 400 m island and a 200 m islet 600 m east of it), ``coast`` (a GeoPackage in UTM 18N
    spanning 12 km) and ``pier`` (a nav2 map)."""
    root = tmp_path / "charts"
    (root / "island").mkdir(parents=True)
    # Web Mercator metres are not ground metres at 38.8 N: scale them so they are
    k = 1 / math.cos(math.radians(CENTRE[1]))
    _write_layer(root / "island" / "island.geojson",
                 [shapely.affinity.scale(g, k, k, origin=(0, 0))
                  for g in (_island(200), shapely.box(500, -100, 700, 100))],
                 "EPSG:3857", "GeoJSON")
    (root / "coast").mkdir()
    _write_layer(root / "coast" / "coast.gpkg",
                 [shapely.box(-6000, -6000, -5000, 6000), shapely.box(5000, -6000, 6000, 6000),
                  _island(150)], "EPSG:32618", "GPKG")
    (root / "pier").mkdir()
    grid = np.zeros((40, 60), dtype=bool)
    grid[10:30, 25:28] = True
    write_nav2(root / "pier" / "pier.yaml", grid, resolution=0.5)
    return ChartStore(root, CHARTS_DIR)


@pytest.fixture
def app(server, pool, narrow_door, store, browser):
    a = SceneApp(server, pool, maze=narrow_door, plan_on_connect=False, live=False,
                 charts=store_charts(store))
    yield a
    a.close()


def _entry(store: ChartStore, chart_id: str) -> ChartSource:
    return next(e for e in store_charts(store)() if e.id == chart_id)


def _lat_lon(lon_m: float, lat_m: float) -> tuple[float, float]:
    """lat, lon of a point ``lon_m`` m east and ``lat_m`` m north of CENTRE."""
    lat = CENTRE[1] + lat_m / 111_320.0
    return lat, CENTRE[0] + lon_m / (111_320.0 * math.cos(math.radians(CENTRE[1])))


def test_gis_layers_and_nav2_maps_of_the_store_are_listed(store) -> None:
    listing = store_charts(store)()
    kinds = {e.id: e.kind for e in listing}
    assert kinds == {"US4MD81M": "s57", "coast": "gis", "island": "gis", "pier": "nav2"}
    labels = {e.id: e.label for e in listing}
    assert labels["island"] == "island (stored, GIS layer)"
    assert "nav2 map: a maze in metres" in labels["pier"]


def test_a_small_layer_opens_whole_with_a_margin_at_a_fine_cell(store) -> None:
    home = harbour(_entry(store, "island"))
    lon0, lat0, lon1, lat1 = home.bbox
    w = (lon1 - lon0) * 111_320.0 * math.cos(math.radians(CENTRE[1]))
    h = (lat1 - lat0) * 111_320.0
    # the features span 900 x 400 m: 100 m more on each side
    assert w == pytest.approx(1100, rel=0.02) and h == pytest.approx(600, rel=0.02)
    assert lon0 < CENTRE[0] - 0.002 and lon1 > CENTRE[0] + 0.008  # the islet inside
    assert home.resolution < 5.0 and max(w, h) / home.resolution <= GIS_CELLS * 1.05


def test_a_large_layer_is_cut_round_its_centre(store) -> None:
    home = harbour(_entry(store, "coast"))
    lon0, lat0, lon1, lat1 = home.bbox
    w = (lon1 - lon0) * 111_320.0 * math.cos(math.radians(CENTRE[1]))
    h = (lat1 - lat0) * 111_320.0
    assert w == pytest.approx(DEFAULT_SPAN_M, rel=0.01)
    assert h == pytest.approx(DEFAULT_SPAN_M, rel=0.01)
    assert (lon0 + lon1) / 2 == pytest.approx(CENTRE[0], abs=1e-3)
    assert (lat0 + lat1) / 2 == pytest.approx(CENTRE[1], abs=1e-3)
    assert home.resolution == 5.0  # 600 x 600 cells


def test_a_gis_layer_opens_drawn_as_land_without_depths(app, browser) -> None:
    s = session_of(app)
    opened = s.charts.open("island")
    assert opened is not None and s.charts.active and s.maze_name == "island"
    world = opened.world
    np.testing.assert_array_equal(s.grid, world.maze.blocked)
    pic = opened.picture
    # the island is land, the water round it plain water: no bands, no coverage grey
    centre = world.to_local(np.array([[CENTRE[1], CENTRE[0]]]))[0]
    assert pic.colour_at(centre) == LAND
    assert pic.colour_at(world.to_local(np.array([_lat_lon(-260, 0)]))[0]) == WATER
    assert set(map(tuple, pic.image.reshape(-1, 3))) == {LAND, WATER}
    legend = s.ui.chart.legend.content
    assert "no depths" in legend and "land (layer island)" in legend
    assert "GIS layer" in s.ui.chart.provenance.content
    assert "EPSG:3857" in s.ui.chart.provenance.content
    assert "NOT FOR NAVIGATION" in s.ui.chart_notice.content
    # the chart's words for the island, and a plan round it checked against the vectors
    assert "on a hazard (island)" in s.endpoint_problem(tuple(centre))
    for name, ll in (("start", _lat_lon(-260, 0)), ("goal", _lat_lon(350, 0))):
        assert s.move_endpoint(name, tuple(world.to_local(np.array([ll]))[0]))
    s.wait_idle()
    result = plan_and_wait(s)
    assert world.check_path(result.path).clear
    assert "clear of the chart's hazards" in s.ui.status.content
    s.wait_idle()


def test_picking_a_chart_fills_in_its_own_window(app, store) -> None:
    s = session_of(app)
    tab = s.ui.chart
    label = _entry(store, "island").label
    tab.chart.value = label
    tab._show_window(tab.charts[label])  # what the dropdown's callback does for the browser
    assert tab.bbox.value.split()[0].startswith("-76.30")
    assert tab.resolution.value == harbour(_entry(store, "island")).resolution
    s.wait_idle()


def test_a_nav2_map_opens_as_a_plain_maze_in_metres(app, browser) -> None:
    s = session_of(app)
    assert s.charts.open("pier") is None  # no chart: a maze
    s.wait_idle()
    assert not s.charts.active and s.maze_name == "pier"
    assert s.grid.shape == (40, 60) and s.resolution == 0.5 and s.walls == 60
    assert s.origin is None  # no latitudes: the geographic formats are not offered
    assert "gpx" not in s.ui.plan.export_format.options
    assert not s.ui.chart_notice.visible and s.charts.view.image is None
    wait_for(lambda: any(m.get("type") == "NotificationShowMessage"
                         and "has no latitudes" in str(m) for m in browser.messages),
             what="the notification saying so")
    # a maze like any: a click paints
    walls = s.walls
    s.click((5.0, 5.0))
    assert s.walls > walls
