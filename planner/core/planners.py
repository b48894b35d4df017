"""The planners by name: one table of what each is called and what it does, read by the
engine's registry (``planner.pipeline.PLANNERS``), the API's schema, the CLI's help, the
scene's selectors and the docs.

Three of them are OMPL planners over the whole map (``algorithm``: the OMPL planner, fixed):
``rrt`` is the paper's baseline, its path as RRT found it; ``rrtconnect`` applies OMPL's
path simplifier (``simplify``), its raw path reported beside it; ``rrtstar`` refines until
the time limit. The old spelling ``planner="rrt"`` with ``rrt.algorithm`` ``rrtconnect`` or
``rrtstar`` names those (:func:`canonical`).
"""

from __future__ import annotations

from dataclasses import dataclass

RRT_ALGORITHMS = ("rrt", "rrtconnect", "rrtstar")  # OMPL planners (planner.repair.rrt)


@dataclass(frozen=True)
class PlannerSpec:
    """One planner: its ``name`` (``PlanParams.planner``), ``title`` (what a user reads),
    ``short`` (a chart's axis label), ``description`` (one line of what it does), ``note``
    (what a user should know on picking it; empty if nothing), and for an OMPL baseline its
    ``algorithm`` and whether OMPL's simplifier runs after it (``simplify``)."""

    name: str
    title: str
    short: str
    description: str
    note: str = ""
    algorithm: str | None = None
    simplify: bool = False

    @property
    def text(self) -> str:
        """The description, and the note in brackets."""
        return self.description + (f" ({self.note})" if self.note else "")


RRTSTAR_NOTE = "RRT* refines its path until the time limit, so every plan takes all of it"

SPECS: dict[str, PlannerSpec] = {s.name: s for s in (
    PlannerSpec("rrt-gpmp2", "RRT-GPMP2", "RRT-GPMP2",
                "GPMP2 global plan, RRT re-plans the colliding parts, then a smoothing pass"),
    PlannerSpec("gpmp2", "GPMP2 alone", "GPMP2",
                "GPMP2 alone, a failure where the optimised path collides"),
    PlannerSpec("rrt", "RRT global", "RRT",
                "OMPL's RRT over the whole map, its path as found (the paper's baseline)",
                algorithm="rrt"),
    PlannerSpec("rrtconnect", "RRTConnect global (simplified)", "RRTConnect",
                "OMPL's RRTConnect over the whole map, then OMPL's path simplifier (the raw "
                "path's length and sharp turns in raw_length_m, raw_sharp_turns)",
                algorithm="rrtconnect", simplify=True),
    PlannerSpec("rrtstar", "RRT* global", "RRT*", "OMPL's RRT* over the whole map",
                note=RRTSTAR_NOTE, algorithm="rrtstar"),
)}

PLANNERS = tuple(SPECS)  # planner.pipeline.PLANNERS by these names, in the scene's order

TITLES = {name: s.title for name, s in SPECS.items()}


def canonical(planner: str, algorithm: str) -> str:
    """The planner that ``planner`` with ``rrt.algorithm`` ``algorithm`` names: ``rrt`` with
    ``rrtconnect`` or ``rrtstar`` is the old spelling of that baseline; for ``rrt-gpmp2``
    the algorithm is its repair stage's OMPL planner, not another planner."""
    if planner == "rrt" and algorithm != "rrt" and algorithm in SPECS:
        return algorithm
    return planner


def planners_help() -> str:
    """Every planner's ``name: description``, for the CLI's ``--planner`` and the API."""
    return "; ".join(f"{s.name}: {s.text}" for s in SPECS.values())
