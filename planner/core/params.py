"""Every parameter of a plan, in one place: ``PlanParams`` (what the caller chooses),
``GPMP2Settings`` (gpmp2's TrajOptimizerSetting), ``RRTSettings`` (OMPL's planner settings)
and ``Tuning`` (the engine's tunables, with why each has its value).

Plain frozen dataclasses: importing them loads neither gtsam nor OMPL, so the API's schemas,
the CLI's parser and the scene's form read defaults, bounds and help here. Each field of
``PlanParams``, ``GPMP2Settings`` and ``RRTSettings`` is a :func:`knob`: its default, unit,
range, help and why, read back with :func:`knob_of` (``knob_of(PlanParams, "robot_radius")``).
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from planner.core.errors import PlanError
from planner.core.planners import PLANNERS, RRT_ALGORITHMS, SPECS, canonical, planners_help

#: what each ``mode`` sets, whatever the other knobs say: ``paper`` is the paper's exact
#: method (a straight-line start, one plain GPMP2 run, RRT for every colliding part, no
#: smoothing, no curvature factors, no further candidates)
PRESETS: dict[str, dict] = {
    "default": {},
    "paper": {"init": "straight", "smooth": False, "detour_rounds": 0, "final_pass": False},
}


MODES = tuple(PRESETS)


INITS = ("geodesic", "straight")


MAX_SUPPORTS = 10_000  # GPMP2 support states at most: its work grows with them


DEFAULT_INIT = "geodesic"


MAX_RADIUS = 1000.0  # m, a robot radius (or a safety margin); maze files are held to it too


MAX_TIME_LIMIT = 3600.0  # s, a plan's wall-clock budget (a server caps it lower)


SEED_MAX = 2**31 - 1  # OMPL's and numpy's seeds are 32-bit


# floors of the positive knobs: far below any useful value, far above the subnormal floats
# (5e-324 ...) at which the engine's arithmetic over- or underflows (a support spacing of
# 5e-324 m asked for infinitely many support states, a qc of 1e-310 gave a singular GP
# covariance, a resolution of 1e-310 m an OMPL segment length of 0)
POSITIVE_MIN = 1e-6


MIN_QC = 1e-9  # GP power spectral density: the smallest the solver accepts


MIN_SIGMA = 1e-9  # obstacle factor sigma: likewise


# ----------------------------------------------------------------------------- knobs
@dataclass(frozen=True)
class Knob:
    """One parameter as the API's schemas, the CLI's options and the scene's form offer it.

    ``lo``/``hi``: the range a caller may choose (``lo < value`` if ``lo_open``, else
    ``lo <= value``; ``value <= hi``), which ``PlanParams.validate`` checks; ``None``: no
    bound, or a setting no caller is offered (its dataclass's ``validate`` is its check).
    ``unit``: what the API reports (``None`` for counts, fractions and the factor sigmas,
    whose dimension ``why`` gives). ``help``: what it is, in a caller's words (the API's
    description); ``why``: why the default and the range are what they are.
    """

    default: Any = None
    unit: str | None = None
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    choices: tuple[str, ...] | None = None
    help: str = ""
    why: str = ""
    name: str = ""

    def problem(self, value: Any) -> str | None:
        """What is wrong with ``value`` for this knob's range (``None``: nothing)."""
        if self.lo is None and self.hi is None:
            return None
        if value is None or isinstance(value, bool) or not isinstance(value, numbers.Real):
            return None  # the type is the dataclass's own check
        lo_ok = self.lo is None or (value > self.lo if self.lo_open else value >= self.lo)
        if lo_ok and (self.hi is None or value <= self.hi) and math.isfinite(value):
            return None
        return f"must be {self.range_text()}"

    def range_text(self) -> str:
        """``between 2 and 10000``, ``> 0 and at most 3600 s``, ``>= 0``: the range in words."""
        unit = f" {self.unit}" if self.unit else ""
        lo, hi = _number(self.lo), _number(self.hi)
        if self.lo is not None and self.hi is not None:
            if self.lo_open:
                return f"> {lo} and at most {hi}{unit}"
            return f"between {lo} and {hi}{unit}"
        if self.lo is not None:
            return f"{'>' if self.lo_open else '>='} {lo}{unit}"
        if self.hi is not None:
            return f"at most {hi}{unit}"
        return "a finite number"


def _number(value: float | None) -> str:
    """``2147483647``, ``1e-06``, ``0.5``: a bound as people write it."""
    if value is None:
        return ""
    return str(int(value)) if float(value).is_integer() else f"{value:g}"


def knob(default: Any = dataclasses.MISSING, unit: str | None = None, *, lo: float | None = None,
         hi: float | None = None, gt: float | None = None, choices: tuple[str, ...] | None = None,
         help: str = "", why: str = "", factory: Any = None) -> Any:
    """A dataclass field with its :class:`Knob` as metadata (``gt=x``: ``lo=x``, open);
    ``factory``: a default built per instance (a nested settings class)."""
    if gt is not None:
        lo = gt
    meta = Knob(None if factory is not None else default, unit, lo, hi, gt is not None,
                choices, help, why)
    if factory is not None:
        return field(default_factory=factory, metadata={"knob": meta})
    return field(default=default, metadata={"knob": meta})


def knob_of(cls: type, name: str) -> Knob:
    """The :class:`Knob` of field ``name`` of ``cls`` (``KeyError`` if it has none)."""
    for f in dataclasses.fields(cls):
        if f.name == name:
            return replace(f.metadata["knob"], name=name)
    raise KeyError(f"{cls.__name__} has no field {name!r}")


def knobs(cls: type) -> dict[str, Knob]:
    """Every field's :class:`Knob`, in field order."""
    return {f.name: replace(f.metadata["knob"], name=f.name)
            for f in dataclasses.fields(cls) if "knob" in f.metadata}


@dataclass(frozen=True)
class GPMP2Settings:
    """GPMP2 parameters (gpmp2's TrajOptimizerSetting, plus the LM schedule)."""

    total_time: float = knob(10.0, "s", help="duration of the trajectory",
                             why="sets the support states' spacing in time; the path is the answer")
    qc: float = knob(1.0, lo=POSITIVE_MIN, hi=10_000, help="GP power spectral density",
                     why="m^2/s^3; gpmp2's unit Qc_model; the floor keeps the GP covariance "
                     "regular")
    epsilon: float = knob(5.0, "m", help="hinge safety distance from walls (>= robot radius)",
                          why="a plan sets it: robot radius + safety margin")
    obstacle_sigma: float = knob(0.1, lo=POSITIVE_MIN, hi=100, help="obstacle factor sigma",
                                 why="m; gpmp2's cost_sigma; the floor keeps the hinge finite")
    check_inter: int = knob(5, lo=0, hi=50, help="interpolated obstacle checks per interval",
                            why="gpmp2's obs_check_inter")
    fix_sigma: float = knob(1e-4, help="start/goal prior sigma",
                            why="gpmp2's conf and vel prior sigma: the end points are held")
    max_iterations: int = knob(100, lo=0, hi=1000, help="Levenberg-Marquardt iterations",
                               why="gpmp2's max_iter; the plan's time limit ends a run sooner")
    lambda_initial: float = knob(10.0, help="Levenberg-Marquardt's initial damping",
                                 why="1 or 0.1 saved no iterations and cost sharp turns on 16room "
                                 "(docs/benchmarks.md)")
    lambda_factor: float = knob(10.0, help="damping factor of a rejected or accepted step",
                                why="gtsam's lambdaFactor")
    lambda_upper: float = knob(1e8, help="damping at which a step is given up")
    relative_tol: float = knob(1e-2, help="relative error decrease at which LM ends, in [0, 1)",
                               why="gpmp2's rel_thresh is 1e-6; 1 % ends the runs sooner")
    follow_relative_tol: float = knob(
        5e-2, help="relative_tol of the runs that follow a verified initial path",
        why="the geodesic and smoothing runs start near a good optimum; past a 5 % gain an "
        "iteration no longer shortens or smooths the path")
    undamped_relative_stop: bool = knob(
        False, help="end on the relative decrease only after a step that needed no extra "
        "damping", why="with a loose tolerance, a small gain from a shrunken trust region is "
        "a poor model, not an end")
    absolute_tol: float = knob(1e-6, help="absolute error decrease at which LM ends")
    max_curvature: float = knob(0.0, "rad/m", help="bound of the curvature factors; 0 = none",
                                why="the paper has none; a plan sets it from turning_radius")
    curvature_sigma: float = knob(0.02, "rad", help="curvature factor sigma")
    solver: str = knob("linear-graph", choices=("linear-graph", "gtsam-lm"),
                       help="linear-graph (this package's LM) or gtsam-lm (gtsam's optimiser)")
    start_heading: float | None = knob(
        None, "rad", help="the start state's velocity points this way, counter-clockwise from "
        "+x; None: along the initial trajectory", why="a boat under way cannot turn on the spot")

    def validate(self) -> None:
        if self.total_time <= 0 or self.qc <= 0 or self.obstacle_sigma <= 0:
            raise ValueError("total_time, qc and obstacle_sigma must be positive")
        # below these the GP covariance is singular and the hinge residuals overflow
        # (qc 1e-310 and obstacle_sigma 5e-324 raised deep inside the solver)
        if not (MIN_QC <= self.qc < np.inf and MIN_SIGMA <= self.obstacle_sigma < np.inf):
            raise ValueError(f"qc must be finite and at least {MIN_QC:g}, obstacle_sigma "
                             f"finite and at least {MIN_SIGMA:g}")
        if self.epsilon < 0:
            raise ValueError("epsilon must be >= 0")
        if self.max_curvature < 0 or self.curvature_sigma <= 0:
            raise ValueError("max_curvature must be >= 0 and curvature_sigma positive")
        if not (0 <= self.relative_tol < 1 and 0 <= self.follow_relative_tol < 1):
            raise ValueError("relative_tol and follow_relative_tol must be in [0, 1)")
        if self.check_inter < 0 or self.max_iterations < 0:
            raise ValueError("check_inter and max_iterations must be >= 0")
        if self.start_heading is not None and not np.isfinite(self.start_heading):
            raise ValueError("start_heading must be a finite angle in radians")
        if self.solver not in ("linear-graph", "gtsam-lm"):
            raise ValueError(f"unknown GPMP2 solver {self.solver!r}")


@dataclass(frozen=True)
class RRTSettings:
    """RRT parameters; ``step`` is OMPL's ``range`` (the paper: 10 m)."""

    algorithm: str = knob("rrt", choices=RRT_ALGORITHMS,
                          help="OMPL planner of rrt-gpmp2's local re-planning (the paper: rrt); "
                          "with planner rrt, rrtconnect or rrtstar is the old spelling of "
                          "planner rrtconnect or rrtstar",
                          why="the paper's; the baselines rrtconnect and rrtstar fix their own")
    step: float = knob(10.0, "m", lo=POSITIVE_MIN, hi=10_000, help="RRT step length (OMPL range)",
                       why="the paper's 10 m")
    goal_bias: float = knob(0.05, lo=0, hi=1, help="RRT goal sampling bias",
                            why="OMPL's default: the fraction of samples drawn at the goal")
    time_limit: float = knob(5.0, "s", help="OMPL's solve time of an RRT run",
                             why="a plan sets it: the time left of its own limit")
    seed: int = knob(0, help="OMPL's random seed", why="a plan sets it from its own seed")
    simplify: bool = knob(False, help="OMPL's PathSimplifier after solving, within the time limit",
                          why="off for the paper: GPMP2 smooths the path instead")

    def validate(self) -> None:
        if self.algorithm not in RRT_ALGORITHMS:
            raise ValueError(
                f"unknown RRT algorithm {self.algorithm!r}: choose from {list(RRT_ALGORITHMS)}"
            )
        if not (self.step > 0 and np.isfinite(self.step)):
            raise ValueError("step must be a positive number of metres")
        if not 0.0 <= self.goal_bias <= 1.0:
            raise ValueError("goal_bias must be in [0, 1]")
        if not self.time_limit > 0:
            raise ValueError("time_limit must be positive")


@dataclass(frozen=True)
class Tuning:
    """Every tunable of a plan, with why it has its value: the candidates, the route, the
    hinge and the refine's continuations. One frozen value, ``TUNING``; a variant is
    ``replace(TUNING, ...)``."""

    #: a route at the margin this much longer than the path squeezes it: try a smaller one
    margin_squeeze: float = 1.05
    #: the smaller margin, x the automatic one (small-perfect: 129.1 -> 121.1 m)
    margin_factor: float = 0.5
    #: a candidate may be at most this much longer than the first path to replace a path
    length_slack: float = 1.02
    #: ... and at most this much longer than the first route (the shortest, pulled taut,
    #: within about 1 % of the optimum: the length target of 1.05 x holds)
    route_slack: float = 1.045
    #: cells: the radius of the disk a detour keeps away from, per sharp turn
    detour_avoid: float = 1.0
    #: a path with more sharp turns gets no detours: in the benchmark no detour from 30 to
    #: 218 sharp turns was ever kept, and five cost 3-10 s
    detour_max_sharp: int = 12
    #: turns over this times the limit are avoided first (a mild one often lies on the
    #: route a detour should find)
    detour_severe: float = 1.25

    #: a re-plan's warm path (the rest of the old path, repaired) this much longer than the
    #: rest of the old path is checked against the route from where the robot is, and this
    #: much longer than that route gives way to it: a wall across a corridor sends the
    #: repair round the whole maze (usv-demo: 1879 m against 882 m)
    warm_slack: float = 1.2

    # --- the route (planner.route.initial)
    #: cells beyond the robot radius that a taut route through narrow doors keeps
    route_slack_cells: float = 0.05
    #: cells: a safety margin under this gets no route of its own, whose checks would need
    #: steps as fine (a robot radius of 1e-6 m took 30 s on a 3 x 9 maze)
    min_margin_cells: float = 0.01
    # --- GPMP2's hinge and turns (planner.pipeline)
    #: the automatic safety margin's scale: the World's SDF is exact at half-cell spacing;
    #: the cell-centre field before it read up to a fifth of a cell too far near convex
    #: corners, so the same margin acted smaller there. This keeps the pinned regression
    #: set's paths (bench/regression.py) as short
    margin_scale: float = 0.75
    #: m: the largest default turning radius, 24 deg/m, a fifth inside the 30 deg/m that
    #: counts as no kink
    turning_radius_max: float = 2.4
    # --- the refine's continuation schedule (planner.optimise.refine)
    #: continuation steps at most after the first LM run
    refine_steps: int = 4
    #: obstacle sigma factor, per step, round each colliding interval
    settle_stiffer: float = 0.25
    #: a path that turns more sharply than this times the bound gets stiffer curvature
    #: factors (and sharp turns are reported above it)
    polish_slack: float = 1.25
    #: the curvature steps' sigmas relative to the first run's, soft to stiff
    curvature_schedule: tuple[float, ...] = (0.1,)
    #: the curvature steps' relative stopping tolerance
    polish_tol: float = 5e-3
    #: the longest a curvature step may make the free path, relative
    polish_length: float = 1.005
    #: the final pass's support spacing, x the automatic one: a finer pass turns and
    #: threads gaps more closely (random-clutter: 18 -> 16 sharp turns, 8room_000: 30 -> 27)
    final_pass_spacing: float = 0.5
    #: how often repair spans that cannot be put back merge with their neighbours
    merge_rounds: int = 3


TUNING = Tuning()

# PlanParams' fields with a range (``PlanParams.validate``), and those of them that count
_RANGED = ("robot_radius", "seed", "time_limit_s", "safety_margin", "turning_radius",
           "n_support", "support_spacing", "detour_rounds")
_WHOLE = ("seed", "n_support", "detour_rounds")


@dataclass(frozen=True)
class PlanParams:
    """Everything that chooses how a plan is made. Defaults follow the paper where it says.

    ``safety_margin``: metres beyond the robot radius at which GPMP2's hinge starts pushing
    (``epsilon = robot_radius + safety_margin``); ``None`` picks it from the resolution,
    and for the geodesic ``rrt-gpmp2`` with ``smooth`` a candidate at half of it follows
    where it squeezes the route (``select.squeezed``; a margin given is kept as given).
    ``turning_radius``: the smallest turning radius (m) GPMP2's curvature factors aim for,
    beyond the paper (the geodesic pipeline, the smoothing pass and the refine; never
    the paper's straight-line run itself); ``0`` turns them off, ``None`` picks it from the
    robot radius.
    ``time_limit_s``: the plan's wall-clock budget. No GPMP2 iteration, RRT run or optional
    stage (a refine step, the smoothing pass, a further candidate) starts after it;
    the World and the fast march of the initialisation always finish.
    ``detour_rounds``: beyond the paper, for the geodesic ``rrt-gpmp2``: how many candidate
    routes at most keep away from the places where the path so far turns most sharply
    (``select.turns_to_avoid``; only for paths with 1 to ``TUNING.detour_max_sharp`` sharp
    turns; ``0``: never).
    ``final_pass``: beyond the paper, for the geodesic ``rrt-gpmp2`` with ``smooth``: a last
    candidate, one more smoothing pass from the best path where it still turns sharply.
    ``mode``: ``paper`` is the paper's exact method whatever the other knobs say
    (``resolved``).
    ``start_heading``: the robot's heading at the start (rad, counter-clockwise from +x), for
    a robot already under way (a re-plan while sailing): GPMP2's start state moves that way
    (``GPMP2Settings.start_heading``); RRT and the routes do not use it. ``None``: free.
    """

    planner: str = knob("rrt-gpmp2", choices=PLANNERS, help=planners_help(),
                        why="the paper's method; rrt and gpmp2 alone are its baselines, "
                        "rrtconnect and rrtstar more (planner.core.planners)")
    mode: str = knob(
        "default", choices=MODES, help="paper: the paper's exact method (straight-line start, "
        "one plain GPMP2 run, RRT for every colliding part, no smoothing, no curvature factors, "
        "no further candidates), whatever init and smooth say; default: as the knobs say",
        why="what is beyond the paper is on by default: shorter, smoother paths")
    init: str = knob(DEFAULT_INIT, choices=INITS, help="GPMP2 initial trajectory: geodesic "
                     "(grid shortest path) or the paper's straight line",
                     why="beyond the paper: GPMP2 starts in the right corridor, not through walls")
    robot_radius: float = knob(2.5, "m", lo=0, hi=MAX_RADIUS, help="robot radius",
                               why="the paper's mazes' radius (paper-1, paper-2)")
    seed: int = knob(0, lo=0, hi=SEED_MAX, help="RRT random seed",
                     why="a fixed seed: the same problem gives the same path")
    time_limit_s: float = knob(
        10.0, "s", gt=0, hi=MAX_TIME_LIMIT, help="wall-clock budget of the plan: no GPMP2 "
        "iteration, RRT run or optional stage starts after it",
        why="a bound on the wait, not a target: a plan ends at its first path without a "
        "sharp turn; a server caps it lower (max_time_limit_s)")
    rrt: RRTSettings = knob(factory=RRTSettings, help="OMPL's planner settings")
    gpmp2: GPMP2Settings = knob(factory=GPMP2Settings, help="gpmp2's TrajOptimizerSetting")
    safety_margin: float | None = knob(
        None, "m", lo=0, hi=MAX_RADIUS, help="metres beyond the robot radius where GPMP2's hinge "
        f"starts (null: {TUNING.margin_scale:g} x max(radius / 2, min(resolution, 1.25 radius)), "
        "and for the geodesic rrt-gpmp2 a candidate at half of it where that margin squeezes "
        "the route)", why="a full cell kept a robot of 0.4 cells 6 % longer than the optimum "
        "round the corners of an 8-wide maze (planner.pipeline.safety_margin)")
    turning_radius: float | None = knob(
        None, "m", lo=0, hi=10_000, help="smallest turning radius GPMP2's curvature factors aim "
        f"for, beyond the paper (0: off; null: min(6 x radius, {TUNING.turning_radius_max:g} m)); "
        "used by the geodesic run, the smoothing pass and the refine, never by the paper's "
        "straight run itself", why="a USV-like robot turns on a few of its own widths, and a "
        "small robot in a small maze is not held to a large one")
    n_support: int = knob(51, lo=2, hi=MAX_SUPPORTS, help="GPMP2 support states (straight init)",
                          why="an interval per 2 % of the straight line; MAX_SUPPORTS caps work")
    support_spacing: float | None = knob(
        None, "m", lo=POSITIVE_MIN, hi=10_000,
        help="metres between support states along the geodesic (null: automatic)",
        why="automatic: 2.5 x the room round the path, 1 to 20 cells: dense in doors, sparse "
        "in open corridors (planner.route.initial.place_supports)")
    smooth: bool = knob(True, help="final GPMP2 smoothing pass over the spliced path (rrt-gpmp2)",
                        why="beyond the paper: the spliced RRT parts are jagged")
    detour_rounds: int = knob(
        5, lo=0, hi=10, help="beyond the paper (geodesic rrt-gpmp2, paths with "
        f"1-{TUNING.detour_max_sharp} sharp turns): at most this many times, plan again on a "
        "route that keeps away from the severe sharp turns found so far (the milder ones when "
        "none is left); a round replaces the best so far if it has no sharp turn, or only "
        "milder, gentler ones, and is at most "
        f"{(TUNING.length_slack - 1) * 100:g} % longer than the first path and "
        f"{(TUNING.route_slack - 1) * 100:g} % longer than its route (0: off)",
        why="each round is one more candidate, solved in full: the time it costs is bounded")
    final_pass: bool = knob(
        True, help="beyond the paper (geodesic rrt-gpmp2 with smooth): one more smoothing pass "
        "from the kept path where it still turns sharply, kept if better on one of length, "
        "sharpest turn and number of sharp turns and worse on none",
        why="supports at a finer spacing turn and thread gaps more closely "
        "(Tuning.final_pass_spacing)")
    trace: bool = knob(True, help="record the algorithm trace (the scene plays it back)")
    start_heading: float | None = knob(
        None, "rad", help="the robot's heading at the start, counter-clockwise from +x, for a "
        "robot already under way; None: free", why="a re-plan while sailing starts moving")

    @property
    def follows_route(self) -> bool:
        """GPMP2 starts on a route through the maze (the geodesic initialisation) and what
        is built on it applies: the corridor hinge, the repairs from the route, the
        candidate variations. False for the paper's straight line."""
        return self.init != "straight"

    def resolved(self) -> PlanParams:
        """The params a ``mode`` stands for (its ``PRESETS``), the planner by its own name
        (``planners.canonical``: ``rrt`` with ``rrt.algorithm`` ``rrtconnect`` is
        ``rrtconnect``) and an OMPL baseline's ``rrt.algorithm`` its own."""
        preset = PRESETS.get(self.mode)  # an unknown mode is validate's to name
        params = replace(self, **preset) if preset else self
        name = canonical(params.planner, params.rrt.algorithm)
        algorithm = SPECS[name].algorithm if name in SPECS else None
        if name == params.planner and algorithm in (None, params.rrt.algorithm):
            return params
        return replace(params, planner=name,
                       rrt=replace(params.rrt, algorithm=algorithm or params.rrt.algorithm))

    def validate(self) -> None:
        if self.mode not in MODES:
            raise PlanError("mode", f"unknown mode {self.mode!r}; one of {MODES}")
        if self.planner not in PLANNERS:
            raise PlanError("planner", f"unknown planner {self.planner!r}; one of {PLANNERS}")
        fixed = SPECS[self.planner].algorithm
        if fixed not in (None, "rrt") and self.rrt.algorithm not in ("rrt", fixed):
            raise PlanError("rrt.algorithm", f"planner {self.planner} runs OMPL's {fixed}, not "
                            f"{self.rrt.algorithm} (planner {self.rrt.algorithm} does)")
        if self.init not in INITS:
            raise PlanError("init", f"unknown initialisation {self.init!r}; one of {INITS}")
        # the ranges a caller may choose: the knobs', which the API's schemas, the CLI and
        # the scene's form offer too
        for name in _RANGED:
            value = getattr(self, name)
            if value is None and knob_of(PlanParams, name).default is None:
                continue
            whole = name in _WHOLE
            if isinstance(value, bool) or not isinstance(
                    value, numbers.Integral if whole else numbers.Real):  # fmt: skip
                raise PlanError(name, "must be a whole number" if whole
                                else "must be a finite number")
            if not whole and not math.isfinite(value):
                raise PlanError(name, "must be a finite number")
            problem = knob_of(PlanParams, name).problem(value)
            if problem:
                raise PlanError(name, problem)
        if not isinstance(self.final_pass, bool):
            raise PlanError("final_pass", "must be true or false")
        if self.start_heading is not None and not (
            isinstance(self.start_heading, (int, float)) and math.isfinite(self.start_heading)
        ):
            raise PlanError("start_heading", "must be a finite angle in radians")
        if self.rrt.algorithm not in RRT_ALGORITHMS:
            raise PlanError("rrt.algorithm", f"unknown algorithm {self.rrt.algorithm!r}")
        for section, settings in (("rrt", self.rrt), ("gpmp2", self.gpmp2)):
            for name, k in knobs(type(settings)).items():
                problem = k.problem(getattr(settings, name))
                if problem:
                    raise PlanError(section, f"{name} {problem}")
        try:
            self.rrt.validate()
        except ValueError as exc:
            raise PlanError("rrt", str(exc)) from None
        try:
            self.gpmp2.validate()
        except ValueError as exc:
            raise PlanError("gpmp2", str(exc)) from None

    def with_(self, **changes) -> PlanParams:
        return replace(self, **changes)


def problem_radius(given: float | None, maze_radius: float | None) -> float:
    """A problem's robot radius: the one ``given``, else its maze's, else ``PlanParams``'
    default (the CLI, the API and the scene all fall back so)."""
    if given is not None:
        return float(given)
    if maze_radius is not None:
        return float(maze_radius)
    return float(knob_of(PlanParams, "robot_radius").default)
