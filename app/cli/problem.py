"""The problem arguments ``plan`` and ``simulate`` share (maze or chart, start, goal, the
plan's knobs, the origin and the exports), and the checks of the files they write. The chart
and vessel options are ``app.cli.chart_args``'.

Each knob's option takes its default, choices and help from the engine's knob of that
name (``planner.core.params.knob_of``), as the API's schemas and the scene's form do.
"""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

from app.cli.chart_args import (
    RESOLUTION_DEFAULT,
    add_chart_args,
    check_world_choice,
    robot_radius_text,
)
from planner.core.errors import PlanError
from planner.core.params import Knob, PlanParams, RRTSettings, knob_of, problem_radius
from planner.core.planners import canonical
from planner.world.georef import GeoError, GeoOrigin
from planner.world.maze import Maze, MazeError, load_maze_arg


def knob_help(k: Knob, default: str | None = "%(default)s") -> str:
    """A knob's help as an option's: its text (``%`` escaped for argparse, "null" read as
    an option not given), then its unit and ``default``."""
    text = k.help.replace("%", "%%").replace("null:", "not given:")
    tail = ", ".join(part for part in (k.unit, default and f"default {default}") if part)
    return f"{text}; {tail}" if tail else text


def check_output_path(value: str | None, option: str) -> None:
    """A ``MazeError`` now, before planning, if ``value`` cannot be written: its folder is
    missing or it is a folder."""
    if not value:
        return
    path = Path(value)
    if path.is_dir():
        raise MazeError(f"{option} {value}: is a folder, not a file name")
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise MazeError(f"{option} {value}: the folder {folder} does not exist")


_PILLOW_FORMATS = {"jpg", "jpeg", "tif", "tiff", "webp", "avif", "gif"}  # matplotlib hands
# these to Pillow, which may lack the codec


def check_plot_path(value: str | None, option: str = "--plot") -> None:
    """A ``MazeError`` now, before planning, unless matplotlib can write a figure to
    ``value``: a writable place (:func:`check_output_path`) and a file type suffix among
    ``Figure().canvas.get_supported_filetypes()`` whose writer is installed (Pillow's codec
    for .jpg, .webp ...; the TeX program for .pgf)."""
    if not value:
        return
    check_output_path(value, option)
    import matplotlib.figure

    types = matplotlib.figure.Figure().canvas.get_supported_filetypes()
    listed = ", ".join(f".{t}" for t in sorted(types))
    suffix = Path(value).suffix.lower().lstrip(".")
    if not suffix:
        raise MazeError(f"{option} {value}: no file type suffix (use one of {listed})")
    if suffix not in types:
        raise MazeError(f"{option} {value}: matplotlib cannot write .{suffix} files (use one "
                        f"of {listed})")
    if suffix in _PILLOW_FORMATS:
        from PIL import Image

        Image.init()
        if Image.registered_extensions().get(f".{suffix}") not in Image.SAVE:
            raise MazeError(f"{option} {value}: this Pillow cannot write .{suffix} files")
    if suffix == "pgf":
        import shutil

        import matplotlib

        tex = matplotlib.rcParams["pgf.texsystem"]
        if shutil.which(tex) is None:
            raise MazeError(f"{option} {value}: matplotlib writes .pgf through {tex}, which "
                            "is not installed")


def add_problem_args(p: argparse.ArgumentParser, *, chart_file: bool = False) -> None:
    """The problem's options; with ``chart_file`` (``chart plan FILE``) the chart is the
    command's FILE and there is no ``--maze``."""
    plan = {name: knob_of(PlanParams, name) for name in (
        "robot_radius", "planner", "mode", "init", "seed", "time_limit_s", "smooth",
        "turning_radius", "detour_rounds", "final_pass")}
    rrt, step = knob_of(RRTSettings, "algorithm"), knob_of(RRTSettings, "step")
    radius = plan["robot_radius"]
    if chart_file:
        p.set_defaults(maze=None)
    else:
        p.add_argument("--maze", help="maze file (.json, Moving AI .map, .png, nav2 map .yaml) "
                       "or a bundled name, e.g. paper-1")
    add_chart_args(p, chart_file=chart_file)
    p.add_argument("--resolution", type=float, default=None,
                   help="metres per cell (overrides the file; .map/.png default 1.0; the "
                   f"chart's raster: default {RESOLUTION_DEFAULT:g})")
    p.add_argument("--start", nargs=2, type=float, metavar=("X", "Y"),
                   help="start in metres (default: the maze file's)")
    p.add_argument("--goal", nargs=2, type=float, metavar=("X", "Y"),
                   help="goal in metres (default: the maze file's)")
    p.add_argument("--robot-radius", type=float, default=None,
                   help=f"{radius.help} in metres (default: the maze file's, else "
                   f"{radius.default:g}; on a chart: {robot_radius_text()})")
    for name in ("planner", "mode", "init"):
        k = plan[name]  # mode's help says what its default does
        p.add_argument(f"--{name}", choices=k.choices, default=k.default,
                       help=knob_help(k, None if name == "mode" else "%(default)s"))
    p.add_argument("--rrt", choices=sorted(rrt.choices), default=rrt.default,
                   help=knob_help(rrt))
    p.add_argument("--step", type=float, default=step.default, help=knob_help(step))
    p.add_argument("--seed", type=int, default=plan["seed"].default,
                   help=knob_help(plan["seed"]))
    p.add_argument("--time-limit", type=float, default=plan["time_limit_s"].default,
                   help=knob_help(plan["time_limit_s"]))
    p.add_argument("--no-smooth", action="store_true",
                   help=f"skip the {knob_help(plan['smooth'], None)}: the paper's exact output")
    p.add_argument("--turning-radius", type=float, default=None, metavar="M",
                   help=knob_help(plan["turning_radius"], None))
    p.add_argument("--detour-rounds", type=int, default=plan["detour_rounds"].default,
                   metavar="N", help=knob_help(plan["detour_rounds"]))
    p.add_argument("--no-final-pass", action="store_true",
                   help=f"skip the final pass: {knob_help(plan['final_pass'], None)}")
    p.add_argument("--origin", nargs="+", type=float, metavar="DEG",
                   help="LAT LON [HEADING]: WGS84 position of the maze's (0, 0) corner and "
                   "the compass bearing of its +y axis (default 0 = north); overrides the "
                   "maze file's origin")
    p.add_argument("--export", action="append", default=[], metavar="FILE",
                   help="write the path to FILE, format by suffix: .plan (QGroundControl), "
                   ".waypoints (QGC WPL 110), .geojson, .gpx, .mcap (ROS 2 nav_msgs/Path), "
                   "or the world planned on as a nav2 map .yaml (its .pgm beside it); "
                   "repeatable; all but .mcap and .yaml need an origin (a chart has one)")


def maze_from_arg(value: str) -> Maze:
    """``--maze``: a nav2 map (``.yaml`` / ``.yml``: occupied and unknown cells blocked, its
    own resolution), else what ``load_maze_arg`` reads. The nav2 reader is in
    ``planner.world.charts``, above ``planner.world.maze`` (it imports the maze), hence here."""
    if Path(value).suffix.lower() in (".yaml", ".yml") and Path(value).is_file():
        from planner.world.charts import read_nav2

        try:
            return read_nav2(value).to_maze()
        except MazeError as exc:  # a ChartError: the file's problem, after the option
            raise MazeError(f"--maze {value}: {exc}") from None
    return load_maze_arg(value)


def _maze_problem(args: argparse.Namespace):
    """``(maze, start, goal)`` of ``--maze`` with ``--resolution``, ``--origin``, ``--start``
    and ``--goal``."""
    check_world_choice(args)
    maze = maze_from_arg(args.maze)
    if args.resolution is not None:
        try:
            maze = replace(maze, resolution=args.resolution)
        except MazeError as exc:
            raise MazeError(f"--resolution {args.resolution}: {exc}") from None
    if getattr(args, "origin", None):
        if len(args.origin) not in (2, 3):
            raise GeoError(f"--origin takes LAT LON [HEADING], got {len(args.origin)} numbers")
        maze = replace(maze, origin=GeoOrigin(*args.origin))
    start = args.start or maze.start
    goal = args.goal or maze.goal
    if start is None or goal is None:
        raise PlanError("start" if start is None else "goal",
                        "not given and the maze file has no default")
    return maze, start, goal


def problem_from_args(args: argparse.Namespace, chart=None):
    """``(maze, start, goal, params)`` of the problem arguments; on a chart
    (``chart_args.chart_problem_from_args``), its raster, endpoints and vessel radius."""
    if chart is not None:
        maze, start, goal = chart.world.maze, chart.start, chart.goal
        robot_radius = chart.world.radius
    else:
        maze, start, goal = _maze_problem(args)
        robot_radius = problem_radius(args.robot_radius, maze.robot_radius)
    base = PlanParams()
    params = replace(
        base, planner=canonical(args.planner, args.rrt), mode=args.mode, init=args.init,
        robot_radius=robot_radius, seed=args.seed,
        time_limit_s=args.time_limit, smooth=not args.no_smooth,
        turning_radius=args.turning_radius, detour_rounds=args.detour_rounds,
        final_pass=not args.no_final_pass,
        rrt=replace(base.rrt, algorithm=args.rrt, step=args.step),
    )
    return maze, tuple(float(v) for v in start), tuple(float(v) for v in goal), params


def check_exports(args: argparse.Namespace, maze) -> list:
    """The ``--export`` targets, checked before planning (a writable place, the format, the
    origin, the libraries)."""
    targets = list(getattr(args, "export", None) or [])
    if targets:
        from planner import export

        for target in targets:
            check_output_path(target, "--export")
            export.check_format(export.format_of(target), has_origin=maze.origin is not None)
    return targets


def _written(fmt, data, target: str) -> str:
    """What a written file holds, for its line."""
    if fmt.name in ("plan", "waypoints", "gpx"):
        return f"{len(data.waypoints)} waypoints"
    if fmt.name == "mcap":
        return f"{len(data.path)} poses"
    if fmt.companions:
        from planner.export import written_files

        others = ", ".join(p.name for p in written_files(fmt, target)[1:])
        return f"{data.maze.width} x {data.maze.height} cells, with {others}"
    return "the path"


def write_exports(targets: list, maze, path, radius: float, *, sailed=None,
                  sailed_times=None, cruise_speed: float | None = None) -> list[str]:
    """Write ``path`` (and a sailed track) to every target; returns the lines to print."""
    if not targets:
        return []
    from planner import export

    data = export.mission_data(maze, path, radius, sailed=sailed, sailed_times=sailed_times,
                               cruise_speed=cruise_speed)
    lines = []
    for target in targets:
        fmt = export.format_of(target)
        export.write(target, data)
        lines.append(f"  {fmt.title} written to {target} ({_written(fmt, data, target)})")
    return lines
