"""``rrt-gpmp2 simulate``: plan, then sail the simulated WAM-V 20 along the path.

Exit code 0 when the boat reached the goal without a hull collision, 1 otherwise (or when no
path was found), 2 for bad input (printed by ``app.cli.main``). The options' ranges and
defaults are the simulation limits (``planner.usv.limits``) and presets (``planner.usv.params``).
On a ``--chart`` the boat sails the chart's raster, its path checked against the chart's vector
hazards first (not for navigation).
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import replace
from pathlib import Path

from app.cli.chart_args import chart_lines, chart_problem_from_args, with_chart
from app.cli.problem import (
    add_problem_args,
    check_exports,
    check_plot_path,
    problem_from_args,
    write_exports,
)
from planner.core.errors import PlanError
from planner.usv.limits import (
    CURRENT_MAX,
    DEFAULT_GUIDANCE,
    GUIDANCE_LAWS,
    REPLAN_LATENCY_MAX,
    SPEED_MAX,
    WIND_MAX,
    check_pair,
    check_replan_latency,
    check_speed,
)
from planner.usv.params import DEFAULT_VESSEL, TRACKING_MARGIN, VESSELS, WAMV20


def add_parser(sub) -> argparse.ArgumentParser:
    s = sub.add_parser("simulate", help="plan, then sail the simulated WAM-V 20 along the path",
                       description="Without --robot-radius the plan is made for the hull: the "
                       f"vessel's reach ({WAMV20.hull_reach:.2f} m for the WAM-V 20) + a "
                       f"{TRACKING_MARGIN:g} m tracking margin, or the maze's radius if larger; "
                       "on a --chart, the draft and air draft are the --vessel preset's too.")
    add_problem_args(s)
    s.add_argument("--current", nargs=2, type=float, default=(0.0, 0.0), metavar=("VX", "VY"),
                   help=f"water current, m/s in the world frame (each within +-{CURRENT_MAX:g})")
    s.add_argument("--wind", nargs=2, type=float, default=(0.0, 0.0), metavar=("VX", "VY"),
                   help=f"wind velocity, m/s in the world frame (each within +-{WIND_MAX:g})")
    cruise = " / ".join(f"{v.cruise_speed:g}" for v in VESSELS.values())
    s.add_argument("--speed", type=float, default=None,
                   help=f"cruise speed, m/s, at most {SPEED_MAX:g} (default: the vessel's, "
                   f"{cruise} m/s)")
    s.add_argument("--vessel", choices=tuple(VESSELS), default=DEFAULT_VESSEL,
                   help="boat preset: Gazebo-classic VRX WAM-V, or VRX after PR #706")
    s.add_argument("--guidance", choices=GUIDANCE_LAWS, default=DEFAULT_GUIDANCE,
                   help="ilos: integral LOS with drift compensation (default); los: the "
                   "fixed look-ahead LOS law of before")
    s.add_argument("--obstacle", nargs=5, type=float, action="append", default=[],
                   metavar=("T", "X0", "Y0", "X1", "Y1"),
                   help="cells of the rectangle X0 Y0 X1 Y1 (m) become walls at T s; the boat "
                   "re-plans if the rest of its path is blocked (repeatable)")
    s.add_argument("--replan-latency", type=float, default=None, metavar="S",
                   help="simulated duration of each re-plan, s, at most "
                   f"{REPLAN_LATENCY_MAX:g} (the boat sails the old path meanwhile; default: "
                   "the measured wall-clock time)")
    s.add_argument("--json", action="store_true", help="print the run as JSON")
    s.add_argument("--plot", metavar="OUT.png", help="draw desired vs real path")
    s.set_defaults(func=cmd_simulate)
    return s


def cmd_simulate(args: argparse.Namespace) -> int:
    """Plan with ``args`` (as ``rrt-gpmp2 plan``), simulate, print a summary or JSON."""
    from app.jobs import PlanJob, run_plan
    from planner.usv.params import mission_radius, planning_radius
    from planner.usv.params import vessel as vessel_preset
    from planner.usv.run import SimJob, disturbance, obstacle_events, run_simulation, sim_settings

    current = check_pair(getattr(args, "current", (0.0, 0.0)), "current", CURRENT_MAX)
    wind = check_pair(getattr(args, "wind", (0.0, 0.0)), "wind", WIND_MAX)
    speed = getattr(args, "speed", None)
    check_speed(speed)
    latency = getattr(args, "replan_latency", None)
    check_replan_latency(latency)
    check_plot_path(getattr(args, "plot", None), "--plot")
    vessel = getattr(args, "vessel", None) or DEFAULT_VESSEL
    guidance = getattr(args, "guidance", None) or DEFAULT_GUIDANCE
    try:
        obstacles = obstacle_events(getattr(args, "obstacle", None) or [])
    except ValueError as exc:
        raise PlanError("obstacle", str(exc)) from None

    chart = chart_problem_from_args(args, vessel)  # None on a maze
    maze, start, goal, params = problem_from_args(args, chart)
    targets = check_exports(args, maze)
    params = replace(params, trace=False)
    boat = vessel_preset(vessel).params
    # plan for the hull, not the maze's robot (a chart's world is the vessel's already)
    if chart is None and getattr(args, "robot_radius", None) is None:
        params = replace(params, robot_radius=mission_radius(boat, maze.robot_radius))
    job = SimJob(
        settings=sim_settings(speed, guidance=guidance, vessel_name=vessel,
                              replan_latency_s=latency),
        disturbance=disturbance(current, wind),
        plan=PlanJob(maze, start, goal, params),
        vessel=vessel,
        obstacles=obstacles,
    )
    outcome = run_simulation(job, run_plan if chart is None else chart_planner(chart, run_plan))
    mission = outcome.mission

    if getattr(args, "json", False):
        print(json.dumps(with_chart(outcome.to_dict(), chart, outcome.path)))
    else:
        plan_status = outcome.plan.status if outcome.plan else "-"
        print(f"{params.planner} on {maze.name}: plan {plan_status}"
              + (f" ({outcome.reason})" if outcome.reason else ""))
        if mission is not None:
            arrival = (f"reached the goal in {mission.time_to_goal:.1f} s" if mission.reached_goal
                       else f"did NOT reach the goal ({mission.mission_time:.1f} s simulated)")
            hull = ("hull collision at "
                    f"{mission.collision_time:.1f} s" if mission.hull_collision
                    else "no hull collision")
            print(f"  mission time {mission.mission_time:.1f} s: {arrival}, {hull}")
            print(f"  cross-track mean {mission.cross_track_mean:.2f} m, max "
                  f"{mission.cross_track_max:.2f} m, wayfinding score {mission.score:.2f}")
            print(f"  current ({current[0]:g}, {current[1]:g}) m/s, wind ({wind[0]:g}, "
                  f"{wind[1]:g}) m/s, cruise {job.settings.cruise_speed:g} m/s, vessel "
                  f"{vessel}, guidance {guidance}")
            need = planning_radius(boat)  # the hull's reach + the tracking margin
            print(f"  planned with robot radius {params.robot_radius:.2f} m (hull reach "
                  f"{boat.hull_reach:.2f} m + tracking margin: {need:.2f} m)"
                  + ("" if params.robot_radius >= need - 1e-9 else
                     ": under it, a path clear of walls for the radius may not keep the hull "
                     "off them"))
            for rec in mission.replans:
                why = f" ({rec.reason})" if rec.reason else ""
                line = f"  obstacle at {rec.t:g} s: {rec.status}{why}, {rec.latency_ms:.0f} ms"
                if rec.t_switch is not None:
                    start = "warm" if rec.warm else (rec.candidate_kept or "cold")
                    err = rec.heading_error_deg
                    line += (f", {start} start"
                             + ("" if err is None else f", heading error {err:.1f} deg")
                             + f", switched at {rec.t_switch:g} s")
                print(line)
        for line in chart_lines(chart, outcome.plan):
            print(line)

    if mission is not None and outcome.path is not None and len(outcome.path):
        lines = write_exports(targets, maze, outcome.path, params.robot_radius,
                              sailed=mission.real_path, sailed_times=mission.times,
                              cruise_speed=job.settings.cruise_speed)
        for line in lines:
            print(line, file=sys.stderr if getattr(args, "json", False) else sys.stdout)

    plot = getattr(args, "plot", None)
    if plot:
        save_mission_figure(plot, maze, outcome, start, goal)
        if not getattr(args, "json", False):
            print(f"  figure written to {plot}")
    if mission is None:
        return 1
    return 0 if mission.reached_goal and not mission.hull_collision else 1


def chart_planner(chart, run_plan):
    """``run_plan`` followed by the check of its path against the chart's vector hazards
    (a path that comes too near one is a failed plan, which the boat does not sail)."""

    def plan_and_check(job):
        return chart.checked(run_plan(job))[0]

    return plan_and_check


def save_mission_figure(path: str | Path, maze, outcome, start, goal) -> None:
    """Desired path (purple) vs the boat's real path (blue) over the maze; start green, goal
    red."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from planner.plot import COLOURS, draw_maze

    fig, ax = plt.subplots(figsize=(7, 7))
    try:
        draw_maze(ax, maze)
        if outcome.path is not None and len(outcome.path):
            ax.plot(*outcome.path.T, color=COLOURS["gpmp2"], lw=1.6, label="desired path")
        if outcome.mission is not None:
            for i, rec in enumerate(outcome.mission.replans):
                x0, y0, x1, y1 = rec.rect
                ax.add_patch(plt.Rectangle((x0, y0), x1 - x0, y1 - y0, color="0.35",
                                           label="obstacle (appeared)" if i == 0 else None))
                if rec.path is not None:
                    ax.plot(*rec.path.T, color="tab:orange", lw=1.4, ls="--",
                            label=f"re-planned at {rec.t:.0f} s")
            real = outcome.mission.real_path
            ax.plot(*real.T, color=COLOURS["rrt"], lw=1.2, label="real path")
            if outcome.mission.hull_collision and outcome.mission.collision_time is not None:
                times = outcome.mission.times
                i = min(int(np.searchsorted(times, outcome.mission.collision_time)), len(real) - 1)
                ax.plot(*real[i], "x", color=COLOURS["collision"], ms=10, mew=2,
                        label="hull collision")
        ax.plot(*start, "o", color=COLOURS["start"], ms=8, label="start")
        ax.plot(*goal, "o", color=COLOURS["goal"], ms=8, label="goal")
        status = outcome.reason or (
            "reached goal" if outcome.mission and outcome.mission.reached_goal else "not reached"
        )
        ax.set_title(f"{maze.name}: USV mission ({status})")
        ax.legend(loc="best", fontsize=8)
        fig.tight_layout()
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, dpi=120)
    finally:
        plt.close(fig)
