"""Exporters: every file is read back with the library made for its format."""

from __future__ import annotations

import json
from datetime import datetime, timezone

import numpy as np
import pytest

from planner import export
from planner.export.thin import headings, point_segment_distances, thin_path
from planner.world.collision import ClearanceChecker
from planner.world.georef import GeoOrigin, to_lat_lon, to_local
from planner.world.maze import Maze

ORIGIN = GeoOrigin(54.3, 10.15, 20.0)
T0 = datetime(2026, 6, 1, 12, 0, tzinfo=timezone.utc)


@pytest.fixture(scope="module")
def maze() -> Maze:
    """40 m x 40 m, a wall block in the middle: a path must go round it."""
    rows = ["." * 40 for _ in range(40)]
    rows = [r if not 10 <= i < 30 else r[:10] + "@" * 20 + r[30:] for i, r in enumerate(rows)]
    return Maze.from_rows(rows, resolution=1.0, name="block", origin=ORIGIN)


def detour(n: int = 40) -> np.ndarray:
    """West of the block from (5, 5) up to (5, 35), then east to (35, 35): densely sampled."""
    up = np.stack([np.full(n, 5.0), np.linspace(5, 35, n)], axis=1)
    east = np.stack([np.linspace(5, 35, n), np.full(n, 35.0)], axis=1)[1:]
    return np.vstack([up, east])


@pytest.fixture(scope="module")
def data(maze) -> export.MissionData:
    sailed = detour(10) + 0.3
    return export.mission_data(maze, detour(), 1.0, sailed=sailed,
                               sailed_times=np.arange(len(sailed)) * 2.0, start_time=T0)


# --------------------------------------------------------------------------- thinning
def test_thinning_keeps_the_corner_and_never_cuts_the_wall(maze):
    checker = ClearanceChecker(maze, 1.0)
    path = detour()
    thinned = thin_path(path, checker, tolerance=0.25)
    np.testing.assert_array_equal(thinned, [[5, 5], [5, 35], [35, 35]])
    # a huge tolerance would take the chord (5, 5) -> (35, 35) through the block: it may not
    wide = thin_path(path, checker, tolerance=100.0)
    assert len(wide) >= 3 and checker.path_free(wide)
    assert not checker.segment_free(path[0], path[-1])


def test_thinning_keeps_a_curve_within_the_tolerance(maze):
    checker = ClearanceChecker(maze, 0.5)
    t = np.linspace(0, np.pi / 2, 200)
    arc = np.stack([32 + 5 * np.cos(t) * 0.5, 2 + 5 * np.sin(t) * 0.5], axis=1)
    thinned = thin_path(arc, checker, tolerance=0.01)
    assert 3 < len(thinned) < len(arc)
    # every dropped vertex is within the tolerance of the thinned polyline
    dist = np.min([point_segment_distances(arc, a, b)
                   for a, b in zip(thinned[:-1], thinned[1:])], axis=0)
    assert dist.max() <= 0.01 + 1e-12


def test_headings():
    np.testing.assert_allclose(headings(np.array([[0, 0], [1, 0], [1, 1]])),
                               [0, np.pi / 2, np.pi / 2])


def test_a_colliding_path_is_refused(maze):
    with pytest.raises(ValueError, match="not free"):
        export.mission_data(maze, np.array([[5.0, 5.0], [35.0, 35.0]]), 1.0)


# --------------------------------------------------------------------------- formats
def test_qgc_plan(tmp_path, data):
    plan = json.loads(export.write(tmp_path / "m.plan", data).read_text())
    assert plan["fileType"] == "Plan" and plan["version"] == 1
    mission = plan["mission"]
    assert (mission["version"], mission["vehicleType"], mission["firmwareType"]) == (2, 11, 3)
    home = to_local(ORIGIN, [mission["plannedHomePosition"][:2]])[0]
    np.testing.assert_allclose(home, [5, 5], atol=1e-6)
    items = mission["items"]
    assert len(items) == len(data.waypoints) - 1
    for item in items:
        assert item["type"] == "SimpleItem"
        assert (item["command"], item["frame"]) == (16, 3)
        assert len(item["params"]) == 7 and item["params"][1] == 1.0  # acceptance radius
    latlon = [it["params"][4:6] for it in items]
    np.testing.assert_allclose(to_local(ORIGIN, latlon), data.waypoints[1:], atol=1e-6)


def test_qgc_wpl_through_pymavlink(tmp_path, data):
    from pymavlink import mavwp

    target = export.write(tmp_path / "m.waypoints", data)
    assert target.read_text().splitlines()[0] == "QGC WPL 110"
    loader = mavwp.MAVWPLoader()
    assert loader.load(str(target)) == len(data.waypoints)
    items = [loader.wp(i) for i in range(loader.count())]
    assert items[0].frame == 0 and items[0].current == 1
    assert all(w.command == 16 for w in items)
    assert all(w.frame == 3 for w in items[1:])
    back = to_local(ORIGIN, [[w.x, w.y] for w in items])
    np.testing.assert_allclose(back, data.waypoints, atol=0.15)  # 6 decimals of a degree


def test_geojson_is_lon_lat(tmp_path, data):
    import geojson

    text = export.write(tmp_path / "m.geojson", data).read_text()
    doc = geojson.loads(text)
    assert doc.is_valid
    doc = json.loads(text)  # geojson's loader rounds to 6 decimals again: read the digits
    line = doc["features"][0]["geometry"]
    assert line["type"] == "LineString"
    coords = np.array(line["coordinates"])
    assert len(coords) == len(data.path)
    np.testing.assert_allclose(coords[:, ::-1], to_lat_lon(ORIGIN, data.path), rtol=0,
                               atol=0.6e-7)  # 7 decimals
    assert abs(coords[0, 0] - ORIGIN.lon) < 0.01 and abs(coords[0, 1] - ORIGIN.lat) < 0.01
    assert doc["features"][2]["properties"]["role"] == "track"


def test_gpx_route_and_track(tmp_path, data):
    import gpxpy

    gpx = gpxpy.parse(export.write(tmp_path / "m.gpx", data).read_text())
    (route,) = gpx.routes
    back = to_local(ORIGIN, [[p.latitude, p.longitude] for p in route.points])
    np.testing.assert_allclose(back, data.waypoints, atol=1e-3)
    (track,) = gpx.tracks
    points = track.segments[0].points
    assert len(points) == len(data.sailed)
    assert points[0].time == T0
    assert (points[-1].time - points[0].time).total_seconds() == data.sailed_times[-1]


def test_gpx_without_a_simulation_has_no_track(tmp_path, maze):
    import gpxpy

    plain = export.mission_data(maze, detour(), 1.0)
    gpx = gpxpy.parse(export.write(tmp_path / "p.gpx", plain).read_text())
    assert len(gpx.routes) == 1 and not gpx.tracks


def test_mcap_nav_msgs_path_through_rosbags(tmp_path, data):
    from rosbags.highlevel import AnyReader

    target = export.write(tmp_path / "m.mcap", data)
    with AnyReader([target]) as reader:
        msgs = {c.topic: reader.deserialize(raw, c.msgtype)
                for c, _, raw in reader.messages()}
        types = {c.topic: c.msgtype for c in reader.connections}
    assert types == {"/plan": "nav_msgs/msg/Path", "/sailed": "nav_msgs/msg/Path"}
    path = msgs["/plan"]
    assert path.header.frame_id == "map" and len(path.poses) == len(data.path)
    xy = np.array([[p.pose.position.x, p.pose.position.y] for p in path.poses])
    np.testing.assert_allclose(xy, data.path)
    q = path.poses[0].pose.orientation  # heading north (+y) at the start
    assert 2 * np.arctan2(q.z, q.w) == pytest.approx(np.pi / 2)
    assert all(p.header.frame_id == "map" for p in path.poses)
    assert len(msgs["/sailed"].poses) == len(data.sailed)


def test_nav2_map_of_the_world_read_by_a_second_reader(tmp_path, data, maze):
    """The world (not the path) as nav2's map_server reads it: PyYAML, Pillow and nav2's
    rules restated in tests/nav2_reader.py; no origin needed."""
    from dataclasses import replace

    from nav2_reader import cell_values, read_trinary

    local = export.mission_data(replace(maze, origin=None), detour(), 1.0)
    target = export.write(tmp_path / "world.yaml", local)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["world.pgm", "world.yaml"]
    values, doc = read_trinary(target)
    assert doc == {"image": "world.pgm", "mode": "trinary", "resolution": 1.0,
                   "origin": [0.0, 0.0, 0.0], "negate": 0, "occupied_thresh": 0.65,
                   "free_thresh": 0.25}
    assert (values == np.where(maze.blocked, 100, 0)).all()
    # the map's frame is the path's (and the .mcap's): the block's cells are occupied
    assert (cell_values(values, doc, np.array([[10.5, 10.5], [29.5, 29.5]])) == 100).all()
    assert (cell_values(values, doc, detour()) == 0).all()


def test_nav2_renders_as_a_zip_of_the_yaml_and_its_image(tmp_path, data):
    import io
    import zipfile

    from nav2_reader import read_trinary

    fmt = export.format_of("x.yaml")
    assert fmt is export.format_named("nav2") and fmt.filename("block") == "block.zip"
    assert export.format_named("gpx").filename("block") == "block.gpx"
    with zipfile.ZipFile(io.BytesIO(export.render(fmt, data))) as archive:
        assert sorted(archive.namelist()) == ["block.pgm", "block.yaml"]
        archive.extractall(tmp_path)
    values, doc = read_trinary(tmp_path / "block.yaml")
    assert doc["image"] == "block.pgm" and (values == 100).sum() == 400


# --------------------------------------------------------------------------- errors
def test_a_geographic_format_needs_an_origin(tmp_path, maze):
    from dataclasses import replace

    local = export.mission_data(replace(maze, origin=None), detour(), 1.0)
    for suffix in (".plan", ".waypoints", ".geojson", ".gpx"):
        with pytest.raises(export.ExportError, match="origin"):
            export.write(tmp_path / f"x{suffix}", local)
    assert export.write(tmp_path / "x.mcap", local).stat().st_size > 0  # local frame: fine
    assert not list(tmp_path.glob(".*tmp"))  # no temp file left behind


def test_unknown_suffix(tmp_path, data):
    with pytest.raises(export.ExportError, match="unknown export format '.kml'"):
        export.write(tmp_path / "x.kml", data)
    with pytest.raises(export.ExportError, match="unknown export format 'kml'"):
        export.format_named("kml")


def test_the_export_libraries_are_in_the_base_install():
    """A fresh `pip install -e .` writes every format: no test here skips for want of one."""
    import importlib.util

    formats = (*export.FORMATS.values(), *export.BUNDLES.values())
    modules = {m for f in formats for m in f.modules}
    assert {"pyproj", "pymavlink", "geojson", "gpxpy", "rosbags", "yaml", "PIL"} <= modules
    missing = [m for m in sorted(modules) if importlib.util.find_spec(m) is None]
    assert not missing


def test_a_missing_library_names_it_and_the_fix(tmp_path, data, monkeypatch):
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "gpxpy" else real(name, *a))
    with pytest.raises(export.ExportError,
                       match=r"needs gpxpy.*reinstall rrt-gpmp2 \(pip install -e \.\)"):
        export.write(tmp_path / "x.gpx", data)
