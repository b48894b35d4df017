"""Tests for app.cli: the ``rrt-gpmp2 plan`` command."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from app.cli import build_parser, main
from planner.world.maze import bundled_maze_path, load_maze

ROOT = Path(__file__).resolve().parents[1]


def test_plan_json_in_a_subprocess(brute):
    proc = subprocess.run(
        [sys.executable, "-m", "app.cli", "plan", "--maze", "small-perfect", "--json"],
        capture_output=True, text=True, timeout=120, cwd=ROOT,
    )
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert set(data) >= {"status", "reason", "path", "metrics"}
    assert data["status"] == "success" and data["reason"] is None
    assert data["trace"] is None  # only with --trace
    maze = load_maze(bundled_maze_path("small-perfect"))
    path = np.array(data["path"])
    assert np.hypot(*(path[0] - maze.start)) < 1e-3
    assert np.hypot(*(path[-1] - maze.goal)) < 1e-3
    # the printed path is rounded to 0.1 mm: allow for that in the clearance
    assert brute.path_clearance(maze, path, maze.robot_radius) >= maze.robot_radius - 1e-3
    metrics = data["metrics"]
    assert metrics["path_length_m"] == pytest.approx(
        float(np.hypot(*np.diff(path, axis=0).T).sum()), rel=1e-4
    )
    assert metrics["planner"] == "rrt-gpmp2" and metrics["success"] is True


def test_plan_json_with_trace_in_process(capsys):
    code = main(["plan", "--maze", "narrow-door", "--json", "--trace", "--init", "straight",
                 "--seed", "2", "--time-limit", "20"])
    out = capsys.readouterr().out
    assert code == 0
    data = json.loads(out)
    kinds = {e["kind"] for e in data["trace"]["events"]}
    assert {"initial_path", "gpmp2_iterate", "collision_part", "rrt_tree", "final_path"} <= kinds
    assert data["metrics"]["init"] == "straight"


def test_plan_text_output(capsys):
    code = main(["plan", "--maze", "small-perfect", "--planner", "rrt"])
    out = capsys.readouterr().out
    assert code == 0
    assert out.startswith("rrt on small-perfect: success")
    assert "length" in out and "min clearance" in out
    line = next(x for x in out.splitlines() if x.strip().startswith("total "))
    total, body = line.strip().removeprefix("total ").split(" ms = ")
    parts = [float(p.rsplit(" ", 1)[1]) for p in body.split(" + ")]
    assert len(parts) == 7 and abs(sum(parts) - float(total)) < 1e-6  # the parts add up
    assert "RRT " in body and "World/SDF" in body


def test_text_output_names_sharp_turns_and_the_time_limit(capsys):
    assert main(["plan", "--maze", "small-perfect", "--planner", "rrt"]) == 0
    out = capsys.readouterr().out
    assert re.search(r"\n  \d+ turns? sharper than 30 deg/m, the sharpest \d+ deg/m at", out)
    assert main(["plan", "--maze", "rooms", "--time-limit", "1e-6"]) == 0
    out = capsys.readouterr().out
    assert "time limit reached: GPMP2 stopped after 0 iteration(s)" in out
    assert main(["plan", "--maze", "rooms"]) == 0
    out = capsys.readouterr().out
    assert "sharper than" not in out and "time limit" not in out


def test_turning_radius_option(capsys):
    code = main(["plan", "--maze", "rooms", "--json", "--turning-radius", "0"])
    assert code == 0
    assert json.loads(capsys.readouterr().out)["metrics"]["turning_radius_m"] == 0.0
    code = main(["plan", "--maze", "rooms", "--turning-radius", "-1"])
    assert code == 2
    assert capsys.readouterr().err.startswith("rrt-gpmp2: error: turning_radius: ")


def test_plot_writes_a_png(tmp_path, capsys):
    out = tmp_path / "figure.png"
    code = main(["plan", "--maze", "small-perfect", "--plot", str(out)])
    assert code == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with Image.open(out) as image:
        assert image.width > 200 and image.height > 200
        colours = image.convert("RGB").getcolors(maxcolors=1 << 20)
        assert colours is not None and len(colours) > 10  # a drawing, not a blank canvas
    assert f"figure written to {out}" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("args", "field"),
    [
        (["--start", "-5", "3"], "start"),
        (["--start", "0.5", "0.5"], "start"),  # in the border wall
        (["--goal", "100", "4"], "goal"),
    ],
)
def test_bad_endpoint_exit_code_2(args, field, capsys):
    code = main(["plan", "--maze", "small-perfect", *args])
    err = capsys.readouterr().err
    assert code == 2
    assert err.startswith(f"rrt-gpmp2: error: {field}: ")


def test_bad_start_in_a_subprocess():
    proc = subprocess.run(
        [sys.executable, "-m", "app.cli", "plan", "--maze", "small-perfect", "--start", "-5", "3"],
        capture_output=True, text=True, timeout=120, cwd=ROOT,
    )
    assert proc.returncode == 2
    assert "start" in proc.stderr and "outside the map" in proc.stderr
    assert proc.stdout == ""


def test_unknown_maze_exit_code_2(capsys):
    assert main(["plan", "--maze", "no-such-maze"]) == 2
    assert "no such file, and no bundled maze" in capsys.readouterr().err


def test_unknown_maze_lists_the_bundled_names_on_one_line(capsys):
    assert main(["plan", "--maze", "paper-x"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "paper-1" in err and "narrow-door" in err


def test_the_readme_moving_ai_example_runs_on_the_shipped_map(capsys, monkeypatch):
    """README example 3, as written, from the repository root (a fresh clone has the map)."""
    root = Path(__file__).resolve().parent.parent
    line = next(ln for ln in (root / "README.md").read_text().splitlines()
                if ln.startswith("rrt-gpmp2 plan --maze mazes/") and ".map" in ln)
    monkeypatch.chdir(root)
    assert main(line.split("#")[0].split()[1:] + ["--json"]) == 0
    assert json.loads(capsys.readouterr().out)["status"] == "success"


def test_failure_exit_code_1(tmp_path, capsys):
    maze = tmp_path / "split.json"
    rows = ["." * 15 + "@" + "." * 14] * 30
    maze.write_text(json.dumps({"resolution": 1.0, "rows": rows}))
    code = main(["plan", "--maze", str(maze), "--start", "5", "15", "--goal", "25", "15",
                 "--robot-radius", "0.5", "--json"])
    assert code == 1
    data = json.loads(capsys.readouterr().out)
    assert data["status"] == "failure" and "no path" in data["reason"]
    assert data["path"] == []


def test_missing_start_without_default(tmp_path, capsys):
    maze = tmp_path / "plain.json"
    maze.write_text(json.dumps({"resolution": 1.0, "rows": ["." * 10] * 10}))
    assert main(["plan", "--maze", str(maze), "--goal", "5", "5"]) == 2
    assert "start: not given" in capsys.readouterr().err


def test_help(capsys):
    with pytest.raises(SystemExit) as info:
        main(["--help"])
    assert info.value.code == 0
    out = capsys.readouterr().out
    assert "plan" in out and "usage: rrt-gpmp2" in out
    with pytest.raises(SystemExit) as info:
        main(["plan", "--help"])
    assert info.value.code == 0
    out = capsys.readouterr().out
    for option in ("--maze", "--start", "--goal", "--planner", "--init", "--json", "--plot"):
        assert option in out


def test_the_old_spelling_of_rrtconnect_plans_as_rrtconnect(capsys):
    """``--planner rrt --rrt rrtconnect`` is ``--planner rrtconnect``: the same path for the
    same seed, named so; the text gives the raw path's figures beside the simplified one."""
    def ask(*args: str) -> dict:
        assert main(["plan", "--maze", "open-field", "--seed", "3", "--json", *args]) == 0
        return json.loads(capsys.readouterr().out)

    old = ask("--planner", "rrt", "--rrt", "rrtconnect")
    new = ask("--planner", "rrtconnect")
    assert old["path"] == new["path"]
    assert old["metrics"]["planner"] == new["metrics"]["planner"] == "rrtconnect"
    assert new["metrics"]["raw_length_m"] >= new["metrics"]["path_length_m"]
    assert main(["plan", "--maze", "open-field", "--planner", "rrt", "--rrt",
                 "rrtconnect"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("rrtconnect on open-field: success")
    assert re.search(r"\n  simplified from the raw path: \d+ m, \d+ sharp turns, \d+ "
                     r"waypoints\n", out)


def test_the_help_names_the_planners_and_what_rrtstar_costs(capsys):
    with pytest.raises(SystemExit):
        main(["plan", "--help"])
    out = " ".join(capsys.readouterr().out.split())  # argparse wraps the lines
    assert "{rrt-gpmp2,gpmp2,rrt,rrtconnect,rrtstar}" in out
    assert "RRT* refines its path until the time limit, so every plan takes all of it" in out
    assert "old spelling of planner rrtconnect" in out


def test_parser_defaults():
    args = build_parser().parse_args(["plan", "--maze", "paper-1"])
    assert args.planner == "rrt-gpmp2" and args.rrt == "rrt" and args.step == 10.0
    assert args.seed == 0 and not args.json and args.plot is None
    with pytest.raises(SystemExit):
        build_parser().parse_args(["plan", "--maze", "paper-1", "--planner", "dijkstra"])


def test_detour_rounds_option(capsys):
    assert main(["plan", "--maze", "random-gap"]) == 0
    out = capsys.readouterr().out
    assert re.search(r"\n  \d detour rounds?, round \d kept \(\d+\.\d s\)\n", out)
    assert "sharper than" not in out
    assert main(["plan", "--maze", "random-gap", "--detour-rounds", "0"]) == 0
    out = capsys.readouterr().out
    assert "detour" not in out  # the final pass widens the turn in the gap instead
    assert "final smoothing pass kept" in out and "sharper than" not in out
    assert main(["plan", "--maze", "random-gap", "--detour-rounds", "-1"]) == 2


def test_final_pass_line(capsys):
    assert main(["plan", "--maze", "random-clutter"]) == 0
    out = capsys.readouterr().out
    assert re.search(r"\n  final smoothing pass (kept|not kept, nothing better) \(\d+\.\d s\)\n",
                     out)
    assert main(["plan", "--maze", "random-gap"]) == 0  # a detour without a sharp turn kept
    assert "final smoothing pass" not in capsys.readouterr().out
    assert main(["plan", "--maze", "random-clutter", "--no-final-pass"]) == 0
    out = capsys.readouterr().out
    assert "final smoothing pass" not in out and "sharper than 30 deg/m" in out


def _one_line_error(capsys, argv: list[str], *words: str) -> str:
    """``main(argv)`` exits 2 with exactly one line on stderr, naming ``words``."""
    assert main(argv) == 2
    out = capsys.readouterr()
    lines = out.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("rrt-gpmp2: error: "), out.err
    assert "Traceback" not in out.err and "BytesIO" not in out.err
    for word in words:
        assert word in lines[0], (word, lines[0])
    return lines[0]


def test_bad_maze_files_are_one_line(tmp_path, capsys):
    import struct
    import zlib

    cases = {
        "utf8.json": (b'{"rows": ["\xff"]}', "not valid UTF-8"),
        "deep.json": (b"[" * 100_000, "nests too deeply"),
        "junk.png": (b"not an image", "not a readable image"),
    }
    def chunk(kind: bytes, data: bytes) -> bytes:
        return (struct.pack(">I", len(data)) + kind + data
                + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))

    ihdr = struct.pack(">IIBBBBB", 20_000, 20_000, 1, 0, 0, 0, 0)  # 1-bit, 20000 x 20000
    cases["bomb.png"] = (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(
        b"IDAT", zlib.compress(b"\x00" * 64)) + chunk(b"IEND", b""), "too large")
    for name, (content, words) in cases.items():
        (tmp_path / name).write_bytes(content)
        _one_line_error(capsys, ["plan", "--maze", str(tmp_path / name)], words)


def test_a_maze_path_is_used_as_given(tmp_path, capsys):
    """``--maze /etc/x`` read ``/etc/x.json``: a path is never given a suffix."""
    (tmp_path / "x.json").write_text('{"rows": ["...", "..."], "start": [0.5, 0.5], '
                                     '"goal": [2.5, 1.5], "robot_radius": 0.1}')
    line = _one_line_error(capsys, ["plan", "--maze", str(tmp_path / "x")], "no such file",
                           str(tmp_path / "x"), "bundled")
    assert "x.json" not in line
    (tmp_path / "x").write_text("{}")  # exists, but is no known type
    _one_line_error(capsys, ["plan", "--maze", str(tmp_path / "x")], "unknown maze file type")
    _one_line_error(capsys, ["plan", "--maze", str(tmp_path)], "not a regular file")


def test_bad_maze_file_fields_are_one_line(tmp_path, capsys):
    """Issue 27: a maze file with a bad field printed a traceback; now the option, the file
    and the field's problem on one line."""
    from planner.world.maze import Maze, to_png

    cases = {
        "radius.json": (b'{"rows": ["..."], "robot_radius": "big"}',
                        "robot_radius must be a number, got 'big'"),
        "list.json": (b"[1]", "maze JSON must be an object"),
        "inf.json": (b"1e400", "maze JSON must be an object"),
        "huge.json": (b'{"rows": ["..."], "resolution": ' + b"9" * 400 + b"}",
                      "resolution must be at most 1000"),
        "digits.json": (b'{"rows": ["..."], "start": [' + b"9" * 5000 + b", 1]}",
                        "too many digits"),
        "name.json": (b'{"rows": ["..."], "name": [1]}', "name must be a string"),
        "origin.json": (b'{"rows": ["..."], "origin": {"lat": "n", "lon": 0}}',
                        "origin.lat must be a finite number"),
        "eps.png": (b"%!PS-Adobe-3.0 EPSF-3.0\n%%BoundingBox: 0 0 9 9\n", "not a PNG file"),
        "cut.png": (to_png(Maze(np.zeros((50, 50), bool)))[:70], "truncated"),
    }
    for name, (content, words) in cases.items():
        (tmp_path / name).write_bytes(content)
        _one_line_error(capsys, ["plan", "--maze", str(tmp_path / name)],
                        f"--maze {tmp_path / name}: ", words)
    _one_line_error(capsys, ["plan", "--maze", "small-perfect", "--resolution", "5000"],
                    "--resolution 5000.0: resolution must be at most 1000 m per cell")


@pytest.mark.parametrize(("name", "words"), [
    ("out.qqq", "matplotlib cannot write .qqq files (use one of "),
    ("out.jpgx", "matplotlib cannot write .jpgx files"),
    ("out", "no file type suffix"),
    ("out.", "no file type suffix"),
])
def test_a_plot_matplotlib_cannot_write_is_refused_before_planning(tmp_path, capsys,
                                                                    monkeypatch, name, words):
    """Issue 27: --plot out.qqq planned, then died in matplotlib's savefig (a ValueError
    traceback)."""
    import planner.pipeline

    def no_plan(*args, **kwargs):
        raise AssertionError("planned before refusing the --plot file")

    monkeypatch.setattr(planner.pipeline, "plan", no_plan)
    out = tmp_path / name
    for command in ("plan", "simulate"):
        line = _one_line_error(capsys, [command, "--maze", "small-perfect", "--plot", str(out)],
                               f"--plot {out}: ", words)
        assert ".png" in line and ".svg" in line
    assert not list(tmp_path.iterdir())


def test_a_plot_format_without_its_writer_is_refused(tmp_path, capsys, monkeypatch):
    import shutil

    import matplotlib

    monkeypatch.setattr(shutil, "which", lambda name, *args, **kwargs: None)
    tex = matplotlib.rcParams["pgf.texsystem"]
    _one_line_error(capsys, ["plan", "--maze", "small-perfect", "--plot",
                             str(tmp_path / "f.pgf")], f"through {tex}, which is not installed")
    from PIL import Image

    Image.init()
    monkeypatch.delitem(Image.SAVE, "WEBP", raising=False)
    _one_line_error(capsys, ["plan", "--maze", "small-perfect", "--plot",
                             str(tmp_path / "f.webp")], "this Pillow cannot write .webp files")


def test_a_plot_suffix_in_capitals_is_written(tmp_path, capsys):
    out = tmp_path / "F.SVG"
    assert main(["plan", "--maze", "small-perfect", "--plot", str(out)]) == 0
    assert out.read_bytes().lstrip().startswith(b"<?xml")


def test_a_plot_in_a_missing_folder_is_refused_before_planning(tmp_path, capsys):
    out = tmp_path / "no" / "such" / "dir" / "f.png"
    _one_line_error(capsys, ["plan", "--maze", "small-perfect", "--plot", str(out)],
                    "does not exist")
    _one_line_error(capsys, ["plan", "--maze", "small-perfect", "--plot", str(tmp_path)],
                    "is a folder")
    _one_line_error(capsys, ["simulate", "--maze", "small-perfect", "--plot", str(out)],
                    "does not exist")
