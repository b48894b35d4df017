"""``rrt-gpmp2 chart`` and ``plan`` / ``simulate --chart``: info, planning, sailing and
exporting on the bundled ENC cell (not for navigation)."""

from __future__ import annotations

import contextlib
import io
import json
import re
from pathlib import Path

import numpy as np
import pytest
from nav2_reader import cell_values, read_trinary

from app.cli import main
from app.cli.chart_args import RESOLUTION_DEFAULT, UKC_DEFAULT

CELL = str(Path(__file__).resolve().parents[1] / "mazes/charts/US4MD81M/US4MD81M.000")
POPLAR = ["--bbox", "-76.43", "38.73", "-76.33", "38.80", "--resolution", "20"]
ACROSS = ["--start-geo", "38.765", "-76.42", "--goal-geo", "38.765", "-76.345"]
START, GOAL = (38.765, -76.42), (38.765, -76.345)
# a short leg west of Poplar Island, sailed in a few hundred simulated seconds
WEST = ["--bbox", "-76.43", "38.75", "-76.39", "38.78", "--resolution", "20"]
WEST_LEG = ["--start-geo", "38.765", "-76.42", "--goal-geo", "38.762", "-76.41"]
EXPORTS = (".plan", ".waypoints", ".geojson", ".gpx", ".mcap", ".yaml")


def one_line_error(capsys) -> str:
    err = capsys.readouterr().err
    assert err.startswith("rrt-gpmp2: error:") and err.count("\n") == 1, err
    assert "Traceback" not in err
    return err


def test_chart_info_prints_the_cell_and_every_hazard_class(capsys):
    assert main(["chart", "info", CELL, "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["name"] == "US4MD81M" and info["update"] == 3
    assert info["notice"] == "NOT FOR NAVIGATION"
    assert info["hazards"]["LNDARE"] > 0 and "DEPARE" in info["hazards"]
    assert main(["chart", "info", CELL]) == 0
    assert "NOT FOR NAVIGATION" in capsys.readouterr().out


@pytest.fixture(scope="module")
def poplar(tmp_path_factory):
    """``plan --chart`` across Poplar Island with --json and every export:
    ``(JSON, {suffix: file}, stderr)``."""
    folder = tmp_path_factory.mktemp("poplar")
    files = {s: folder / f"route{s}" for s in EXPORTS}
    argv = ["plan", "--chart", CELL, *POPLAR, *ACROSS, "--json"]
    for f in files.values():
        argv += ["--export", str(f)]
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(argv)
    assert code == 0, err.getvalue()
    return json.loads(out.getvalue()), files, err.getvalue()


def test_plan_on_a_chart_gives_path_geo_and_the_provenance(poplar):
    out, _, _ = poplar
    assert out["status"] == "success"
    geo, path = np.array(out["path_geo"]), np.array(out["path"])
    assert geo.shape == path.shape
    assert np.allclose(geo[0], START, atol=1e-5) and np.allclose(geo[-1], GOAL, atol=1e-5)
    lon0, lat0, lon1, lat1 = (float(v) for v in POPLAR[1:5])
    assert ((lat0 <= geo[:, 0]) & (geo[:, 0] <= lat1)).all()
    assert ((lon0 <= geo[:, 1]) & (geo[:, 1] <= lon1)).all()
    # the exact distance to the chart's vector hazards keeps the vessel's radius
    assert out["metrics"]["vector_clear"] is True
    assert out["metrics"]["vector_clearance_m"] >= 3.2
    assert out["provenance"]["cell"] == "US4MD81M" and out["provenance"]["update"] == 3
    assert out["notice"] == "NOT FOR NAVIGATION"


def test_chart_plan_is_plan_with_chart(capsys, tmp_path):
    gpx = tmp_path / "route.gpx"
    code = main(["chart", "plan", CELL, *WEST, *WEST_LEG, "--planner", "rrt", "--seed", "4",
                 "--time-limit", "30", "--json", "--export", str(gpx)])
    out = json.loads(capsys.readouterr().out)
    assert code == 0 and out["status"] == "success" and out["notice"] == "NOT FOR NAVIGATION"
    assert out["metrics"]["planner"] == "rrt" and out["metrics"]["vector_clear"] is True
    assert np.allclose(out["path_geo"][0], START, atol=1e-5)
    assert np.allclose(out["path_geo"][-1], (38.762, -76.41), atol=1e-5)
    assert gpx.read_text().startswith("<?xml")


def test_the_text_answer_says_not_for_navigation(capsys):
    assert main(["plan", "--chart", CELL, *WEST, *WEST_LEG]) == 0
    out = capsys.readouterr().out
    assert "chart US4MD81M (S-57 ENC, edition 31 update 3): NOT FOR NAVIGATION" in out
    assert re.search(r"clear of the chart's vectors by \d+\.\d m \(robot radius 3\.23 m\)", out)


def test_every_export_format_from_a_chart_mission(poplar):
    import gpxpy
    from pymavlink import mavwp
    from rosbags.highlevel import AnyReader

    out, files, err = poplar
    assert all(f.is_file() and f.stat().st_size > 0 for f in files.values())
    assert err.count("written to") == len(EXPORTS)
    path = np.array(out["path"])
    plan = json.loads(files[".plan"].read_text())
    assert np.allclose(plan["mission"]["plannedHomePosition"][:2], START, atol=1e-6)
    loader = mavwp.MAVWPLoader()
    loader.load(str(files[".waypoints"]))
    last = loader.wp(loader.count() - 1)
    assert np.allclose([last.x, last.y], GOAL, atol=1e-5)
    line = json.loads(files[".geojson"].read_text())["features"][0]["geometry"]
    assert np.allclose(np.array(line["coordinates"])[:, ::-1], out["path_geo"], atol=1e-6)
    route = gpxpy.parse(files[".gpx"].read_text()).routes[0].points
    assert np.allclose([route[0].latitude, route[0].longitude], START, atol=1e-6)
    with AnyReader([files[".mcap"]]) as reader:
        (msg,) = [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages()]
    xy = np.array([[p.pose.position.x, p.pose.position.y] for p in msg.poses])
    assert np.allclose(xy, path, atol=1e-4)


def test_the_nav2_export_is_the_world_planned_on(poplar):
    """Read by the second reader (PyYAML, Pillow, nav2's rules restated): the chart's raster,
    thresholds 0.65 / 0.25, in the frame of the path (and of the .mcap)."""
    from planner.charts_mission import load_chart

    out, files, _ = poplar
    values, doc = read_trinary(files[".yaml"])
    assert doc["image"] == "route.pgm" and (files[".yaml"].parent / "route.pgm").is_file()
    assert (doc["occupied_thresh"], doc["free_thresh"], doc["negate"]) == (0.65, 0.25, 0)
    assert doc["resolution"] == 20.0 and doc["origin"] == [0.0, 0.0, 0.0]
    assert files[".yaml"].read_text().startswith("# US4MD81M: ")
    assert "NOT FOR NAVIGATION" in files[".yaml"].read_text().splitlines()[0]
    bbox = [float(v) for v in POPLAR[1:5]]
    world = load_chart(CELL, bbox=bbox, resolution=20.0)
    assert (values == np.where(world.maze.blocked, 100, 0)).all()  # no unknown cell
    assert 0 < (values == 100).mean() < 1
    assert (cell_values(values, doc, np.array(out["path"])) == 0).all()


def test_simulate_sails_the_chart(capsys, tmp_path):
    import gpxpy

    gpx, nav2 = tmp_path / "run.gpx", tmp_path / "world.yaml"
    code = main(["simulate", "--chart", CELL, *WEST, *WEST_LEG, "--json",
                 "--export", str(gpx), "--export", str(nav2)])
    out = json.loads(capsys.readouterr().out)
    assert code == 0, out["reason"]
    assert out["mission"]["reached_goal"] and not out["mission"]["hull_collision"]
    assert out["plan"]["metrics"]["vector_clear"] is True
    geo = np.array(out["path_geo"])
    assert len(geo) == len(out["path"]) and np.allclose(geo[-1], (38.762, -76.41), atol=1e-5)
    assert out["provenance"]["cell"] == "US4MD81M" and out["notice"] == "NOT FOR NAVIGATION"
    assert len(gpxpy.parse(gpx.read_text()).tracks) == 1  # the sailed track
    values, doc = read_trinary(nav2)
    assert doc["resolution"] == 20.0 and (values == 100).any()


@pytest.mark.parametrize("command", [["plan", "--chart", CELL], ["chart", "plan", CELL],
                                     ["simulate", "--chart", CELL]])
def test_a_start_on_land_says_so_and_how_far_the_water_is(capsys, command):
    argv = [*command, *POPLAR, "--start-geo", "38.78", "-76.38", "--goal-geo", "38.765",
            "-76.345"]
    assert main(argv) == 2
    err = one_line_error(capsys)
    assert "start (38.78000 N, 76.38000 W) is on land (LNDARE)" in err
    far = re.search(r"the nearest navigable water is (\d+) m away", err)
    assert far and int(far.group(1)) > 0


def test_a_goal_too_shallow_for_the_draft_says_so(capsys):
    flats = ["--bbox", "-76.42", "38.60", "-76.28", "38.70", "--resolution", "20"]
    argv = ["plan", "--chart", CELL, *flats, "--start-geo", "38.66", "-76.41",
            "--goal-geo", "38.64538", "-76.37749"]
    assert main([*argv, "--draft", "2", "--planner", "rrt"]) == 2
    err = one_line_error(capsys)
    assert "goal (38.64538 N, 76.37749 W) is in water too shallow for the draft" in err
    assert "the vessel needs 2.5 m: draft 2 + under-keel clearance 0.5" in err
    assert re.search(r"the nearest navigable water is \d+ m away", err)


@pytest.mark.parametrize("argv, words", [
    (["plan", "--chart", CELL, "--maze", "paper-1", *ACROSS], "--maze and --chart are exclusive"),
    (["simulate", "--maze", "paper-1", "--chart", CELL], "--maze and --chart are exclusive"),
    (["plan"], "give --maze FILE"),
    (["plan", "--maze", "paper-1", "--start-geo", "1", "2"], "--start-geo goes with --chart"),
    (["simulate", "--maze", "paper-1", "--draft", "2"], "--draft goes with --chart"),
    (["plan", "--chart", CELL, "--start-geo", "38.765", "-76.42"],
     "--chart needs --goal-geo LAT LON"),
    (["plan", "--chart", CELL, *ACROSS, "--start", "1", "2"], "--start goes with --maze"),
    (["chart", "plan", CELL, *ACROSS, "--origin", "1", "2"], "--origin goes with --maze"),
    (["chart", "plan", CELL, *POPLAR, *ACROSS, "--export", "/no/such/folder/x.gpx"],
     "does not exist"),
    (["plan", "--chart", CELL, *POPLAR, *ACROSS, "--draft", "-1"],
     "vessel draft must be a finite number of metres >= 0"),
])
def test_a_wrong_mix_of_options_is_one_line_and_exit_2(capsys, argv, words):
    assert main(argv) == 2
    assert words in one_line_error(capsys)


def test_a_file_that_is_not_a_chart_is_one_line(capsys, tmp_path):
    bad = tmp_path / "x.000"
    bad.write_bytes(b"not an ENC")
    assert main(["chart", "info", str(bad)]) == 2
    one_line_error(capsys)


def test_the_vessel_options_say_where_their_defaults_come_from(capsys):
    from planner.world.charts.frame import DEFAULT_RESOLUTION
    from planner.world.charts.hazards import DEFAULT_UKC

    assert (UKC_DEFAULT, RESOLUTION_DEFAULT) == (DEFAULT_UKC, DEFAULT_RESOLUTION)
    for command in (["plan"], ["simulate"], ["chart", "plan"]):
        with pytest.raises(SystemExit) as done:
            main([*command, "--help"])
        assert done.value.code == 0
        text = " ".join(capsys.readouterr().out.split())
        assert "draft, m (default: the vrx-classic WAM-V 20 preset's, planner/usv/params.py: " \
               "0.52)" in text
        assert "overhead cables (default: the vrx-classic WAM-V 20 preset's, " \
               "planner/usv/params.py: 1.8)" in text
        assert "under-keel clearance kept beyond the draft, m (default 0.5)" in text
        assert "the hull's reach plus the tracking margin, as simulate uses (3.23 m)" in text
        assert "--start-geo LAT LON" in text and "--bbox LON_MIN LAT_MIN LON_MAX LAT_MAX" in text


def test_plan_on_a_nav2_map_keeps_out_of_unknown_cells(capsys, tmp_path):
    """A wall of unknown cells with a gap at its top: the path goes through the gap."""
    from planner.world.charts import write_nav2

    blocked = np.zeros((30, 40), dtype=bool)
    unknown = np.zeros_like(blocked)
    unknown[6:, 19:22] = True  # rows from the top: the gap is at the highest y
    write_nav2(tmp_path / "map.yaml", blocked, resolution=1.0, unknown=unknown)
    code = main(["plan", "--maze", str(tmp_path / "map.yaml"), "--start", "5", "5",
                 "--goal", "35", "5", "--robot-radius", "0.5", "--planner", "rrt",
                 "--time-limit", "30", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert code == 0 and out["status"] == "success"
    values, doc = read_trinary(tmp_path / "map.yaml")
    path = np.array(out["path"])
    dense = np.concatenate([np.linspace(a, b, 20) for a, b in zip(path[:-1], path[1:])])
    assert (cell_values(values, doc, dense) == 0).all()
    assert dense[:, 1].max() > 24  # over the top of the wall

