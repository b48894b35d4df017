"""RRT planning on OMPL, with the tree handed out as data in insertion order.

OMPL supplies the state space, the planner and the termination condition; this module
supplies the validity model (``ClearanceChecker``: the same exact clearance the final
verification uses) and records every accepted motion, in order, so a viewer can replay the
tree growing. OMPL's ``PlannerData`` does not keep insertion order, so it is not used.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from planner.core.params import RRT_ALGORITHMS, RRTSettings
from planner.world.collision import ClearanceChecker

ALGORITHMS = {"rrt": og.RRT, "rrtconnect": og.RRTConnect, "rrtstar": og.RRTstar}
assert tuple(ALGORITHMS) == RRT_ALGORITHMS  # the names the params accept


OMPL_STATUS_WORDS = {
    "Approximate solution": "OMPL got only part of the way, no path reaches the goal",
    "Timeout": "OMPL ran out of time",
}


def no_path_reason(algorithm: str, budget_s: float, status: str) -> str:
    """Why an RRT run failed, in words that cannot read as a success: OMPL's "Approximate
    solution" means a path that stops short of the goal; ``budget_s`` is this run's share
    of the plan's time limit."""
    words = OMPL_STATUS_WORDS.get(status, f"OMPL: {status}")
    return (f"{algorithm} reached no path to the goal in its {budget_s:.2f} s budget "
            f"({words})")




@dataclass(frozen=True)
class RRTResult:
    """The solution ``path (K, 2)`` (empty if unsolved) and the tree in insertion order.

    ``vertices[k]`` was added with parent ``vertices[parents[k]]`` (``-1`` for roots); for
    RRTConnect the two trees share the arrays and each has a root. ``raw_path (R, 2)``: the
    path as the planner found it, before OMPL's simplifier (``path`` itself without it).
    """

    solved: bool
    path: np.ndarray
    vertices: np.ndarray
    parents: np.ndarray
    time_ms: float
    bounds: tuple[float, float, float, float]
    reason: str | None = None
    motion_checks: int = field(default=0)
    raw_path: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))


class _RecordingMotionValidator(ob.MotionValidator):
    """Checks motions with the clearance checker and logs the accepted ones in order."""

    def __init__(self, si: ob.SpaceInformation, checker: ClearanceChecker) -> None:
        super().__init__(si)
        self.checker = checker
        self.accepted: list[tuple[float, float, float, float]] = []
        self.checks = 0

    def checkMotion(self, s1, s2, *args) -> bool:  # noqa: N802 (OMPL's name)
        self.checks += 1
        a = (s1[0], s1[1])
        b = (s2[0], s2[1])
        ok = self.checker.segment_free(a, b)
        if ok:
            self.accepted.append((a[0], a[1], b[0], b[1]))
        return bool(ok)


def _seed_ompl(seed: int) -> None:
    """Seed OMPL's generator (it warns when reseeded in one process; the reseed still holds)."""
    ou.setLogLevel(ou.LOG_NONE)
    ou.RNG.setSeed(int(seed) % (2**31 - 1) + 1)
    ou.setLogLevel(ou.LOG_WARN)  # OMPL's per-solve "Info" lines are noise for a library


def _tree_from_motions(
    motions: list[tuple[float, float, float, float]], roots: list[tuple[float, float]]
) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and parent indices from accepted motions, first appearance wins."""
    index: dict[tuple[float, float], int] = {}
    vertices: list[tuple[float, float]] = []
    parents: list[int] = []
    for r in roots:
        if r not in index:
            index[r] = len(vertices)
            vertices.append(r)
            parents.append(-1)
    for ax, ay, bx, by in motions:
        a, b = (ax, ay), (bx, by)
        if b in index or a not in index:
            continue  # a check between existing vertices (connect/rewire), not an insertion
        index[b] = len(vertices)
        vertices.append(b)
        parents.append(index[a])
    return np.asarray(vertices, dtype=float).reshape(-1, 2), np.asarray(parents, dtype=int)


def plan_rrt(
    checker: ClearanceChecker,
    start: np.ndarray,
    goal: np.ndarray,
    settings: RRTSettings = RRTSettings(),
    *,
    bounds: tuple[float, float, float, float] | None = None,
) -> RRTResult:
    """Plan start -> goal with OMPL inside ``bounds`` ``(xmin, ymin, xmax, ymax)`` (metres).

    Bounds default to the whole map. Stops at ``settings.time_limit`` seconds.
    """
    settings.validate()
    width, height = checker.maze.extent
    if bounds is None:
        bounds = (0.0, 0.0, width, height)
    xmin, ymin = max(bounds[0], 0.0), max(bounds[1], 0.0)
    xmax, ymax = min(bounds[2], width), min(bounds[3], height)
    box = (xmin, ymin, xmax, ymax)
    start = (float(start[0]), float(start[1]))
    goal = (float(goal[0]), float(goal[1]))
    t0 = time.perf_counter()
    _seed_ompl(settings.seed)
    space = ob.RealVectorStateSpace(2)
    ompl_bounds = ob.RealVectorBounds(2)
    ompl_bounds.setLow(0, xmin)
    ompl_bounds.setLow(1, ymin)
    ompl_bounds.setHigh(0, xmax)
    ompl_bounds.setHigh(1, ymax)
    space.setBounds(ompl_bounds)
    si = ob.SpaceInformation(space)
    si.setStateValidityChecker(lambda s: checker.point_free(s[0], s[1]))
    validator = _RecordingMotionValidator(si, checker)
    si.setMotionValidator(validator)
    si.setup()
    pdef = ob.ProblemDefinition(si)
    s_state = space.allocState()
    g_state = space.allocState()
    s_state[0], s_state[1] = start
    g_state[0], g_state[1] = goal
    pdef.setStartAndGoalStates(s_state, g_state, 1e-9)
    planner = ALGORITHMS[settings.algorithm](si)
    planner.setRange(settings.step)
    if hasattr(planner, "setGoalBias"):
        planner.setGoalBias(settings.goal_bias)
    planner.setProblemDefinition(pdef)
    planner.setup()
    status = planner.solve(ob.timedPlannerTerminationCondition(settings.time_limit))
    exact = bool(pdef.hasExactSolution())
    path = raw = np.zeros((0, 2))
    reason = None
    grown = list(validator.accepted)  # the tree: the simplifier's checks are not in it
    if exact:
        geometric = pdef.getSolutionPath()
        path = raw = _points(geometric)
        if settings.simplify:  # within the solve's time limit: a plan keeps its deadline
            left = settings.time_limit - (time.perf_counter() - t0)
            og.PathSimplifier(si).simplify(geometric, max(left, 0.0), False)
            path = _points(geometric)
    else:
        reason = no_path_reason(settings.algorithm, settings.time_limit, str(status))
    roots = [start, goal] if settings.algorithm == "rrtconnect" else [start]
    vertices, parents = _tree_from_motions(grown, roots)
    elapsed = (time.perf_counter() - t0) * 1e3
    return RRTResult(
        solved=exact,
        path=path,
        vertices=vertices,
        parents=parents,
        time_ms=elapsed,
        bounds=box,
        reason=reason,
        motion_checks=validator.checks,
        raw_path=raw,
    )


def _points(geometric: og.PathGeometric) -> np.ndarray:
    """An OMPL path's states as ``(K, 2)`` metres."""
    return np.array([[geometric.getState(i)[0], geometric.getState(i)[1]]
                     for i in range(geometric.getStateCount())]).reshape(-1, 2)
