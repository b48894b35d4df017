"""The planner's tunables, in one place (``TUNING``)."""

from __future__ import annotations

from dataclasses import dataclass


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

    # --- the route (planner.init)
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
    # --- the refine's continuation schedule (planner.refine)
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
