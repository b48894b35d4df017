"""``rrt-gpmp2 plan|simulate --origin ... --export FILE``: files written, bad input exit 2."""

from __future__ import annotations

import json

import numpy as np
import pytest

from app.cli import main
from planner.world.georef import GeoOrigin, to_local
from planner.world.maze import load_maze_arg


def test_plan_exports_every_format(tmp_path, capsys):
    files = [tmp_path / f"m{s}" for s in (".plan", ".waypoints", ".geojson", ".gpx", ".mcap")]
    args = ["plan", "--maze", "small-perfect", "--planner", "rrt", "--time-limit", "60", "--json",
            "--origin", "47.5", "8.5", "45"]
    for f in files:
        args += ["--export", str(f)]
    assert main(args) == 0
    out = capsys.readouterr()
    result = json.loads(out.out)  # stdout stays pure JSON; the export lines go to stderr
    assert "written to" in out.err
    assert all(f.is_file() and f.stat().st_size > 0 for f in files)
    plan = json.loads(files[0].read_text())
    home = to_local(GeoOrigin(47.5, 8.5, 45), [plan["mission"]["plannedHomePosition"][:2]])[0]
    np.testing.assert_allclose(home, result["path"][0], atol=1e-3)


def test_plan_prints_the_summary_before_the_files_written(tmp_path, capsys):
    target = tmp_path / "p.mcap"
    assert main(["plan", "--maze", "small-perfect", "--planner", "rrt",
                 "--export", str(target)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("rrt on small-perfect: success")
    written = [i for i, line in enumerate(lines) if "written to" in line]
    assert written == [len(lines) - 1] and str(target) in lines[-1]


def test_simulate_gpx_has_the_sailed_track(tmp_path, capsys):
    import gpxpy

    target = tmp_path / "run.gpx"
    # the maze's own radius: its corridors are narrower than the WAM-V's mission radius
    code = main(["simulate", "--maze", "small-perfect", "--robot-radius", "0.5", "--origin",
                 "-12.0", "130.8", "--export", str(target)])
    assert code in (0, 1)  # reached or not, the sailed track is written
    gpx = gpxpy.parse(target.read_text())
    assert len(gpx.routes) == 1 and len(gpx.tracks) == 1
    points = gpx.tracks[0].segments[0].points
    assert len(points) > 10 and points[-1].time > points[0].time
    lines = capsys.readouterr().out.splitlines()
    assert "GPX 1.1 route and track written to" in lines[-1]  # after the summary
    assert lines[0].startswith("rrt-gpmp2 on small-perfect: plan success")


@pytest.mark.parametrize("args, message", [
    (["--export", "x.gpx"], "no origin"),
    (["--export", "x.kml", "--origin", "1", "2"], "unknown export format"),
    (["--origin", "1"], "LAT LON"),
    (["--origin", "95", "2", "--export", "x.plan"], "origin.lat"),
])
def test_bad_export_input_exit_code_2(tmp_path, monkeypatch, capsys, args, message):
    monkeypatch.chdir(tmp_path)
    assert main(["plan", "--maze", "small-perfect", *args]) == 2
    err = capsys.readouterr().err
    assert err.startswith("rrt-gpmp2: error:") and message in err
    assert len(err.strip().splitlines()) == 1
    assert not list(tmp_path.iterdir())  # checked before planning: nothing written


def test_mcap_needs_no_origin(tmp_path, capsys):
    target = tmp_path / "p.mcap"
    assert main(["plan", "--maze", "small-perfect", "--planner", "rrt", "--time-limit", "60",
                 "--export", str(target)]) == 0
    assert target.stat().st_size > 0


def test_a_maze_exports_its_nav2_map_without_an_origin(tmp_path, capsys):
    from nav2_reader import read_trinary

    target = tmp_path / "world.yaml"
    assert main(["plan", "--maze", "narrow-door", "--export", str(target)]) == 0
    assert "nav2 map (map_server YAML + PGM) written to" in capsys.readouterr().out
    values, doc = read_trinary(target)
    assert doc["free_thresh"] == 0.25
    assert (values == np.where(load_maze_arg("narrow-door").blocked, 100, 0)).all()
    # and --maze plans on it again (a nav2 map has no start or goal: the maze file's here)
    assert main(["plan", "--maze", str(target), "--start", "10.5", "20.5", "--goal", "49.5",
                 "20.5", "--robot-radius", "0.4"]) == 0


def test_no_path_no_file(tmp_path, capsys):
    maze = tmp_path / "split.json"
    rows = ["." * 15 + "@" + "." * 14] * 30
    maze.write_text(json.dumps({"resolution": 1.0, "rows": rows}))
    target = tmp_path / "p.mcap"
    code = main(["plan", "--maze", str(maze), "--start", "5", "15", "--goal", "25", "15",
                 "--robot-radius", "0.5", "--planner", "rrt", "--time-limit", "1",
                 "--export", str(target)])
    assert code == 1 and not target.exists()
    assert "nothing exported" in capsys.readouterr().err
