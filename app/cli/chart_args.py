"""The chart and vessel options of ``plan``, ``simulate`` and ``chart``, defined once, and the
mission on a chart they make (not for navigation).

``--chart FILE`` and ``--maze FILE`` are exclusive; ``--start-geo`` / ``--goal-geo``,
``--bbox`` and the vessel's ``--draft``, ``--ukc`` and ``--air-draft`` go with ``--chart``,
the maze's ``--start`` / ``--goal`` (metres) and ``--origin`` with ``--maze``. A wrong mix is
one line and exit code 2, before anything is read. The vessel's defaults are its boat
preset's (``planner.usv.params``, through ``planner.charts_mission.chart_vessel``).
"""

from __future__ import annotations

import argparse

from planner.usv.params import DEFAULT_VESSEL, VESSELS, planning_radius
from planner.world.maze import MazeError

# Stated in the help only (importing planner.world.charts loads rasterio, a second or more,
# for every command); tests/test_cli_chart.py holds them equal to the engine's.
UKC_DEFAULT = 0.5  # m: planner.world.charts.hazards.DEFAULT_UKC
RESOLUTION_DEFAULT = 5.0  # m per cell: planner.world.charts.frame.DEFAULT_RESOLUTION

# option -> what to say when it comes with the other world
CHART_ONLY = {"start_geo": "a maze takes --start X Y in metres",
              "goal_geo": "a maze takes --goal X Y in metres",
              "bbox": None, "draft": None, "ukc": None, "air_draft": None}
MAZE_ONLY = {"start": "on a chart give --start-geo LAT LON",
             "goal": "on a chart give --goal-geo LAT LON",
             "origin": "a chart is geo-referenced already"}


def _option(dest: str) -> str:
    return "--" + dest.replace("_", "-")


def _preset_text() -> str:
    """Where the vessel's defaults come from, with the default preset's name."""
    return f"the {DEFAULT_VESSEL} WAM-V 20 preset's, planner/usv/params.py"


def add_vessel_args(p: argparse.ArgumentParser) -> None:
    """``--draft``, ``--ukc`` and ``--air-draft`` (metres), each saying where its default
    comes from."""
    boat = VESSELS[DEFAULT_VESSEL].params
    p.add_argument("--draft", type=float, default=None, metavar="M",
                   help=f"the vessel's draft, m (default: {_preset_text()}: {boat.draft:g})")
    p.add_argument("--ukc", type=float, default=None, metavar="M",
                   help=f"under-keel clearance kept beyond the draft, m (default "
                   f"{UKC_DEFAULT:g})")
    p.add_argument("--air-draft", type=float, default=None, metavar="M",
                   help="height above the water, m, against bridges and overhead cables "
                   f"(default: {_preset_text()}: {boat.air_draft:g})")


def robot_radius_text() -> str:
    """The default robot radius on a chart: the hull's reach plus the tracking margin."""
    r = planning_radius(VESSELS[DEFAULT_VESSEL].params)
    return f"the hull's reach plus the tracking margin, as simulate uses ({r:.2f} m)"


def add_chart_args(p: argparse.ArgumentParser, *, chart_file: bool = False) -> None:
    """``--chart FILE`` (or, with ``chart_file``, the chart as the command's FILE), the geo
    start and goal, ``--bbox`` and the vessel's options."""
    what = ("an S-57 ENC cell (.000), an OGR layer of land or obstacle polygons (.geojson, "
            ".gpkg, .shp) or a nav2 map (.yaml); not for navigation")
    if chart_file:
        p.add_argument("chart", metavar="FILE", help=what)
    else:
        p.add_argument("--chart", metavar="FILE", help=f"plan on a chart instead of a maze: "
                       f"{what}")
    p.add_argument("--start-geo", type=float, nargs=2, metavar=("LAT", "LON"),
                   help="start on the --chart, degrees")
    p.add_argument("--goal-geo", type=float, nargs=2, metavar=("LAT", "LON"),
                   help="goal on the --chart, degrees")
    p.add_argument("--bbox", type=float, nargs=4, default=None,
                   metavar=("LON_MIN", "LAT_MIN", "LON_MAX", "LAT_MAX"),
                   help="the window of the --chart to plan in (GIS order; default: the whole "
                   "chart)")
    add_vessel_args(p)


def _refuse(args: argparse.Namespace, options: dict, world: str) -> None:
    """A ``MazeError`` for the first of ``options`` given: it goes with the other world."""
    for dest, hint in options.items():
        if getattr(args, dest, None) is not None:
            raise MazeError(f"{_option(dest)} goes with {world}" + (f": {hint}" if hint else ""))


def check_world_choice(args: argparse.Namespace) -> None:
    """A ``MazeError`` (one line, exit 2) unless the options name one world, a maze or a
    chart, and only options that go with it."""
    maze, chart = getattr(args, "maze", None), getattr(args, "chart", None)
    if maze is not None and chart is not None:
        raise MazeError("--maze and --chart are exclusive: plan on a maze or on a chart")
    if maze is None and chart is None:
        raise MazeError("give --maze FILE (or a bundled name) or --chart FILE")
    if chart is None:
        _refuse(args, CHART_ONLY, "--chart")
        return
    _refuse(args, MAZE_ONLY, "--maze")
    missing = [_option(d) for d in ("start_geo", "goal_geo") if getattr(args, d) is None]
    if missing:
        raise MazeError(f"--chart needs {' and '.join(f'{m} LAT LON' for m in missing)}")


def vessel_of(args: argparse.Namespace, name: str = DEFAULT_VESSEL):
    """The ``ChartVessel`` of the options: the preset ``name``'s draft, air draft and
    mission radius, each unless given (``--robot-radius`` the radius)."""
    from planner.charts_mission import chart_vessel

    given = {"draft": args.draft, "ukc": args.ukc, "air_draft": args.air_draft,
             "radius": getattr(args, "robot_radius", None)}
    return chart_vessel(name, **{k: v for k, v in given.items() if v is not None})


def chart_problem_from_args(args: argparse.Namespace, vessel: str = DEFAULT_VESSEL):
    """The ``ChartProblem`` of ``--chart`` (the world for ``vessel``'s preset, the start and
    goal checked navigable), or ``None`` on a maze; the option mix checked first."""
    check_world_choice(args)
    if args.chart is None:
        return None
    from planner.charts_mission import chart_problem, load_chart

    cell = {} if args.resolution is None else {"resolution": args.resolution}
    world = load_chart(args.chart, bbox=args.bbox, vessel=vessel_of(args, vessel), **cell)
    return chart_problem(world, args.start_geo, args.goal_geo)


def with_chart(out: dict, chart, path) -> dict:
    """A JSON answer ``out`` with, on a chart, ``path_geo`` (of ``path``), the chart's
    ``provenance`` and the ``notice``; ``out`` as it is on a maze (``chart`` ``None``)."""
    return out if chart is None else {**out, **chart.to_dict(path)}


def chart_lines(chart, result) -> list[str]:
    """The text answer's chart lines (none on a maze, ``chart`` ``None``): the source and
    its notice, the vector check."""
    if chart is None:
        return []
    from planner.world.charts import NOT_FOR_NAVIGATION

    world, src = chart.world, chart.world.provenance
    edition = (f", edition {src['edition']} update {src['update']}" if "edition" in src
               else "")
    lines = [f"  chart {src.get('cell') or world.maze.name} ({src.get('source', 'chart')}"
             f"{edition}): {NOT_FOR_NAVIGATION}"]
    if result is not None and "vector_clearance_m" in result.metrics:
        lines.append(f"  clear of the chart's vectors by "
                     f"{result.metrics['vector_clearance_m']:.1f} m (robot radius "
                     f"{world.radius:.2f} m)")
    return lines
