"""The planners ``plan`` dispatches to (``planner.pipeline.PLANNERS``), each a small object
with one ``plan(problem)``, as nav2 plugs in its planners: the OMPL planners over the whole
map (``RRTGlobal``: RRT, the paper's baseline; RRTConnect, simplified; RRT*), and the GPMP2
family, plain GPMP2 and RRT-GPMP2, which differ by what they do beyond the
global run (``GPMP2Planner``'s flags). The paper's exact method is a preset of the
parameters (``mode="paper"``, ``PlanParams.resolved``), not a planner of its own.

A GPMP2 candidate is made of the steps of ``planner.pipeline.steps``, in their order: from a
route (``from_route``, the cold path), from an earlier path (``from_warm``, a re-plan under
way) or from the best path so far (``from_path``, the final pass).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from planner.core.result import PlanResult
from planner.core.trace import (
    InitialPath,
    Note,
    RRTPath,
    RRTTree,
    SimplifiedPath,
    SmoothedPath,
    Trace,
)
from planner.optimise import kernels
from planner.pipeline import steps
from planner.pipeline.candidates import CandidateSearch, Route, RouteKind
from planner.pipeline.problem import Problem
from planner.pipeline.report import StageMetrics, raw_path_metrics
from planner.pipeline.steps import NoPathError, Run
from planner.repair.rrt import plan_rrt
from planner.world.collision import densify
from planner.world.geodesic import Avoid


@dataclass(frozen=True)
class RRTGlobal:
    """OMPL's ``algorithm`` over the whole map, start to goal, then the independent check.
    ``simplify`` (or ``rrt.simplify``): OMPL's path simplifier runs on the solution, and the
    simplified path is the one checked and returned; the raw path is in the trace (the
    ``rrt_path`` event) and measured in the metrics (``raw_path_metrics``)."""

    name: str = "rrt"
    algorithm: str = "rrt"
    simplify: bool = False
    warm_start: bool = False

    def prepare(self) -> None:
        """Nothing to load before the clock starts (OMPL is imported with the module)."""

    def plan(self, problem: Problem) -> PlanResult:
        run = Run(problem.world, problem.start, problem.goal, problem.settings,
                  problem.deadline, Trace(enabled=problem.settings.params.trace),
                  problem.metrics)
        return run.outcome(self.solve)

    def solve(self, run: Run) -> PlanResult:
        if run.deadline.remaining() <= 1e-3:  # the World took the whole budget (a huge map)
            run.report.update(gpmp2_ms=0.0, rrt_ms=0.0, smoothing_ms=0.0, paper_total_ms=0.0,
                              replanned_parts=0, rrt_vertices=0)
            raise NoPathError("time limit reached before RRT could start")
        rrt = run.settings.rrt
        settings = replace(rrt, algorithm=self.algorithm, simplify=self.simplify or rrt.simplify,
                           time_limit=run.deadline.remaining())
        result = plan_rrt(run.world.checker, run.start, run.goal, settings)
        run.trace.add(RRTTree(-1, 0, result.bounds, result.vertices, result.parents,
                              result.solved))
        run.report.update(
            gpmp2_ms=0.0,
            rrt_ms=result.time_ms,
            smoothing_ms=0.0,
            paper_total_ms=result.time_ms,
            replanned_parts=0,
            rrt_vertices=int(len(result.vertices)),
        )
        if not result.solved:
            raise NoPathError(result.reason or "RRT found no path")
        run.trace.add(RRTPath(-1, result.raw_path))
        if settings.simplify:
            run.report.update(raw_path_metrics(result.raw_path, run.settings.sharp_limit))
            run.trace.add(SimplifiedPath(result.path))
        return steps.verify(run, result.path)


@dataclass(frozen=True)
class GPMP2Planner:
    """GPMP2 from an initial route, and what follows it. ``repair``: the colliding parts of
    GPMP2's path are re-planned (from the initial route where it fits, else RRT) and
    spliced in, RRT-GPMP2's method; without it a colliding path is a failure (plain GPMP2).
    ``polish_turns``: the refine's curvature steps follow the global run. ``variations``:
    candidate routes follow the first where its path asks for them (``CandidateSearch``).
    ``warm_start``: a plan may start from an earlier path (``warm_path``)."""

    name: str
    repair: bool
    polish_turns: bool
    variations: bool
    warm_start: bool

    def prepare(self) -> None:
        """GPMP2's compiled kernel, loaded (once per process) before the plan's clock starts:
        a fresh process's first plan does not spend its time limit on it."""
        kernels.preload()

    def plan(self, problem: Problem) -> PlanResult:
        return CandidateSearch(self, problem).run()

    def solve(self, route: Route, problem: Problem) -> PlanResult:
        """One candidate: its route's steps, or the failure where they stopped. Every
        candidate's metrics have the stage keys (``StageMetrics``; 0 for a stage it did not
        run)."""
        run = Run(problem.world, problem.start, problem.goal, route.settings, problem.deadline,
                  Trace(enabled=route.params.trace), problem.metrics, StageMetrics())
        if route.kind is RouteKind.FINAL_PASS:
            return run.outcome(self.from_path, route.start_path,
                               scale=run.tuning.final_pass_spacing)
        if route.kind is RouteKind.WARM:
            return run.outcome(self.from_warm, route.start_path)
        return run.outcome(self.from_route, route.avoid)

    def from_route(self, run: Run, avoid: Avoid | None) -> PlanResult:
        """The paper's steps from the initial route (kept away from ``avoid``, a detour)."""
        settings, stages, report = run.settings, run.stages, run.report
        report["epsilon_m"] = settings.epsilon
        report["safety_margin_m"] = settings.epsilon - settings.params.robot_radius
        report["turning_radius_m"] = settings.bend
        points = steps.initial_trajectory(run, avoid)  # 1
        gpmp2 = steps.gpmp2_global(run, points, turns=self.polish_turns)  # 2
        parts = steps.waypoint_finder(run, gpmp2.path, gpmp2=gpmp2)  # 3
        if gpmp2.refined.result.timed_out:
            run.trace.add(Note(f"time limit reached: GPMP2 stopped after "
                               f"{gpmp2.refined.iterations} iteration(s)"))
        if not parts:
            report["paper_total_ms"] = stages.gpmp2_ms
            return steps.verify(run, gpmp2.path)
        if not self.repair:
            report["paper_total_ms"] = stages.gpmp2_ms
            raise NoPathError(f"the GPMP2 path collides in {len(parts)} part(s)")
        follows = settings.params.follows_route  # a route through the maze goes back in
        try:  # 4
            spans, locals_ = steps.local_replanning(
                run, gpmp2.path, parts, points if follows else None,
                gpmp2.stride(run.world.res) if follows else None)
        finally:  # the paper's time, whether or not every part was re-planned
            report["paper_total_ms"] = stages.gpmp2_ms + stages.rrt_ms
        spliced = steps.trim_and_integrate(run, gpmp2.path, spans, locals_)  # 5
        if not settings.params.smooth:
            report["smoothed"] = False
            return steps.verify(run, spliced)
        smoothed, stages.turns_polished = steps.smoothing(run, spliced)  # 6
        report["smoothed"] = smoothed is not None
        run.trace.add(SmoothedPath(smoothed if smoothed is not None else np.zeros((0, 2)),
                                   smoothed is not None))
        if smoothed is None:
            run.trace.add(Note("smoothing pass did not verify; keeping the spliced path"))
            return steps.verify(run, spliced)
        return steps.verify(run, smoothed)

    def from_warm(self, run: Run, warm: np.ndarray) -> PlanResult:
        """An earlier path (``warm``, from the start to the goal) in the changed world: the
        waypoint finder, RRT for each colliding part, trimmer and integrator as after the
        paper's GPMP2 run, then GPMP2 over the whole spliced path (as ``from_path``,
        warm-started: its supports lie on the path) and the independent check. A clear path
        is kept as it is."""
        run.trace.add(InitialPath("global", "warm", warm))
        # points on every leg at most a cell apart: the finder then cuts out a colliding part,
        # not a whole long leg
        path = densify(warm, run.world.res)
        parts = steps.waypoint_finder(run, path)  # 3
        if not parts:
            run.trace.add(Note("the earlier path is clear: kept as it is"))
            run.report["paper_total_ms"] = 0.0
            return steps.verify(run, path)
        spans, locals_ = steps.local_replanning(run, path, parts)  # 4: RRT for every part
        run.report["paper_total_ms"] = run.stages.rrt_ms
        spliced = steps.trim_and_integrate(run, path, spans, locals_, check=False)  # 5
        if run.params.smooth:  # 6
            smoothed = run.outcome(self.from_path, spliced, source="spliced", quick_pull=True)
            if smoothed.ok:
                return smoothed
            run.trace.add(Note("smoothing pass did not verify; keeping the spliced path"))
        return steps.verify(run, spliced)

    @staticmethod
    def from_path(run: Run, path: np.ndarray, *, source: str = "kept", scale: float = 1.0,
                  quick_pull: bool = False) -> PlanResult:
        """GPMP2 from a verified ``path`` (the best so far, for the final pass), pulled taut
        and smoothed (``steps.smoothing``), then the independent check."""
        smoothed, _ = steps.smoothing(run, path, source=source, scale=scale,
                                      quick_pull=quick_pull)
        if smoothed is None:
            raise NoPathError("no path from it verifies")
        run.trace.add(SmoothedPath(smoothed, True))
        return steps.verify(run, smoothed)
