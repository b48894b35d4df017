"""``rrt-gpmp2 plan``: plan a path, print it (text or JSON), plot and export it.

Exit code 0 when a path was found, 1 when none was, 2 for bad input (printed by
``app.cli.main``).
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import replace

from app.cli.chart_args import chart_lines, chart_problem_from_args, with_chart
from app.cli.problem import (
    add_problem_args,
    check_exports,
    check_plot_path,
    problem_from_args,
    write_exports,
)
from app.timing import breakdown_text
from app.warm import heading_radians, read_warm_path
from planner.core.params import PlanParams


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser("plan", help="plan a path and print or plot it")
    add_plan_args(p)
    return p


def add_plan_args(p: argparse.ArgumentParser, *, chart_file: bool = False) -> None:
    """``plan``'s options (``chart plan`` takes them too, with the chart as its FILE)."""
    add_problem_args(p, chart_file=chart_file)
    p.add_argument("--json", action="store_true",
                   help='print {"status", "reason", "path", "metrics"} as JSON on stdout '
                   '(and "path_geo", "provenance", "notice" on a chart)')
    p.add_argument("--trace", action="store_true", help="include the trace in --json output")
    p.add_argument("--plot", metavar="OUT.png", help="draw the paper-style figure")
    p.add_argument("--start-heading", type=float, default=None, metavar="DEG",
                   help="re-planning under way: the robot's heading at the start, degrees "
                   "counter-clockwise from +x (east), -360 to 360; GPMP2's start state moves "
                   "that way")
    p.add_argument("--warm-path", default=None, metavar="FILE",
                   help="re-planning under way (rrt-gpmp2): an earlier path towards the goal, "
                   "a JSON list of [x, y] in metres (or a plan's --json output), kept where "
                   "clear and re-planned by RRT where it collides")
    p.set_defaults(func=cmd_plan)


def under_way_from_args(args: argparse.Namespace, maze, params: PlanParams):
    """``(params, warm_path)`` of a re-plan under way: ``--start-heading`` (degrees) as
    ``PlanParams.start_heading`` (radians), ``--warm-path FILE`` read and checked."""
    if args.start_heading is not None:
        params = replace(params, start_heading=heading_radians(args.start_heading,
                                                               "--start-heading"))
    warm = None
    if args.warm_path is not None:
        warm = read_warm_path(args.warm_path, maze, params.planner)
    return params, warm


def cmd_plan(args: argparse.Namespace) -> int:
    from planner.pipeline import plan

    check_plot_path(args.plot, "--plot")
    chart = chart_problem_from_args(args)  # None on a maze
    maze, start, goal, params = problem_from_args(args, chart)
    params, warm = under_way_from_args(args, maze, params)
    targets = check_exports(args, maze)
    if args.plot:
        params = replace(params, trace=True)
    result = plan(maze, start, goal, params, warm_path=warm)
    if chart is not None:  # the path against the chart's vector hazards
        result = chart.checked(result)[0]
    if args.json:
        print(json.dumps(with_chart(result.to_dict(include_trace=args.trace), chart,
                                    result.path)))
    else:
        print_summary(result, params, maze.name, warm is not None)
        for line in chart_lines(chart, result):
            print(line)
    if result.ok:  # the summary first, then the files written
        for line in write_exports(targets, maze, result.path, params.robot_radius):
            print(line, file=sys.stderr if args.json else sys.stdout)
    elif targets:
        print(f"  no path, so nothing exported ({', '.join(targets)})", file=sys.stderr)
    if args.plot:
        from planner.plot import save_figure

        save_figure(args.plot, maze, [(params.planner, result)], start, goal)
        if not args.json:
            print(f"  figure written to {args.plot}")
    return 0 if result.ok else 1


def print_summary(result, params: PlanParams, maze_name: str, warm: bool) -> None:
    """The text answer: status, length, the time breakdown, the path's figures."""
    m = result.metrics
    print(f"{params.planner} on {maze_name}: {result.status}"
          + (f" ({result.reason})" if result.reason else ""))
    if result.ok:
        print(f"  length {m['path_length_m']:.1f} m")
        if warm or params.start_heading is not None:
            print(f"  {under_way_text(m, warm)}")
    text = breakdown_text(m, decimals=1)
    if text:
        print(f"  {text}")
    if result.ok:
        print(f"  smoothness {m['smoothness_deg_per_m']:.2f} deg/m, curvature p95 "
              f"{m['curvature_p95_deg_per_m']:.1f} / max {m['curvature_max_deg_per_m']:.1f}"
              f" deg/m, min clearance {m['min_clearance_m']:.2f} m, "
              f"re-planned parts {m.get('replanned_parts', 0)}"
              + (", turns polished" if m.get("turns_polished") else ""))
        for line in (result.raw_path_text(), result.sharp_turns_text(),
                     result.margin_round_text(), result.detour_text(),
                     result.final_pass_text()):
            if line:
                print(f"  {line}")
    if m.get("gpmp2_timed_out"):
        print(f"  time limit reached: GPMP2 stopped after {m['gpmp2_iterations']} "
              "iteration(s)")


def under_way_text(m: dict, warm: bool) -> str:
    """One line on a re-plan under way: which candidate was kept, the heading error."""
    parts = []
    if warm:
        kept = m.get("candidate_kept")
        parts.append(f"warm path kept, {m.get('replanned_parts', 0)} part(s) re-planned"
                     if kept == "warm" else f"warm path not kept (the {kept} route instead)")
    if "start_heading_error_deg" in m:
        parts.append(f"start heading error {m['start_heading_error_deg']:.1f} deg")
    return "; ".join(parts)
