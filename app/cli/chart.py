"""``rrt-gpmp2 chart``: real charts (S-57 ENC cells, OGR vector layers, nav2 maps), not for
navigation.

- ``chart info FILE``: the cell's name, scale, edition and update, bounds, and the hazard
  count per class for the vessel's draft.
- ``chart plan FILE ...``: ``plan --chart FILE ...``, the same options and answer (the path
  checked against the vector hazards, ``--json`` with ``path_geo`` and the provenance,
  ``--export``).

The vessel's options and their defaults (the WAM-V 20's) are ``app.cli.chart_args``'.
"""

from __future__ import annotations

import argparse
import json

from app.cli import plan as plan_command
from app.cli.chart_args import add_vessel_args, vessel_of

BUNDLED_CELL = "mazes/charts/US4MD81M/US4MD81M.000"


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser("chart", help="real charts: info and planning (not for navigation)")
    cmds = p.add_subparsers(dest="chart_command", required=True)
    info = cmds.add_parser("info", help="a cell's provenance, bounds and hazards per class")
    info.add_argument("file", help=f"an S-57 cell (.000), e.g. {BUNDLED_CELL}")
    add_vessel_args(info)
    info.add_argument("--json", action="store_true", help="print JSON")
    info.set_defaults(func=cmd_info)

    chart_plan = cmds.add_parser(
        "plan", help="plan between two positions on a chart: plan --chart FILE",
        description="The same as rrt-gpmp2 plan --chart FILE: plan on the chart's "
        "conservative raster, check the path against its vector hazards. Not for navigation.")
    plan_command.add_plan_args(chart_plan, chart_file=True)
    return p


def cmd_info(args: argparse.Namespace) -> int:
    from planner.charts_mission import chart_info

    v = vessel_of(args)
    info = chart_info(args.file, draft=v.draft, ukc=v.ukc, air_draft=v.air_draft)
    if args.json:
        print(json.dumps(info.to_dict()))
    else:
        print("\n".join(info.lines()))
    return 0
