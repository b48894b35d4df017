"""Trace events: plain records a viewer can replay in order.

Arrays are ``(N, 2)`` world points in metres. ``to_dict`` gives JSON-ready data; the API and
the scene consume the same events.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field, fields

import numpy as np


def _plain(value):
    if isinstance(value, np.ndarray):
        return np.round(value, 4).tolist()
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    if isinstance(value, tuple):
        return [_plain(v) for v in value]
    return value


@dataclass(frozen=True)
class Event:
    kind = "event"

    def to_dict(self) -> dict:
        out = {"kind": self.kind}
        for f in fields(self):
            out[f.name] = _plain(getattr(self, f.name))
        return out


@dataclass(frozen=True)
class InitialPath(Event):
    """The trajectory GPMP2 starts from (``method``: straight / geodesic / spliced / kept,
    the last for the final pass)."""

    kind = "initial_path"
    stage: str
    method: str
    points: np.ndarray


@dataclass(frozen=True)
class GPMP2Iterate(Event):
    """One accepted Levenberg-Marquardt iterate (iteration 0 is the initial trajectory)."""

    kind = "gpmp2_iterate"
    stage: str  # "global" or "smoothing"
    iteration: int
    cost: float
    points: np.ndarray  # support-state positions


@dataclass(frozen=True)
class GPMP2Path(Event):
    """The optimised trajectory, GP-interpolated densely, and whether it is collision-free."""

    kind = "gpmp2_path"
    stage: str
    points: np.ndarray
    collision_free: bool


@dataclass(frozen=True)
class CollisionPartFound(Event):
    """A colliding part: ``start``/``goal`` are the free waypoints around it (RRT's ends)."""

    kind = "collision_part"
    index: int
    start: tuple[float, float]
    goal: tuple[float, float]
    points: np.ndarray  # the waypoints cut out, start and goal included


@dataclass(frozen=True)
class RRTTree(Event):
    """An OMPL tree in insertion order: ``vertices[k]`` joined ``vertices[parents[k]]``."""

    kind = "rrt_tree"
    part: int  # collision part index, -1 for global planning
    attempt: int
    bounds: tuple[float, float, float, float]
    vertices: np.ndarray
    parents: np.ndarray
    solved: bool


@dataclass(frozen=True)
class RRTPath(Event):
    kind = "rrt_path"
    part: int
    points: np.ndarray


@dataclass(frozen=True)
class SimplifiedPath(Event):
    """OMPL's path simplifier over the global RRT path before it (the ``rrt_path`` event:
    the raw path, which a viewer keeps faint under this one)."""

    kind = "simplified_path"
    points: np.ndarray


@dataclass(frozen=True)
class RepairPath(Event):
    """A colliding part repaired without RRT: the verified initial path put back in."""

    kind = "repair_path"
    part: int
    method: str  # "initial"
    points: np.ndarray


@dataclass(frozen=True)
class SplicedPath(Event):
    """GPMP2 waypoints with each colliding part replaced by its RRT path (paper's result)."""

    kind = "spliced_path"
    points: np.ndarray
    collision_free: bool


@dataclass(frozen=True)
class SmoothedPath(Event):
    """The final GPMP2 pass over the spliced path; kept only if ``accepted``."""

    kind = "smoothed_path"
    points: np.ndarray
    accepted: bool


@dataclass(frozen=True)
class FinalPath(Event):
    kind = "final_path"
    points: np.ndarray


@dataclass(frozen=True)
class SharpTurns(Event):
    """Where the final path turns more sharply than ``limit_deg_per_m``: each place's
    sharpest point, its turn (deg/m) and its clearance from the walls (m). Often empty."""

    kind = "sharp_turns"
    limit_deg_per_m: float
    points: np.ndarray
    deg_per_m: np.ndarray
    clearance_m: np.ndarray


@dataclass(frozen=True)
class Detour(Event):
    """A detour round begins: the whole plan again, its route kept ``radius`` (m) away from
    ``points``, where earlier rounds turned too sharply. Earlier layers are done with."""

    kind = "detour"
    round: int
    points: np.ndarray
    radius: float


@dataclass(frozen=True)
class FinalPass(Event):
    """The final pass begins: one more smoothing pass from the kept path ``points``, which
    still turns sharply in ``sharp_turns`` places. Earlier layers are done with."""

    kind = "final_pass"
    points: np.ndarray
    sharp_turns: int


@dataclass(frozen=True)
class CandidateSpan(Event):
    """A candidate route begins (the plan's ``index``-th): the events up to its
    ``candidate_verdict`` are its span. ``route``: geodesic, margin, detour or final pass."""

    kind = "candidate"
    index: int
    route: str
    label: str


@dataclass(frozen=True)
class CandidateVerdict(Event):
    """A candidate's span ends: whether its path replaced the best so far, and why."""

    kind = "candidate_verdict"
    index: int
    kept: bool
    message: str
    time_ms: float


@dataclass(frozen=True)
class RefineStep(Event):
    """One step of a GPMP2 run's refine (``planner.optimise.refine``), inside its stage: what
    changed (``action``: ``obstacles`` or ``curvature``), what came of it, and whether it was
    kept.
    The step's LM iterates are the ``gpmp2_iterate`` events just before it."""

    kind = "refine_step"
    stage: str
    step: int
    action: str
    message: str
    kept: bool


@dataclass(frozen=True)
class Note(Event):
    """Something the planner decided that a user should see (a fallback, a widening)."""

    kind = "note"
    message: str


CLOSING = ("final_path", "sharp_turns")  # the kinds that close a plan's trace


@dataclass
class Trace:
    """Ordered events of one planning run; ``enabled=False`` records nothing."""

    enabled: bool = True
    events: list[Event] = field(default_factory=list)

    def add(self, event: Event) -> None:
        if self.enabled:
            self.events.append(event)

    def of_kind(self, kind: str) -> list[Event]:
        return [e for e in self.events if e.kind == kind]

    def spans(self) -> list[tuple[CandidateSpan, list[Event], CandidateVerdict | None]]:
        """Each candidate's span: its opening event, the events inside, its verdict."""
        out: list = []
        for e in self.events:
            if e.kind == "candidate":
                out.append((e, [], None))
            elif e.kind == "candidate_verdict" and out:
                out[-1] = (out[-1][0], out[-1][1], e)
            elif out and out[-1][2] is None:
                out[-1][1].append(e)
        return out

    def round_events(self, k: int) -> list[Event]:
        """The events of detour round ``k`` (0: the first plan, before any ``detour``
        event), without the ``closing`` ones or the final pass's."""
        out, current = [], 0
        for e in self.events:
            if e.kind == "detour":
                current = e.round  # type: ignore[attr-defined]
            elif e.kind == "final_pass":
                current = -1
            if current == k and e.kind not in CLOSING:
                out.append(e)
        return out

    def closing(self) -> list[Event]:
        """The events that close a successful plan: its final path and sharp turns."""
        return [e for e in self.events if e.kind in CLOSING]

    def body(self) -> list[Event]:
        """Every event but the ``closing`` ones, in order."""
        return [e for e in self.events if e.kind not in CLOSING]

    @classmethod
    def joined(cls, enabled: bool, *parts: Iterable[Event]) -> Trace:
        """A new trace of the events of ``parts``, one after another (a later stage's
        events spliced between a plan's body and its closing events)."""
        out = cls(enabled=enabled)
        for part in parts:
            for e in part:
                out.add(e)
        return out

    def to_dict(self) -> dict:
        return {"events": [e.to_dict() for e in self.events]}
