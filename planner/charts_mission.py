"""Planning on a real chart: the vessel from a boat preset, the world from the chart, the plan
on its conservative raster (``planner.pipeline.plan``), then the check against its vector
hazards. Not for navigation.

On a window too large to rasterise whole the plan runs in the window of the route's
corridor (``planner.world.charts.corridor``), cut from the chart and handed back in the
caller's frame.

This module is in the top layer, beside ``planner.usv`` (it imports ``planner.pipeline`` and
the presets); ``planner.world.charts`` below it reads, rasterises and verifies, and knows
neither.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from planner.core.metrics import path_length
from planner.core.params import PlanParams
from planner.core.result import PlanResult
from planner.pipeline import plan
from planner.usv.params import DEFAULT_VESSEL, mission_radius, vessel
from planner.world.charts import (
    NOT_FOR_NAVIGATION,
    ChartError,
    ChartInfo,
    ChartVessel,
    ChartWorld,
    PathCheck,
)
from planner.world.charts import chart_info as _chart_info
from planner.world.charts import load_chart as _load_chart
from planner.world.charts.corridor import Corridor, chart_corridor
from planner.world.charts.frame import DEFAULT_RESOLUTION
from planner.world.charts.hazards import DEFAULT_UKC

_PRESET = object()  # "the preset's value" for air_draft, where None means unknown


def chart_vessel(name: str = DEFAULT_VESSEL, *, draft: float | None = None,
                 ukc: float = DEFAULT_UKC, air_draft: float | None | object = _PRESET,
                 radius: float | None = None) -> ChartVessel:
    """The chart vessel of a boat preset (``planner.usv.VESSELS``): its draft and air draft
    (``BoatParams.draft`` / ``air_draft``, the WAM-V 20's by default), ``ukc`` 0.5 m, and the
    robot radius of a mission, the hull's reach plus the tracking margin
    (``planner.usv.mission_radius``). Any of them may be given instead; ``air_draft=None``:
    unknown (every bridge and overhead cable a hazard)."""
    boat = vessel(name).params
    return ChartVessel(
        draft=boat.draft if draft is None else draft,
        radius=mission_radius(boat) if radius is None else radius,
        air_draft=boat.air_draft if air_draft is _PRESET else air_draft,  # type: ignore[arg-type]
        ukc=ukc,
    )


def load_chart(path: str | Path, *, bbox=None, resolution: float = DEFAULT_RESOLUTION,
               vessel: ChartVessel | None = None, layer=None,
               where: str | None = None) -> ChartWorld:
    """``planner.world.charts.load_chart`` with the default vessel (:func:`chart_vessel`)."""
    return _load_chart(path, vessel=vessel or chart_vessel(), bbox=bbox,
                       resolution=resolution, layer=layer, where=where)


def chart_info(path: str | Path, *, draft: float | None = None, ukc: float = DEFAULT_UKC,
               air_draft: float | None | object = _PRESET) -> ChartInfo:
    """``planner.world.charts.chart_info`` with the default vessel's draft and air draft."""
    v = chart_vessel(draft=draft, ukc=ukc, air_draft=air_draft)
    return _chart_info(path, draft=v.draft, ukc=v.ukc, air_draft=v.air_draft)


@dataclass(frozen=True)
class ChartPlan:
    """A plan on a chart: the pipeline's ``result`` (a failure if the vector check refused
    its path), the path in latitude / longitude (``(N, 2)`` ``[lat, lon]``; empty without a
    path or a geo-reference), the vector ``check``, the chart's ``provenance`` and the
    ``timings`` (s) of the plan and the check."""

    result: PlanResult
    path_geo: np.ndarray
    check: PathCheck | None
    provenance: dict
    world: ChartWorld = field(repr=False)
    timings: dict = field(default_factory=dict)
    notice: str = NOT_FOR_NAVIGATION

    @property
    def ok(self) -> bool:
        return self.result.ok and self.check is not None and self.check.clear


def _point(value: object, name: str) -> np.ndarray:
    try:
        p = np.asarray(value, dtype=float).reshape(2)
    except (TypeError, ValueError):
        raise ChartError(f"{name} must be a pair of numbers, got {value!r}") from None
    if not np.isfinite(p).all():
        raise ChartError(f"{name} must be finite numbers, got {value!r}")
    return p


@dataclass(frozen=True)
class ChartProblem:
    """A mission on a chart before it is planned: the ``world`` and the ``start`` and
    ``goal`` in its local metres, both checked navigable for the vessel.

    Whatever plans it (``plan_on_chart``, the command line's ``plan`` and ``simulate``) plans
    on ``world.maze`` with :meth:`params`, then hands the result to :meth:`checked`.

    On a window too large to rasterise whole (``parent``), ``world`` is the window of the
    route's ``corridor`` cut from it (a frame of its own: ``start``, ``goal`` and the path are
    in its metres, ``path_geo`` in latitude and longitude); ``plan_on_chart`` widens the
    corridor when its path does not prove it held the optimum, a caller that plans itself
    plans in the first. ``seconds``: what the problem cost before the plan (the chart's
    load, once, and the corridor's window)."""

    world: ChartWorld
    start: np.ndarray
    goal: np.ndarray
    parent: ChartWorld | None = None
    corridor: Corridor | None = None
    seconds: float = 0.0

    def params(self, params: PlanParams | None = None) -> PlanParams:
        """``params`` with the vessel's robot radius (the world was built for it)."""
        return replace(params or PlanParams(), robot_radius=self.world.radius)

    def checked(self, result: PlanResult) -> tuple[PlanResult, PathCheck | None, float]:
        """``(result, check, seconds)``: a path checked against the vector hazards, its
        clearance added to the metrics; one closer to them than the radius is returned as
        a failure (the raster is conservative, so this is a safety net, not a step that is
        expected to act). A result without a path passes through unchecked. ``total_ms``
        then covers the whole mission: the chart's load (:meth:`ChartWorld.load_seconds`),
        the corridor's window, the plan and this check (``chart_ms``: the first two)."""
        before = self.seconds * 1e3
        metrics = {**result.metrics, "chart_ms": before,
                   "total_ms": before + float(result.metrics.get("total_ms", 0.0))}
        if not result.ok:
            return replace(result, metrics=metrics), None, 0.0
        world = self.world
        t0 = time.perf_counter()
        check = world.check_path(result.path)
        seconds = time.perf_counter() - t0
        metrics.update(vector_clearance_m=check.min_clearance, vector_clear=check.clear,
                       vector_hazards=check.hazards, vector_check_ms=seconds * 1e3,
                       total_ms=metrics["total_ms"] + seconds * 1e3)
        if check.clear:
            return replace(result, metrics=metrics), check, seconds
        where = world.describe_point(np.array(check.at))
        reason = (f"the path comes {check.min_clearance:.2f} m from {check.hazard_class} at "
                  f"{where}, closer than the robot radius {check.radius:g} m: refused by the "
                  "check against the chart's vectors")
        return (replace(result, status="failure", reason=reason, path=np.zeros((0, 2)),
                        metrics=metrics), check, seconds)

    def path_geo(self, path: np.ndarray | None) -> np.ndarray:
        """``(N, 2)`` ``[lat, lon]`` of a local path; empty without a path or a
        geo-reference (a nav2 map)."""
        if path is None or not len(path) or self.world.window is None:
            return np.zeros((0, 2))
        return self.world.to_lat_lon(np.asarray(path, dtype=float))

    def to_dict(self, path: np.ndarray | None) -> dict:
        """What a plan's JSON adds on a chart: ``path_geo`` (``[lat, lon]`` pairs, 7
        decimals: about 1 cm), the chart's ``provenance`` and the ``notice``."""
        return {"path_geo": self.path_geo(path).round(7).tolist(),
                "provenance": self.world.provenance, "notice": NOT_FOR_NAVIGATION}


def chart_problem(world: ChartWorld, start: object, goal: object, *,
                  frame: str = "geo") -> ChartProblem:
    """The problem from ``start`` to ``goal`` on ``world``. ``frame``: ``geo`` (points are
    ``[lat, lon]``) or ``local`` (metres in the world's frame). A start or goal the vessel
    cannot be at (on land, too shallow for the draft, on or too near a hazard) is a
    ``ChartError`` that says which and how far the nearest navigable water is."""
    if frame not in ("geo", "local"):
        raise ChartError(f"frame must be 'geo' or 'local', got {frame!r}")
    s, g = _point(start, "start"), _point(goal, "goal")
    t0 = time.perf_counter()
    if frame == "geo":
        s, g = world.to_local(s[None, :])[0], world.to_local(g[None, :])[0]
    if world.whole:
        world.check_endpoint(s, "start")
        world.check_endpoint(g, "goal")
        return ChartProblem(world, s, g, seconds=_since(t0) + world.load_seconds())
    # a large window: the endpoints are checked in the corridor's window (the same hazards
    # round them, its own cells); a point outside the window is said so first
    for name, p in (("start", s), ("goal", g)):
        if not world.inside(p[None, :])[0]:
            world.check_endpoint(p, name)
    coarse = world.coarse
    corridor = chart_corridor(coarse.classes, coarse.cell, s, g)
    return in_corridor(ChartProblem(world, s, g, seconds=world.load_seconds()), corridor, t0)


def _since(t0: float) -> float:
    return time.perf_counter() - t0


def in_corridor(problem: ChartProblem, corridor: Corridor, t0: float) -> ChartProblem:
    """``problem`` (on a large window: its ``world``, or its ``parent`` once cut) planned in
    the window of ``corridor``: cut, its endpoints carried over by latitude and longitude
    and checked there too (its cells lie otherwise). ``t0``: when the problem began."""
    parent = problem.parent or problem.world
    start, goal = problem.start, problem.goal
    if problem.parent is not None:  # back to the parent's frame
        start, goal = _carried(problem.world, parent, np.array([start, goal]))
    world = parent.cut(*corridor.rect(parent.extent))
    s, g = _carried(parent, world, np.array([start, goal]))
    world.check_endpoint(s, "start")
    world.check_endpoint(g, "goal")
    return ChartProblem(world, s, g, parent, corridor, problem.seconds + _since(t0))


def _carried(a: ChartWorld, b: ChartWorld, points: np.ndarray) -> np.ndarray:
    """Local points ``(N, 2)`` of ``a`` in the frame of ``b`` (through latitude and
    longitude: the frames are projections of their own)."""
    return b.to_local(a.to_lat_lon(points))


def plan_on_chart(chart: ChartWorld | str | Path, start: object, goal: object, *,
                  params: PlanParams | None = None, frame: str = "geo",
                  **load: object) -> ChartPlan:
    """Plan from ``start`` to ``goal`` on a chart world (or a chart file, loaded with
    ``load``'s keywords: ``bbox``, ``resolution``, ``vessel``...): :func:`chart_problem`,
    ``plan()`` on the raster with the vessel's radius (``params.robot_radius`` is replaced
    by it), then :meth:`ChartProblem.checked` against the vector hazards."""
    world = chart if isinstance(chart, ChartWorld) else load_chart(chart, **load)  # type: ignore[arg-type]
    problem = chart_problem(world, start, goal, frame=frame)
    t0 = time.perf_counter()
    result = plan(problem.world.maze, problem.start, problem.goal, problem.params(params))
    rounds = 1
    while problem.corridor is not None and not problem.corridor.holds(_length(result)):
        t1 = time.perf_counter()  # the corridor may have missed the optimum: widen it
        wider = problem.corridor.widened(_length(result))
        extent = problem.parent.extent
        if wider.rect(extent) == problem.corridor.rect(extent):
            problem = replace(problem, corridor=wider)  # the same window held it all along
            continue
        spent = problem.seconds + float(result.metrics.get("total_ms", 0.0)) / 1e3
        problem = in_corridor(replace(problem, seconds=spent), wider, t1)
        result = plan(problem.world.maze, problem.start, problem.goal, problem.params(params))
        rounds += 1
    timings = {"plan_s": time.perf_counter() - t0, "corridor_rounds": rounds}
    if problem.parent is not None:
        timings["corridor_window"] = list(problem.world.size)
    result, check, seconds = problem.checked(result)
    if check is not None:
        timings["verify_s"] = seconds
    geo = problem.path_geo(result.path if result.ok else None)
    if problem.parent is not None and result.ok:  # the path in the caller's frame
        result = replace(result, path=world.to_local(geo))
    return ChartPlan(result, geo, check, world.provenance, world, timings)


def _length(result: PlanResult) -> float | None:
    return path_length(result.path) if result.ok else None


__all__ = ["ChartPlan", "ChartProblem", "chart_info", "chart_problem", "chart_vessel",
           "in_corridor", "load_chart", "plan_on_chart"]
