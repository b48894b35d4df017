"""The front door: ``plan(maze, start, goal, params)`` for RRT-GPMP2, RRT global and GPMP2.

Every returned path has passed the independent fine-resolution clearance check with the
robot's radius; anything else is a ``failure`` with the reason.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from . import hybrid, rounds
from .collision import ClearanceChecker
from .geodesic import Avoid, GeodesicError
from .gpmp2 import GPMP2Result, GPMP2Settings
from .init import INITIALISERS, InitProblem
from .maze import Maze
from .metrics import path_length, sharp_places, smoothness_of, turns_at
from .problem import Deadline, PlanError, PlanParams, PlanResult
from .rrt import plan_rrt
from .sdf import cached_sdf
from .trace import (
    Detour,
    FinalPass,
    FinalPath,
    GPMP2Path,
    InitialPath,
    Note,
    RepairPath,
    RRTPath,
    RRTTree,
    SharpTurns,
    SmoothedPath,
    SplicedPath,
    Trace,
)


def check_endpoint(checker: ClearanceChecker, point: object, name: str) -> np.ndarray:
    """A start or goal as an array, or a ``PlanError`` naming what is wrong with it."""
    try:
        p = np.asarray(point, dtype=float).reshape(2)
    except (TypeError, ValueError):
        raise PlanError(name, "must be a pair of numbers [x, y]") from None
    if not np.all(np.isfinite(p)):
        raise PlanError(name, "must be finite numbers")
    w, h = checker.maze.extent
    if not (0 <= p[0] <= w and 0 <= p[1] <= h):
        raise PlanError(name, f"({p[0]:g}, {p[1]:g}) is outside the map [0, {w:g}] x [0, {h:g}]")
    clearance = float(checker.clearance(p[None, :])[0])
    if clearance <= 0:
        raise PlanError(name, f"({p[0]:g}, {p[1]:g}) is inside an obstacle")
    if clearance < checker.radius:
        raise PlanError(
            name,
            f"({p[0]:g}, {p[1]:g}) is {clearance:.2f} m from an obstacle, closer than the "
            f"robot radius {checker.radius:g} m",
        )
    return p


def _check_fits(maze: Maze, params: PlanParams) -> None:
    """A ``PlanError`` for a robot radius, or radius plus a given safety margin, over half
    the map's shorter side: no point of the map is that far from its edges. Such a radius
    built clearance tables of 0.5 GB before the start was found too close to a wall, and a
    margin of 1000 m made GPMP2's corridor probes take 10 s on a 512 x 512 map."""
    w, h = maze.extent
    fits = 0.5 * min(w, h)
    if params.robot_radius > fits:
        raise PlanError("robot_radius", f"{params.robot_radius:g} m: no point of the "
                        f"{w:g} x {h:g} m map is that far from its edges")
    margin = params.safety_margin
    if margin is not None and params.robot_radius + margin > fits:
        raise PlanError("safety_margin", f"{margin:g} m beyond the robot radius of "
                        f"{params.robot_radius:g} m: no point of the {w:g} x {h:g} m map is "
                        "that far from its edges")


def safety_margin(params: PlanParams, resolution: float) -> float:
    """Metres beyond the robot radius where GPMP2's hinge starts to push.

    By default a cell, or half the robot radius if that is more, but at most 1.25 robot
    radii: a full cell kept a robot of 0.4 cells 6 % longer than the optimum round the many
    corners of an 8-wide maze (Moving AI maze512-8-0, docs/benchmarks.md).
    """
    if params.safety_margin is not None:
        return params.safety_margin
    r = params.robot_radius
    return max(0.5 * r, min(resolution, 1.25 * r))


TURNING_RADIUS_MAX = 2.4  # m: 24 deg/m, a fifth inside the 30 deg/m that counts as no kink


def turning_radius(params: PlanParams) -> float:
    """The smallest turning radius the curvature factors aim for (0 = none).

    By default six robot radii, at most 2.4 m: a USV-like robot turns on a few of its
    own widths, and a small robot in a small maze is not held to a large one.
    """
    if params.turning_radius is not None:
        return params.turning_radius
    return min(6.0 * params.robot_radius, TURNING_RADIUS_MAX)


SHARP_TURN_DEFAULT = float(np.radians(30.0))  # rad/m, the limit without a turning radius


def sharp_turn_limit(params: PlanParams) -> float:
    """Turns sharper than this (rad/m) are reported as sharp turns: the slack the turn polish
    allows (``hybrid.POLISH_SLACK``) over the turning radius's bound, so 30 deg/m for the
    default 2.4 m; 30 deg/m when no turning radius is set. The same for every planner."""
    radius = turning_radius(params)
    return hybrid.POLISH_SLACK / radius if radius > 0 else SHARP_TURN_DEFAULT


def curvature_settings(settings: GPMP2Settings, radius: float) -> GPMP2Settings:
    """GPMP2 settings with the curvature factors bounding turns to ``radius`` (0 = off)."""
    return replace(settings, max_curvature=1.0 / radius if radius > 0 else 0.0)


def sdf_refine(radius: float, resolution: float) -> int:
    """A finer (odd, so cell centre lines are sampled) SDF when the robot is under a cell."""
    return 1 if radius >= resolution else 3


def plan(maze: Maze, start: object, goal: object, params: PlanParams = PlanParams()) -> PlanResult:
    """Plan a collision-free path from ``start`` to ``goal`` (world metres) in ``maze``.

    Raises ``PlanError`` for a malformed problem (bad parameters, start or goal outside the
    map or too close to a wall); returns a ``failure`` result when no path is found in time.
    """
    params.validate()
    t0 = time.perf_counter()
    _check_fits(maze, params)
    checker = ClearanceChecker(maze, params.robot_radius)
    s = check_endpoint(checker, start, "start")
    g = check_endpoint(checker, goal, "goal")
    deadline = Deadline(params.time_limit_s)
    trace = Trace(enabled=params.trace)
    metrics: dict = {"planner": params.planner, "init": params.init}
    if params.planner == "rrt":
        result = _plan_rrt_global(checker, s, g, params, deadline, trace, metrics)
    else:
        # each run fills its own copy: a detour round starts from these keys, not the last's
        result = _plan_gpmp2_family(maze, checker, s, g, params, deadline, trace,
                                    dict(metrics))
        if rounds.margin_round_applies(params, result):
            result, params = _margin_round(maze, checker, s, g, params, deadline, result,
                                           metrics)
        if rounds.detours_apply(params, result):
            result = _detour_rounds(maze, checker, s, g, params, deadline, result, metrics)
        if rounds.final_pass_applies(params, result):
            result = _final_pass(maze, checker, s, g, params, deadline, result)
    result.metrics["total_ms"] = (time.perf_counter() - t0) * 1e3
    return result


# ----------------------------------------------------------------------------- margin round
def _margin_round(maze, checker, s, g, params, deadline, first: PlanResult,
                  metrics: dict) -> tuple[PlanResult, PlanParams]:
    """The whole plan again with ``rounds.MARGIN_ROUND_FACTOR`` x the automatic safety
    margin; the better of the two by ``rounds.margin_round_kept``, and the params that made
    it (the detour rounds and the final pass go on with its margin). A kept round's trace
    replaces the first plan's, with notes that say why it ran and how the two compare;
    otherwise such a note joins the first plan's trace.
    """
    t = time.perf_counter()
    margin = safety_margin(params, maze.resolution)
    smaller = replace(params, safety_margin=rounds.MARGIN_ROUND_FACTOR * margin)
    head = (f"margin round: the route at a safety margin of {margin:.2f} m is "
            f"{first.metrics['init_length_m']:.1f} m, the path "
            f"{first.metrics['path_length_m']:.1f} m; again at {smaller.safety_margin:.2f} m")
    if deadline.expired():
        verdict = "time limit reached, skipped"
    else:
        trace = Trace(enabled=params.trace)
        trace.add(Note(head))
        latest = _plan_gpmp2_family(maze, checker, s, g, smaller, deadline, trace,
                                    dict(metrics))
        if not latest.ok:
            verdict = "no path; not kept"
        else:
            keep = rounds.margin_round_kept(latest.metrics, first.metrics)
            verdict = (f"{_compared(latest.metrics, first.metrics)}; "
                       f"{'kept' if keep else 'not kept'}")
            if keep:
                kept = _noted(latest.trace, Note(f"margin round: {verdict}"), params)
                latest.metrics.update(margin_round=True,
                                      margin_round_ms=(time.perf_counter() - t) * 1e3)
                return replace(latest, trace=kept), smaller
    merged = _noted(first.trace, Note(f"{head}: {verdict}"), params)
    first.metrics.update(margin_round=False, margin_round_ms=(time.perf_counter() - t) * 1e3)
    return replace(first, trace=merged), params


def _noted(trace: Trace, note: Note, params: PlanParams) -> Trace:
    """``trace`` with ``note`` added before its closing events (final path, sharp turns)."""
    return Trace.joined(params.trace, trace.body(), [note], trace.closing())


# ----------------------------------------------------------------------------- final pass
def _final_pass(maze, checker, s, g, params, deadline, kept: PlanResult) -> PlanResult:
    """One more smoothing pass, from the kept path, where it still turns sharply.

    The kept path is free and lies in its corridor, so a pass from it, pulled taut, starts
    where the first runs ended: among random obstacles it shortens the path by several per
    cent and widens many turns (``rounds.final_pass_kept`` decides). The trace gets a
    ``final_pass`` event and the pass's own after the plan's, then the closing events of the
    path kept.
    """
    t = time.perf_counter()
    metrics = dict(kept.metrics)
    settings, bend = _gpmp2_settings(params, maze.resolution)
    sdf = cached_sdf(maze, refine=sdf_refine(params.robot_radius, maze.resolution))
    trace = Trace(enabled=params.trace)
    events = kept.trace.body()
    trace.add(FinalPass(kept.path, metrics["sharp_turns"]))
    path, _, _ = hybrid.smoothing_pass(
        sdf, checker, kept.path, curvature_settings(settings, bend), params.support_spacing,
        trace, params.robot_radius, deadline, source="kept")
    keep, candidate = False, None
    if path is not None:
        path[0], path[-1] = s, g  # the pass verified its own path; the ends moved to s, g
        candidate = _verified(path, checker, params, metrics)
        if candidate is not None:
            keep = rounds.final_pass_kept(candidate, kept.metrics)
            trace.add(Note(f"final pass: {_compared(candidate, kept.metrics)}; "
                           f"{'kept' if keep else 'not kept'}"))
        else:
            trace.add(Note("final pass: its path collides with its ends at the start and "
                           "goal; the kept path stays"))
        trace.add(SmoothedPath(path, keep))
    elif not deadline.expired():
        trace.add(Note("final pass: no path that verifies; the kept path stays"))
    metrics["final_pass"] = keep
    metrics["final_pass_ms"] = (time.perf_counter() - t) * 1e3
    if not keep:
        metrics["verify_ms"] = kept.metrics["verify_ms"]  # the kept path's own check
        return replace(kept, metrics=metrics,
                       trace=Trace.joined(params.trace, events, trace.events,
                                          kept.trace.closing()))
    return _success(path, Trace.joined(params.trace, events, trace.events), metrics, candidate)


def _compared(candidate: dict, kept: dict) -> str:
    """``76.4 m (was 77.0), sharpest turn 60 deg/m (was 61), 16 sharp turns (was 22)``."""
    return (f"{candidate['path_length_m']:.1f} m (was {kept['path_length_m']:.1f}), sharpest "
            f"turn {candidate['curvature_max_deg_per_m']:.0f} deg/m (was "
            f"{kept['curvature_max_deg_per_m']:.0f}), {candidate['sharp_turns']} sharp turns "
            f"(was {kept['sharp_turns']})")


# ----------------------------------------------------------------------------- detours
def _detour_rounds(maze, checker, s, g, params, deadline, first: PlanResult,
                   metrics: dict) -> PlanResult:
    """Plan again on routes that keep away from the sharp turns found so far.

    Where the walls force a sharp turn (two doors at a corner, a gap between obstacles), no
    smoothing of that route removes it; a route through other doors may have none. Each
    round closes a disk round the previous round's severe sharp turns
    (``rounds.turns_to_avoid``; they accumulate) and runs the whole pipeline from the new
    geodesic route. A round's path replaces the best so far when ``rounds.detour_better``;
    the rounds stop at a path without a sharp turn, when the new route is too long, no
    route is left, or time is up. The trace has every round, then the kept path.
    """
    t0 = time.perf_counter()
    radius = rounds.DETOUR_AVOID * maze.resolution
    events = first.trace.round_events(0)
    best, kept, latest, ran = first, 0, first, 0
    places = np.zeros((0, 2))
    cap = rounds.detour_length_cap(first.metrics)  # no longer route can give a path to keep
    for k in range(1, params.detour_rounds + 1):
        if deadline.expired():
            events.append(Note(f"time limit reached: no detour round {k}"))
            break
        sharp = rounds.turns_to_avoid(latest.metrics["sharp_turn_points"],
                                      latest.metrics["sharp_turn_limit_deg_per_m"])
        new = rounds.places_to_avoid(sharp[:, :2], s, g, radius)
        if not len(new):
            events.append(Note("no sharp turn left that a detour could avoid"))
            break
        places = np.vstack([places, new])
        ran += 1
        trace = Trace(enabled=params.trace)
        trace.add(Detour(k, places.copy(), radius))
        latest = _plan_gpmp2_family(maze, checker, s, g, params, deadline, trace, dict(metrics),
                                    avoid=Avoid(places.copy(), radius), init_length_cap=cap)
        events.extend(latest.trace.round_events(k))
        if not latest.ok:
            break  # the failure's note says why; nothing further to avoid
        m = latest.metrics
        accepted = rounds.detour_better(m, best.metrics, first.metrics)
        verdict = "the best so far" if accepted else "not kept"
        events.append(Note(f"detour round {k}: {m['sharp_turns']} sharp turn(s), the sharpest "
                           f"{m['curvature_max_deg_per_m']:.0f} deg/m, "
                           f"{m['path_length_m']:.1f} m; {verdict}"))
        if accepted:
            best, kept = latest, k
            if m["sharp_turns"] == 0:
                break
    out = dict(best.metrics)
    out.update(detour_rounds=ran, detour_kept=kept, detour_ms=(time.perf_counter() - t0) * 1e3)
    trace = Trace.joined(params.trace, events, best.trace.closing())
    return replace(best, metrics=out, trace=trace)


# ----------------------------------------------------------------------------- helpers
def _gpmp2_settings(params: PlanParams, resolution: float) -> tuple[GPMP2Settings, float]:
    """A plan's GPMP2 settings (the hinge at the robot radius plus the safety margin) and
    the turning radius its curvature factors aim for (0 for the paper's exact method)."""
    settings = replace(params.gpmp2,
                       epsilon=params.robot_radius + safety_margin(params, resolution))
    bend = 0.0 if params.init == "straight" and not params.smooth else turning_radius(params)
    return settings, bend


def _verified(path: np.ndarray, checker: ClearanceChecker, params: PlanParams,
              metrics: dict) -> dict | None:
    """The independent check of a path (its time in ``metrics["verify_ms"]``), then its
    ``path_metrics`` with the plan's sharp-turn limit; ``None`` if it collides."""
    t = time.perf_counter()
    free = checker.path_free(path)
    metrics["verify_ms"] = (time.perf_counter() - t) * 1e3
    return path_metrics(path, checker, sharp_turn_limit(params)) if free else None


def _finish(path: np.ndarray, checker: ClearanceChecker, trace: Trace, metrics: dict,
            params: PlanParams) -> PlanResult:
    measured = _verified(path, checker, params, metrics)
    if measured is None:  # never hand out an unverified path
        return _failure("the final path failed the independent collision check", trace, metrics)
    return _success(path, trace, metrics, measured)


def _success(path: np.ndarray, trace: Trace, metrics: dict, measured: dict) -> PlanResult:
    """A verified path (``measured``: its ``_verified`` metrics) closes the plan."""
    metrics.update(measured)
    metrics["success"] = True
    trace.add(FinalPath(path))
    sharp = np.array(metrics["sharp_turn_points"], dtype=float).reshape(-1, 4)
    trace.add(SharpTurns(metrics["sharp_turn_limit_deg_per_m"], sharp[:, :2], sharp[:, 2],
                         sharp[:, 3]))
    return PlanResult("success", None, path, metrics, trace)


def _failure(reason: str, trace: Trace, metrics: dict) -> PlanResult:
    metrics["success"] = False
    trace.add(Note(reason))
    return PlanResult("failure", reason, np.zeros((0, 2)), metrics, trace)


def path_metrics(path: np.ndarray, checker: ClearanceChecker, limit: float | None = None) -> dict:
    """Length, smoothness/curvature and minimum clearance of a path.

    ``curvature_max_open_deg_per_m``: the sharpest turn per metre where the path has at least
    a cell of room (outside passages under two cells wide, where the walls force turns).
    With a sharp-turn ``limit`` (rad/m): ``sharp_turns``, how many places turn more sharply,
    and ``sharp_turn_points``, each as ``[x, y, deg/m, clearance m]`` (``metrics.sharp_turns``;
    clearance as ``ClearanceChecker.clearance``: exact near walls, a lower bound far off).
    """
    out = {"path_length_m": path_length(path)}
    points, turns = turns_at(path)  # the 1 m resampling every curvature figure uses
    out.update(smoothness_of(turns, out["path_length_m"]))
    open_ = checker.clearance(points) >= checker.res
    out["curvature_max_open_deg_per_m"] = (float(np.degrees(turns[open_].max()))
                                           if open_.any() else 0.0)
    out["min_clearance_m"] = checker.min_clearance(path)
    out["waypoints"] = int(len(path))
    if limit is not None:
        where, turn = sharp_places(points, turns, limit)
        room = checker.clearance(where)
        out["sharp_turn_limit_deg_per_m"] = float(np.degrees(limit))
        out["sharp_turns"] = int(len(where))
        out["sharp_turn_points"] = [[round(float(x), 3), round(float(y), 3),
                                     round(float(np.degrees(k)), 2), round(float(c), 3)]
                                    for (x, y), k, c in zip(where, turn, room)]
    return out


def _plan_rrt_global(checker, s, g, params, deadline, trace, metrics) -> PlanResult:
    settings = replace(params.rrt, seed=params.seed, time_limit=deadline.remaining())
    result = plan_rrt(checker, s, g, settings)
    trace.add(RRTTree(-1, 0, result.bounds, result.vertices, result.parents, result.solved))
    metrics.update(
        gpmp2_ms=0.0,
        rrt_ms=result.time_ms,
        smoothing_ms=0.0,
        paper_total_ms=result.time_ms,
        replanned_parts=0,
        rrt_vertices=int(len(result.vertices)),
    )
    if not result.solved:
        return _failure(result.reason or "RRT found no path", trace, metrics)
    trace.add(RRTPath(-1, result.path))
    return _finish(result.path, checker, trace, metrics, params)


@dataclass
class _GlobalRun:
    """One global GPMP2 run, its dense path, the colliding parts, and their repairs."""

    gres: GPMP2Result
    waypoints: np.ndarray
    parts: list[hybrid.Part]
    repairs: list[tuple[hybrid.Part, np.ndarray | None]]
    settings: GPMP2Settings
    hinge: hybrid.CorridorHinge | None

    @property
    def curved(self) -> bool:
        """The run had curvature factors."""
        return self.settings.max_curvature > 0

    @property
    def needs_rrt(self) -> int:
        return sum(local is None for _, local in self.repairs)


def _global_run(sdf, checker, s, g, points, settings, params, bend, trace,
                deadline) -> _GlobalRun:
    """GPMP2 from the initial points, the waypoint finder, and (from a geodesic start) the
    repairs from the initial path; every part of the paper's method is left to RRT."""
    maze = checker.maze
    if params.init == "straight":
        # the paper: a fixed horizon over n_support states, one hinge everywhere
        run_settings, hinge = settings, None
    else:
        hinge = hybrid.corridor_hinge(sdf, points, params.robot_radius, settings)
        run_settings = hybrid.follow_settings(curvature_settings(settings, bend), points,
                                              maze.resolution, hinge.margin)
    gres = hybrid.run_gpmp2(sdf, points, run_settings, "global", trace, hinge=hinge,
                            deadline=deadline)
    waypoints = hybrid.dense_path(gres, run_settings, maze.resolution)
    waypoints[0], waypoints[-1] = s, g  # the priors hold them to ~1e-4 m; make them exact
    settled = hybrid.settle_collisions(sdf, checker, gres, waypoints, run_settings, hinge,
                                       "global", trace, deadline=deadline)
    waypoints = settled.path  # the input's own unless a settling round was kept
    gres = replace(settled.result, time_ms=gres.time_ms + settled.time_ms,
                   iterations=gres.iterations + settled.iterations)
    # settling has checked the path with the finder's own mask: a free one has no parts
    parts = [] if settled.free else hybrid.find_parts(checker, waypoints)
    trace.add(GPMP2Path("global", waypoints, not parts))
    hybrid.record_parts(waypoints, parts, trace)
    if parts and params.init != "straight" and params.planner != "gpmp2":
        stride = hybrid.dense_stride(gres, run_settings, maze.resolution)
        repairs = hybrid.repair_from_initial(checker, waypoints, parts, points, stride)
    else:
        repairs = [(part, None) for part in parts]
    return _GlobalRun(gres, waypoints, parts, repairs, run_settings, hinge)


def _plan_gpmp2_family(maze, checker, s, g, params, deadline, trace, metrics, *,
                       avoid: Avoid | None = None,
                       init_length_cap: float | None = None) -> PlanResult:
    """GPMP2 and what follows it (RRT-GPMP2, or plain GPMP2). ``avoid``: places the initial
    route keeps away from; ``init_length_cap``: a route longer than this (m) is given up."""
    metrics.update(detour_rounds=0, detour_kept=0, detour_ms=0.0, final_pass=False,
                   final_pass_ms=0.0, margin_round=False, margin_round_ms=0.0)
    settings, bend = _gpmp2_settings(params, maze.resolution)
    metrics["epsilon_m"] = settings.epsilon
    metrics["safety_margin_m"] = settings.epsilon - params.robot_radius
    metrics["turning_radius_m"] = bend
    t = time.perf_counter()
    sdf = cached_sdf(maze, refine=sdf_refine(params.robot_radius, maze.resolution))
    metrics["sdf_ms"] = (time.perf_counter() - t) * 1e3

    # 1. initial trajectory (the pluggable step)
    t = time.perf_counter()
    problem = InitProblem(maze, checker, s, g, params.n_support, params.support_spacing,
                          clearance=settings.epsilon, sdf=sdf, avoid=avoid)
    try:
        points = INITIALISERS[params.init](problem)
    except GeodesicError as exc:
        metrics["init_ms"] = (time.perf_counter() - t) * 1e3
        metrics.update(gpmp2_ms=0.0, rrt_ms=0.0, smoothing_ms=0.0, replanned_parts=0)
        what = "no route keeps away from those places" if avoid is not None else "no path exists"
        return _failure(f"{what}: {exc}", trace, metrics)
    metrics["init_ms"] = (time.perf_counter() - t) * 1e3
    metrics["init_length_m"] = path_length(points)
    # the route's closest approach to the walls, at its supports (every taut corner is one)
    metrics["init_clearance_m"] = float(sdf.distance(points).min())
    trace.add(InitialPath("global", params.init, points))
    if init_length_cap is not None and metrics["init_length_m"] > init_length_cap:
        metrics.update(gpmp2_ms=0.0, rrt_ms=0.0, smoothing_ms=0.0, replanned_parts=0)
        return _failure(f"the route is {metrics['init_length_m']:.1f} m, longer than "
                        f"{init_length_cap:.1f} m", trace, metrics)

    # 2. GPMP2 global planning, 3. waypoint finder (and, from a geodesic start, the parts
    # that the verified initial path repairs)
    run = _global_run(sdf, checker, s, g, points, settings, params, bend, trace, deadline)
    metrics["curvature_retry"] = False
    if run.needs_rrt and run.curved and not hybrid.out_of_time(
            deadline, "GPMP2 without the curvature factors", trace):
        # the curvature factors can bend a path into walls where the initial path does not
        # fit back; GPMP2 without them follows the verified start more closely
        trace.add(Note(f"{run.needs_rrt} part(s) of the curvature-bounded path need RRT; "
                       "GPMP2 again without the curvature factors"))
        retry = _global_run(sdf, checker, s, g, points, settings, params, 0.0, trace,
                            deadline)
        retry.gres = replace(retry.gres, time_ms=retry.gres.time_ms + run.gres.time_ms,
                             iterations=retry.gres.iterations + run.gres.iterations)
        metrics["curvature_retry"] = True
        run = retry
    gres, waypoints, parts, repairs = run.gres, run.waypoints, run.parts, run.repairs
    metrics["gpmp2_ms"] = gres.time_ms
    metrics["gpmp2_iterations"] = gres.iterations
    metrics["gpmp2_timed_out"] = gres.timed_out
    if gres.timed_out:
        trace.add(Note(f"time limit reached: GPMP2 stopped after {gres.iterations} iteration(s)"))
    metrics["support_states"] = int(len(points))
    metrics["replanned_parts"] = len(parts)
    metrics["initial_repaired_parts"] = 0
    metrics["rrt_parts"] = 0
    metrics["rrt_ms"] = 0.0
    metrics["smoothing_ms"] = 0.0
    metrics["turns_polished"] = False
    if not parts:
        metrics["paper_total_ms"] = metrics["gpmp2_ms"]
        if params.planner != "gpmp2":  # beyond the paper; plain GPMP2 stays as it is
            polish = hybrid.polish_turns(sdf, checker, gres, waypoints, curvature_settings(
                run.settings, bend), "global", trace, run.hinge, deadline)
            metrics["gpmp2_ms"] += polish.time_ms
            metrics["turns_polished"] = polish.kept
            waypoints = polish.path
        return _finish(waypoints, checker, trace, metrics, params)
    if params.planner == "gpmp2":
        metrics["paper_total_ms"] = metrics["gpmp2_ms"]
        return _failure(f"the GPMP2 path collides in {len(parts)} part(s)", trace, metrics)

    # 4. local re-planning of every part: a verified initial path is put back in where it
    # fits (geodesic initialisation); RRT re-plans the rest, as in the paper
    rrt_settings = replace(params.rrt, seed=params.seed)
    found, parts, locals_ = parts, [], []
    for part, local in repairs:
        # trace events name the first collision part found in this span (spans may merge)
        k = next(i for i, f in enumerate(found) if f.after > part.before)
        if local is not None:
            trace.add(RepairPath(k, "initial", local))
        else:
            res = hybrid.replan_part(checker, waypoints, part, k, rrt_settings, deadline, trace)
            metrics["rrt_ms"] += res.time_ms
            metrics["rrt_parts"] += 1
            if not res.solved:
                metrics["paper_total_ms"] = metrics["gpmp2_ms"] + metrics["rrt_ms"]
                return _failure(f"no local path for collision part {k}: {res.reason}",
                                trace, metrics)
            local = res.path
        parts.append(part)
        locals_.append(local)
    metrics["initial_repaired_parts"] = sum(local is not None for _, local in repairs)
    metrics["paper_total_ms"] = metrics["gpmp2_ms"] + metrics["rrt_ms"]

    # 5. trimmer + integrator
    spliced = hybrid.splice(waypoints, parts, locals_)
    spliced_free = checker.path_free(spliced)
    trace.add(SplicedPath(spliced, spliced_free))
    if not spliced_free:
        return _failure("the spliced path failed the independent collision check", trace, metrics)
    for key, value in path_metrics(spliced, checker).items():
        metrics[f"spliced_{key}"] = value
    if not params.smooth:
        metrics["smoothed"] = False
        return _finish(spliced, checker, trace, metrics, params)

    # 6. beyond the paper: a final GPMP2 pass over the whole spliced path
    smoothed, smooth_ms, metrics["turns_polished"] = hybrid.smoothing_pass(
        sdf, checker, spliced, curvature_settings(settings, bend), params.support_spacing,
        trace, params.robot_radius, deadline
    )
    metrics["smoothing_ms"] = smooth_ms
    metrics["smoothed"] = smoothed is not None
    trace.add(SmoothedPath(smoothed if smoothed is not None else np.zeros((0, 2)),
                           smoothed is not None))
    if smoothed is None:
        trace.add(Note("smoothing pass did not verify; keeping the spliced path"))
        return _finish(spliced, checker, trace, metrics, params)
    smoothed[0], smoothed[-1] = s, g
    return _finish(smoothed, checker, trace, metrics, params)
