"""``/api/charts`` and the chart fields of plan, simulate and export: uploads of every kind
(a zip of the bundled cell, GIS files made here with pyogrio, a nav2 map written with the
library), the store's refusals (traversal, links, bombs, oversize, broken files: nothing
stored), and plans on a small window of the bundled cell (NOAA US4MD81M, not for
navigation)."""

from __future__ import annotations

import io
import stat
import zipfile
from pathlib import Path

import numpy as np
import pytest
import shapely
from pyogrio.raw import write
from pyproj import Transformer

from planner.world.charts import NOT_FOR_NAVIGATION, write_nav2
from planner.world.charts.frame import DEFAULT_RESOLUTION

CELL_DIR = Path(__file__).resolve().parents[2] / "mazes" / "charts" / "US4MD81M"
# a 4 x 4.5 km window by Poplar Island at 20 m: water west and south, the island east
BBOX = [-76.43, 38.74, -76.38, 38.78]
WINDOW = {"chart_id": "US4MD81M", "bbox": BBOX, "resolution": 20.0}
START, GOAL = [38.765, -76.42], [38.755, -76.39]
ON_LAND = [38.77, -76.385]  # Poplar Island
TOL = 0.001  # deg: the grid holds a sliver beyond the bbox's east and north edges


def _plan(client, **changes):
    body = {**WINDOW, "start_geo": START, "goal_geo": GOAL, "time_limit_s": 10.0, **changes}
    return client.post("/api/plan", json=body)


def _loc(r) -> list:
    return r.json()["detail"][0]["loc"]


def _zip(members: dict[str, bytes], *, links: tuple[str, ...] = ()) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
        for name, data in members.items():
            z.writestr(name, data)
        for name in links:
            info = zipfile.ZipInfo(name)
            info.external_attr = (stat.S_IFLNK | 0o777) << 16
            z.writestr(info, "/etc/passwd")
    return buf.getvalue()


def _put(client, chart_id: str, data: bytes):
    return client.put(f"/api/charts/{chart_id}", content=data,
                      headers={"content-type": "application/octet-stream"})


def _stored(api_settings) -> list[str]:
    root = api_settings.chart_dir
    return sorted(p.name for p in root.iterdir()) if root.is_dir() else []


@pytest.fixture
def cleanup(client):
    ids: list[str] = []
    yield ids
    for i in ids:
        client.delete(f"/api/charts/{i}")


# ----------------------------------------------------------------------------- library
def test_the_library_lists_the_bundled_cell(client):
    r = client.get("/api/charts")
    assert r.status_code == 200
    cell = next(c for c in r.json()["charts"] if c["id"] == "US4MD81M")
    assert cell == {"id": "US4MD81M", "name": "US4MD81M", "kind": "s57", "source": "bundled",
                    "read_only": True}
    assert r.json()["notice"] == NOT_FOR_NAVIGATION


def test_info_counts_the_hazards_for_the_draft(client):
    shallow = client.get("/api/charts/US4MD81M", params={"draft": 0.5}).json()
    deep = client.get("/api/charts/US4MD81M", params={"draft": 6.0, "ukc": 1.0}).json()
    assert shallow["name"] == "US4MD81M" and shallow["kind"] == "s57"
    assert (shallow["edition"], shallow["update"], shallow["scale"]) == (31, 3, 80000)
    lon0, lat0, lon1, lat1 = shallow["bounds"]
    assert lon0 < BBOX[0] < BBOX[2] < lon1 and lat0 < BBOX[1] < BBOX[3] < lat1
    assert deep["vessel"]["min_depth"] == 7.0
    assert deep["hazards"]["DEPARE"] > shallow["hazards"]["DEPARE"]
    assert shallow["hazards"]["LNDARE"] == deep["hazards"]["LNDARE"] > 0
    assert shallow["notice"] == NOT_FOR_NAVIGATION


def test_an_unknown_chart_is_a_404(client):
    assert client.get("/api/charts/no-such-chart").status_code == 404


def test_a_bundled_chart_is_read_only(client):
    assert _put(client, "US4MD81M", b"{}").status_code == 403
    assert client.delete("/api/charts/US4MD81M").status_code == 403


# ----------------------------------------------------------------------------- plan
def test_plan_on_the_bundled_cell_gives_path_geo_inside_the_window(client):
    r = _plan(client)
    assert r.status_code == 200, r.text
    data = r.json()
    assert data["status"] == "success", data["reason"]
    geo = np.array(data["path_geo"])
    assert len(geo) == len(data["path"]) >= 2
    assert np.allclose(geo[0], START, atol=1e-6) and np.allclose(geo[-1], GOAL, atol=1e-6)
    assert (geo[:, 1] >= BBOX[0] - TOL).all() and (geo[:, 1] <= BBOX[2] + TOL).all()
    assert (geo[:, 0] >= BBOX[1] - TOL).all() and (geo[:, 0] <= BBOX[3] + TOL).all()
    assert data["metrics"]["vector_clear"] is True
    assert data["provenance"]["cell"] == "US4MD81M" and data["provenance"]["update"] == 3
    assert data["notice"] == NOT_FOR_NAVIGATION


def test_a_start_on_land_is_a_422_at_start_geo(client):
    r = _plan(client, start_geo=ON_LAND)
    assert r.status_code == 422
    assert _loc(r) == ["body", "start_geo"]
    msg = r.json()["detail"][0]["msg"]
    assert "land" in msg and "nearest navigable water is" in msg


def test_a_start_too_shallow_for_the_draft_is_a_422_at_start_geo(client):
    # the start is fine for the WAM-V; for a 20 m draft the bay there is too shallow
    r = _plan(client, draft=20.0)
    assert r.status_code == 422 and _loc(r) == ["body", "start_geo"]
    assert "too shallow" in r.json()["detail"][0]["msg"]


def test_a_window_past_the_old_cap_plans_in_its_corridor(client):
    # the whole cell at 5 m (about 170 M cells) is never rasterised whole: the plan runs in
    # the window of the route's corridor, the path handed back in the whole window's frame
    r = _plan(client, bbox=[-76.58, 38.37, -76.03, 39.03], resolution=5.0)
    assert r.status_code == 200, r.text
    body = r.json()
    assert body["status"] == "success" and body["metrics"]["vector_clear"]
    assert body["path_geo"][0] == pytest.approx(START, abs=1e-6)
    assert body["path_geo"][-1] == pytest.approx(GOAL, abs=1e-6)


def test_a_window_outside_the_chart_is_a_422_at_bbox(client):
    r = _plan(client, bbox=[-70.6, 38.4, -70.5, 38.5])
    assert r.status_code == 422 and _loc(r) == ["body", "bbox"]
    assert "outside" in r.json()["detail"][0]["msg"]


@pytest.mark.parametrize(("changes", "words"), [
    ({"chart_id": "no-such-chart"}, "unknown chart"),
    ({"start_geo": None}, "start_geo and goal_geo"),
    ({"start": [10.0, 10.0]}, "not both"),
    ({"start_geo": [138.0, -76.4]}, "latitude"),
    ({"bbox": [-76.38, 38.74, -76.43, 38.78]}, "lon_min < lon_max"),
    ({"chart_id": None, "maze_id": "paper-1"}, "apply to a chart"),
])
def test_chart_fields_are_checked_at_the_boundary(client, changes, words):
    r = _plan(client, **changes)
    assert r.status_code == 422
    assert words in r.text


def test_the_chart_constants_restated_for_the_api_are_the_librarys():
    from app.schemas import chart

    assert chart.NOT_FOR_NAVIGATION == NOT_FOR_NAVIGATION
    assert chart.DEFAULT_CHART_RESOLUTION == DEFAULT_RESOLUTION


# ----------------------------------------------------------------------------- export
def test_export_from_a_chart_plan_needs_no_origin(client):
    plan = _plan(client).json()
    assert plan["status"] == "success"
    r = client.post("/api/export", json={**WINDOW, "format": "gpx", "path_geo": plan["path_geo"]})
    assert r.status_code == 200, r.text
    assert r.headers["x-notice"] == NOT_FOR_NAVIGATION
    import gpxpy

    route = gpxpy.parse(r.text).routes[0].points
    assert len(route) >= 2
    assert abs(route[0].latitude - START[0]) < 1e-5 and abs(route[0].longitude - START[1]) < 1e-5
    assert all(BBOX[0] - TOL <= p.longitude <= BBOX[2] + TOL for p in route)
    local = client.post("/api/export", json={**WINDOW, "format": "mcap", "path": plan["path"]})
    assert local.status_code == 200 and local.content[:5] == b"\x89MCAP"


def test_export_of_a_path_across_land_is_a_422_at_path_geo(client):
    r = client.post("/api/export", json={**WINDOW, "format": "geojson",
                                         "path_geo": [START, ON_LAND]})
    assert r.status_code == 422 and _loc(r) == ["body", "path_geo"]


def test_export_offers_every_format_of_the_planners_registry(client):
    from planner import export

    schema = client.get("/openapi.json").json()["components"]["schemas"]["ExportRequest"]
    assert schema["properties"]["format"]["enum"] == [*export.FORMATS, *export.BUNDLES]
    r = client.post("/api/export", json={**WINDOW, "format": "kml", "path_geo": [START, GOAL]})
    assert r.status_code == 422 and _loc(r) == ["body", "format"]


# ----------------------------------------------------------------------------- simulate
def test_simulate_a_plan_on_a_chart(client):
    near = [START[0] - 0.002, START[1] + 0.003]  # about 300 m south-east, open water
    r = client.post("/api/simulate", json={
        "plan": {**WINDOW, "start_geo": START, "goal_geo": near, "time_limit_s": 10.0},
        "max_time_s": 400.0})
    assert r.status_code == 200, r.text
    data = r.json()
    assert data["status"] == "success", data["reason"]
    assert data["mission"]["reached_goal"] is True
    assert len(data["path_geo"]) == len(data["path"])
    assert len(data["sailed_geo"]) == len(data["mission"]["real_path"])
    assert data["notice"] == NOT_FOR_NAVIGATION and data["provenance"]["cell"] == "US4MD81M"


def test_simulate_a_chart_plan_from_land_is_a_422_inside_plan(client):
    r = client.post("/api/simulate", json={
        "plan": {**WINDOW, "start_geo": ON_LAND, "goal_geo": GOAL}})
    assert r.status_code == 422 and _loc(r) == ["body", "plan", "start_geo"]


# ----------------------------------------------------------------------------- uploads
def test_upload_the_bundled_cell_as_a_zip_then_delete_it(client, cleanup):
    members = {f"ENC_ROOT/US4MD81M/{p.name}": p.read_bytes()
               for p in sorted(CELL_DIR.glob("US4MD81M.00*"))}
    r = _put(client, "my-cell", _zip(members))
    assert r.status_code == 201, r.text
    saved = r.json()
    assert saved["created"] is True and saved["chart"]["kind"] == "s57"
    assert saved["info"]["name"] == "US4MD81M" and saved["info"]["update"] == 3
    listed = {c["id"]: c for c in client.get("/api/charts").json()["charts"]}
    assert listed["my-cell"]["source"] == "stored" and not listed["my-cell"]["read_only"]
    assert _put(client, "my-cell", _zip(members)).status_code == 200  # replaced
    assert client.delete("/api/charts/my-cell").status_code == 204
    assert client.get("/api/charts/my-cell").status_code == 404
    assert client.delete("/api/charts/my-cell").status_code == 404


CENTRE = (-76.30, 38.80)  # lon, lat: an island made up in the bay


def _island_wkb(crs: str) -> np.ndarray:
    """A 400 m square island at ``CENTRE``, in ``crs`` metres."""
    x, y = Transformer.from_crs(4326, crs, always_xy=True).transform(*CENTRE)
    return np.array([shapely.to_wkb(shapely.box(x - 200, y - 200, x + 200, y + 200))],
                    dtype=object)


def _gis_file(tmp_path: Path, name: str, driver: str, crs: str) -> bytes:
    path = tmp_path / name
    write(path, _island_wkb(crs), [np.array(["land"], dtype=object)], ["kind"], driver=driver,
          crs=crs, geometry_type="Polygon")
    return path.read_bytes()


@pytest.mark.parametrize(("name", "driver", "crs"), [
    ("island.geojson", "GeoJSON", "EPSG:3857"), ("island.gpkg", "GPKG", "EPSG:32618")])
def test_upload_a_gis_layer_and_plan_round_its_island(client, cleanup, tmp_path, name, driver,
                                                      crs):
    chart_id = f"island-{driver.lower()}"
    cleanup.append(chart_id)
    r = _put(client, chart_id, _gis_file(tmp_path, name, driver, crs))
    assert r.status_code == 201, r.text
    info = r.json()["info"]
    assert info["kind"] == "gis" and sum(info["hazards"].values()) == 1
    lon0, lat0, lon1, lat1 = info["bounds"]
    assert lon0 < CENTRE[0] < lon1 and lat0 < CENTRE[1] < lat1
    window = {"chart_id": chart_id, "bbox": [-76.31, 38.795, -76.29, 38.805], "resolution": 10.0}
    west, east = [CENTRE[1], -76.307], [CENTRE[1], -76.293]
    r = client.post("/api/plan", json={**window, "start_geo": west, "goal_geo": east})
    assert r.status_code == 200 and r.json()["status"] == "success", r.text
    path = np.array(r.json()["path_geo"])
    assert np.abs(path[:, 0] - CENTRE[1]).max() > lat1 - CENTRE[1]  # round it, not through
    r = client.post("/api/plan", json={**window, "start_geo": [CENTRE[1], CENTRE[0]],
                                       "goal_geo": east})
    assert r.status_code == 422 and _loc(r) == ["body", "start_geo"]


def _nav2_zip(tmp_path: Path) -> bytes:
    grid = np.zeros((40, 60), dtype=bool)
    grid[5:35, 30] = True  # a wall with gaps at both ends
    yaml_path = tmp_path / "room.yaml"
    image = write_nav2(yaml_path, grid, resolution=0.5)
    return _zip({"maps/room.yaml": yaml_path.read_bytes(),
                 f"maps/{image.name}": image.read_bytes()})


def test_upload_a_nav2_map_and_plan_on_it_in_metres(client, cleanup, tmp_path):
    cleanup.append("room")
    r = _put(client, "room", _nav2_zip(tmp_path))
    assert r.status_code == 201, r.text
    info = r.json()["info"]
    assert info["kind"] == "nav2" and info["size"] == [60, 40] and info["resolution"] == 0.5
    assert info["hazards"]["NAV2_OCCUPIED"] == 30
    body = {"chart_id": "room", "start": [5.0, 10.0], "goal": [25.0, 10.0], "robot_radius": 0.4}
    r = client.post("/api/plan", json=body)
    assert r.status_code == 200 and r.json()["status"] == "success", r.text
    assert r.json()["path_geo"] == [] and r.json()["notice"] == NOT_FOR_NAVIGATION
    r = client.post("/api/plan", json={**body, "bbox": BBOX})
    assert r.status_code == 422 and _loc(r) == ["body", "bbox"]
    r = client.post("/api/export", json={"chart_id": "room", "format": "gpx",
                                         "path": [[5.0, 10.0], [5.0, 12.0]]})
    assert r.status_code == 422 and _loc(r) == ["body", "format"]


def _refused(client, api_settings, data: bytes, words: str, status: int = 422) -> None:
    """The upload is refused with ``words`` in the message, and nothing is left stored."""
    before = _stored(api_settings)
    r = _put(client, "refused", data)
    assert r.status_code == status, r.text
    assert words in r.json()["detail"][0]["msg"]
    assert client.get("/api/charts/refused").status_code == 404
    assert _stored(api_settings) == before  # no temp folder left behind either


@pytest.mark.parametrize(("members", "words"), [
    ({"../evil.000": b"x"}, "outside the chart's folder"),
    ({"/abs/evil.000": b"x"}, "outside the chart's folder"),
    ({"a/../../evil.000": b"x"}, "outside the chart's folder"),
    ({"notes.txt": b"hello"}, "no S-57 base cell"),
    ({"a.000": b"x", "b.000": b"y"}, "2 charts"),
    ({"junk.000": b"\x00" * 4096}, "not a readable S-57 cell"),
    ({"m.yaml": b"image: ../../etc/passwd\nresolution: 1\n"}, "m.yaml"),
])
def test_a_bad_zip_is_a_422_and_leaves_nothing(client, api_settings, tmp_path, members, words):
    _refused(client, api_settings, _zip(members), words)
    assert not (api_settings.chart_dir.parent / "evil.000").exists()
    assert not Path("/abs/evil.000").exists()


def test_a_symbolic_link_in_a_zip_is_a_422(client, api_settings):
    _refused(client, api_settings, _zip({"c.000": b"x"}, links=("c.001",)), "symbolic link")


def test_a_zip_bomb_is_refused_before_it_unpacks(client, api_settings):
    bomb = _zip({"bomb.000": b"\x00" * (20 * 2**20)})
    assert len(bomb) < 100_000
    _refused(client, api_settings, bomb, "zip bomb")


def test_a_zip_of_too_many_members_is_a_422(client, api_settings, monkeypatch):
    monkeypatch.setattr(api_settings, "max_chart_members", 3)
    _refused(client, api_settings, _zip({f"n{i}.txt": b"x" for i in range(4)}), "4 members")


def test_a_zip_unpacking_past_the_total_cap_is_a_422(client, api_settings, monkeypatch):
    monkeypatch.setattr(api_settings, "max_chart_unzipped_bytes", 10_000)
    data = _zip({"a.000": np.random.default_rng(0).bytes(6000),
                 "a.001": np.random.default_rng(1).bytes(6000)})
    _refused(client, api_settings, data, "over the limit of 10000")


def test_an_oversize_upload_is_a_413(client, api_settings, monkeypatch):
    monkeypatch.setattr(api_settings, "max_chart_bytes", 2048)
    _refused(client, api_settings, b"{" + b" " * 4096 + b"}", "over the limit of 2048", 413)


def test_bytes_that_are_no_chart_are_a_422(client, api_settings):
    _refused(client, api_settings, b"hello, world", "not a chart the store takes")
    _refused(client, api_settings, b'{"type": "FeatureCollection"', "refused.geojson")
