"""``POST /api/export``: files back in every format, 422s naming the field, 501 naming the
library."""

from __future__ import annotations

import json

import numpy as np
import pytest

from planner.world.georef import GeoOrigin, to_local

ROWS = ["." * 40 if not 10 <= i < 30 else "." * 10 + "@" * 20 + "." * 10 for i in range(40)]
ORIGIN = {"lat": 54.3, "lon": 10.15, "heading_deg": 20.0}
PATH = [[5.0, 5.0], [5.0, 20.0], [5.0, 35.0], [20.0, 35.0], [35.0, 35.0]]


def body(**changes) -> dict:
    data = {"format": "plan", "path": PATH, "robot_radius": 1.0,
            "maze": {"rows": ROWS, "origin": ORIGIN, "name": "block"}}
    data.update(changes)
    return data


def test_plan_file(client):
    r = client.post("/api/export", json=body())
    assert r.status_code == 200, r.text
    assert r.headers["content-type"].startswith("application/json")
    assert r.headers["content-disposition"] == 'attachment; filename="inline.plan"'
    plan = r.json()
    assert plan["fileType"] == "Plan" and plan["mission"]["vehicleType"] == 11
    items = plan["mission"]["items"]
    assert len(items) == 2  # the straight runs thinned away: the corner and the goal
    back = to_local(GeoOrigin(**ORIGIN), [it["params"][4:6] for it in items])
    np.testing.assert_allclose(back, [[5, 35], [35, 35]], atol=1e-6)


def test_origin_in_the_request_overrides_the_maze(client):
    other = {"lat": -10.0, "lon": 20.0}
    r = client.post("/api/export", json=body(format="geojson", origin=other, name="trip"))
    assert r.status_code == 200, r.text
    assert r.headers["content-disposition"].endswith('filename="trip.geojson"')
    coords = np.array(r.json()["features"][0]["geometry"]["coordinates"])
    assert abs(coords[0, 1] + 10.0) < 0.01 and abs(coords[0, 0] - 20.0) < 0.01  # lon, lat


def test_gpx_with_the_sailed_track_and_mcap(client, tmp_path):
    import gpxpy
    from rosbags.highlevel import AnyReader

    sailed = [[5.2, 5.0], [5.3, 20.0], [20.0, 34.8]]
    r = client.post("/api/export", json=body(format="gpx", sailed=sailed,
                                             sailed_times_s=[0, 10, 25]))
    assert r.status_code == 200, r.text
    gpx = gpxpy.parse(r.text)
    assert len(gpx.routes[0].points) == 3 and len(gpx.tracks[0].segments[0].points) == 3
    r = client.post("/api/export", json=body(format="mcap", maze={"rows": ROWS}))
    assert r.status_code == 200, r.text  # a local frame: no origin needed
    target = tmp_path / "p.mcap"
    target.write_bytes(r.content)
    with AnyReader([target]) as reader:
        (conn, _, raw), = list(reader.messages())
        msg = reader.deserialize(raw, conn.msgtype)
    assert conn.msgtype == "nav_msgs/msg/Path" and len(msg.poses) == len(PATH)


def test_library_maze_by_id(client, data_dir):
    r = client.put("/api/mazes/geo-block", json={"rows": ROWS, "origin": ORIGIN})
    assert r.status_code in (200, 201), r.text
    assert client.get("/api/mazes/geo-block").json()["origin"] == ORIGIN
    r = client.post("/api/export", json=body(format="waypoints", maze=None,
                                             maze_id="geo-block"))
    assert r.status_code == 200, r.text
    assert r.text.startswith("QGC WPL 110\n") and len(r.text.splitlines()) == 4


@pytest.mark.parametrize("changes, loc", [
    ({"maze": {"rows": ROWS}}, ["body", "origin"]),
    ({"path": [[5.0, 5.0], [35.0, 35.0]]}, ["body", "path"]),
    ({"format": "kml"}, ["body", "format"]),
    ({"maze_id": "paper-1"}, ["body"]),
    ({"sailed": PATH}, ["body"]),
    ({"path": [[5.0, 5.0]]}, ["body", "path"]),
    ({"maze": {"rows": ROWS, "origin": {"lat": 91, "lon": 0}}}, ["body", "maze", "origin", "lat"]),
    ({"maze": None, "maze_id": "no-such-maze"}, ["body", "maze_id"]),
])
def test_bad_input_is_422_naming_the_field(client, changes, loc):
    r = client.post("/api/export", json=body(**changes))
    assert r.status_code == 422, r.text
    detail = r.json()["detail"]
    assert detail[0]["loc"][: len(loc)] == loc, detail


def test_a_missing_library_is_501_naming_it(client, monkeypatch):
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "gpxpy" else real(name, *a))
    r = client.post("/api/export", json=body(format="gpx"))
    assert r.status_code == 501
    assert "gpxpy" in r.json()["detail"] and "pip install -e ." in r.json()["detail"]
    assert json.loads(r.text)  # still JSON


def test_nav2_world_is_a_zip_of_its_yaml_and_image(client, tmp_path):
    """``format: nav2``: the maze as a map_server map, a zip of the YAML and its PGM, read back
    by the second reader (PyYAML, Pillow, nav2's trinary rules): the block is occupied, the
    path's cells free."""
    import io
    import zipfile

    from tests.nav2_reader import cell_values, read_trinary

    r = client.post("/api/export", json=body(format="nav2"))
    assert r.status_code == 200, r.text
    assert r.headers["content-type"].startswith("application/zip")
    assert r.headers["content-disposition"] == 'attachment; filename="inline.zip"'
    with zipfile.ZipFile(io.BytesIO(r.content)) as z:
        names = sorted(z.namelist())
        assert [n.rsplit(".", 1)[1] for n in names] == ["pgm", "yaml"]
        z.extractall(tmp_path)
    values, doc = read_trinary(tmp_path / next(n for n in names if n.endswith(".yaml")))
    assert values.shape == (40, 40) and doc["resolution"] == 1.0
    assert (cell_values(values, doc, np.array([[20.5, 20.5]])) == 100).all()  # in the block
    assert (cell_values(values, doc, np.array(PATH)) == 0).all()


def test_the_format_field_lists_nav2(client):
    schema = client.get("/openapi.json").json()["components"]["schemas"]["ExportRequest"]
    assert "nav2" in schema["properties"]["format"]["enum"]
