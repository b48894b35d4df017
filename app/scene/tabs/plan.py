"""The Plan tab: Live re-planning, Plan and Cancel, the result, the maze picker, the Plan
form's settings (RRT* picked: a note that it spends the whole time limit) and the path's
download (in the formats this install and this maze can be written in). Each setting pushes
its value as it changes."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import viser

from app.timing import breakdown_text
from planner.core.params import PlanParams, RRTSettings
from planner.core.params import knob_of as _knob
from planner.core.planners import SPECS
from planner.core.resolved import safety_margin, turning_radius
from planner.core.result import PlanResult

from .. import compare
from ..actions import PlanActions
from ..download import DEFAULT_FORMAT, FORMAT_CHOICES, geographic

# the Plan tab's planners, by their titles (planner.core.planners), as on the Compare tab
PLANNER_LABELS = {compare.TITLES[k]: k for k in compare.KEYS}
INIT_LABELS = {"geodesic": "geodesic", "straight (paper)": "straight"}


class PlanTab:
    """Built inside the tab group's "Plan" tab; ``names``: the maze picker's choices."""

    def __init__(self, gui: viser.GuiApi, actions: PlanActions, names: Sequence[str]) -> None:
        self.actions = actions
        self._maze_name = ""  # the maze shown: picking it again loads nothing
        self._resolution = 1.0  # its cells (m), for the automatic safety distance
        self.live = gui.add_checkbox(
            "Live re-planning", True,
            hint="plan again by itself after every change (a drag, a stroke, a new maze)",
        )
        self.plan_button = gui.add_button("Plan", icon=viser.Icon.PLAYER_PLAY, color="violet")
        self.cancel_button = gui.add_button("Cancel", icon=viser.Icon.PLAYER_STOP,
                                            disabled=True)  # fmt: skip
        self.result = gui.add_markdown("")
        self.plan_maze = gui.add_dropdown("Maze", tuple(names), initial_value=names[0],
                                          hint="load a bundled or saved maze")  # fmt: skip
        self.planner = gui.add_dropdown("Planner", tuple(PLANNER_LABELS),
                                        initial_value="RRT-GPMP2")  # fmt: skip
        self.planner_note = gui.add_markdown("", visible=False)  # what RRT* does to the time
        self.init = gui.add_dropdown(
            "GPMP2 init", tuple(INIT_LABELS), initial_value="geodesic",
            hint="geodesic: GPMP2 starts from the shortest path around the walls (better); "
            "straight: the paper's straight line from start to goal",
        )
        step, seed, radius = _knob(RRTSettings, "step"), _knob(PlanParams, "seed"), _knob(
            PlanParams, "robot_radius")
        self.step = gui.add_number("RRT step (m)", step.default, min=0.1, max=1000.0, step=0.5,
                                   hint=step.help)
        self.seed = gui.add_number("Seed", seed.default, min=seed.lo, max=seed.hi, step=1)
        self.radius = gui.add_number(
            "Robot radius (m)", radius.default, min=radius.lo, max=100.0, step=0.1,
            hint="the robot the Plan tab plans for; Sail plans for the vessel's hull "
            "(its reach + tracking margin) when this is smaller, and keeps this value; on a "
            "chart, the vessel's (a change opens the chart's window again for it)",
        )
        self.auto_margin = gui.add_checkbox("Auto safety distance", True)
        self.margin = gui.add_number("Safety distance (m)", 1.25, min=0.0, max=100.0,
                                     step=0.05, disabled=True)  # fmt: skip
        self.auto_turn = gui.add_checkbox(
            "Auto turning radius", True,
            hint="GPMP2's curvature factors (beyond the paper) aim for turns no tighter "
            "than this; auto: min(6 x robot radius, 2.4 m); 0 turns them off",
        )
        self.turn = gui.add_number("Turning radius (m)", 2.4, min=0.0, max=1000.0,
                                   step=0.1, disabled=True)  # fmt: skip
        supports = _knob(PlanParams, "n_support")
        self.n_support = gui.add_number("Support states", supports.default, min=supports.lo,
                                        max=supports.hi, step=1, hint=supports.help)
        self.detours = gui.add_number(
            "Detour rounds", PlanParams().detour_rounds, min=0, max=10, step=1,
            hint="beyond the paper: plan again, at most this often, on a route that keeps "
            "away from the severe sharp turns found so far (geodesic RRT-GPMP2, paths with "
            "1-12 sharp turns; 0: off)",
        )
        self.final_pass = gui.add_checkbox(
            "Final pass", PlanParams().final_pass,
            hint="beyond the paper: one more smoothing pass from a path that still turns "
            "sharply, kept only if better (geodesic RRT-GPMP2)",
        )
        limit = _knob(PlanParams, "time_limit_s")
        self.time_limit = gui.add_number("Time limit (s)", limit.default, min=0.5, max=60.0,
                                         step=0.5, hint=limit.help)
        choices = FORMAT_CHOICES or ("none",)
        self.export_format = gui.add_dropdown(
            "Export as", choices,
            initial_value=DEFAULT_FORMAT if DEFAULT_FORMAT in choices else choices[0],
            hint="the formats this install writes; mcap: ROS 2 nav_msgs/Path; nav2: the "
            "world planned on as a nav2 map (a zip of its YAML and PGM); "
            + ", ".join(geographic()) + " (geographic) only for a maze with an origin "
            "(lat, lon, heading)",
        )
        self.download = gui.add_button("Download path", icon=viser.Icon.DOWNLOAD,
                                       disabled=not FORMAT_CHOICES)  # fmt: skip
        self._bind()

    # ---------------------------------------------------------------- callbacks
    def _bind(self) -> None:
        a = self.actions
        self.plan_button.on_click(lambda _: a.press_plan())
        self.cancel_button.on_click(lambda _: a.press_cancel())
        self.download.on_click(lambda _: a.download(str(self.export_format.value)))

        @self.live.on_update
        def _(event: viser.GuiEvent) -> None:
            if event.client is not None:
                a.turn_live(bool(self.live.value))

        @self.plan_maze.on_update
        def _(event: viser.GuiEvent) -> None:
            if event.client is not None and self.plan_maze.value != self._maze_name:
                a.open_maze(self.plan_maze.value)

        # each setting pushes its form field as it changes (``by_user``: in the browser, not
        # set from Python); the robot radius is the session's to set as well: see below
        fields = (
            (self.planner, lambda: {"planner": PLANNER_LABELS[self.planner.value]}),
            (self.init, lambda: {"init": INIT_LABELS[self.init.value]}),
            (self.step, lambda: {"step": float(self.step.value)}),
            (self.seed, lambda: {"seed": int(self.seed.value)}),
            (self.auto_margin, self._margin_field), (self.auto_turn, self._turn_field),
            (self.n_support, lambda: {"n_support": int(self.n_support.value)}),
            (self.detours, lambda: {"detour_rounds": int(self.detours.value)}),
            (self.final_pass, lambda: {"final_pass": bool(self.final_pass.value)}),
            (self.time_limit, lambda: {"time_limit_s": float(self.time_limit.value)}),
        )  # fmt: skip
        for handle, field in fields:
            handle.on_update(lambda event, field=field: a.change_settings(
                event.client is not None, **field()))  # fmt: skip
        # the distance and radius fields count only while their Auto box is off (with it on,
        # the tab itself shows the automatic value there: nothing to push)
        for auto, handle, field in ((self.auto_margin, self.margin, self._margin_field),
                                    (self.auto_turn, self.turn, self._turn_field)):
            handle.on_update(lambda event, auto=auto, field=field: None if auto.value
                             else a.change_settings(event.client is not None, **field()))

        @self.auto_margin.on_update
        def _(_: viser.GuiEvent) -> None:
            self.margin.disabled = self.auto_margin.value

        for handle in (self.planner, self.time_limit):
            handle.on_update(lambda _: self._planner_note())

        @self.auto_turn.on_update
        def _(_: viser.GuiEvent) -> None:
            self.turn.disabled = self.auto_turn.value

        @self.radius.on_update
        def _(event: viser.GuiEvent) -> None:
            if event.client is None:  # set by the session itself
                return
            radius = float(self.radius.value)
            self._auto_fields(radius)
            a.change_radius(radius)

    def _planner_note(self) -> None:
        """A planner with a note picked (RRT*: it spends the whole time limit): the note,
        with the time limit it will take."""
        note = SPECS[PLANNER_LABELS[self.planner.value]].note
        if note:
            self.planner_note.content = (
                f"{note}: **{float(self.time_limit.value):g} s** here (*Time limit* "
                "below)")
        self.planner_note.visible = bool(note)

    def _margin_field(self) -> dict[str, Any]:
        return {"safety_margin": None if self.auto_margin.value else float(self.margin.value)}

    def _turn_field(self) -> dict[str, Any]:
        return {"turning_radius": None if self.auto_turn.value else float(self.turn.value)}

    def _auto_fields(self, robot_radius: float) -> None:
        """The automatic safety distance and turning radius shown for ``robot_radius``."""
        params = PlanParams(robot_radius=robot_radius)
        if self.auto_margin.value:
            self.margin.value = round(safety_margin(params, self._resolution), 3)
        if self.auto_turn.value:
            self.turn.value = round(turning_radius(params), 3)

    # ---------------------------------------------------------------- session -> tab
    @property
    def idle(self) -> bool:
        return self.cancel_button.disabled

    def busy(self, on: bool) -> None:
        self.plan_button.disabled = on
        self.cancel_button.disabled = not on

    def maze_loaded(self, names: Sequence[str], name: str, resolution: float,
                    robot_radius: float, formats: Sequence[str] | None = None) -> None:
        self._maze_name, self._resolution = name, resolution
        if formats is not None:  # what this maze can be written in
            options = tuple(formats) or ("none",)
            if options != tuple(self.export_format.options):
                keep = self.export_format.value
                self.export_format.options = options
                self.export_format.value = keep if keep in options else options[0]
            self.download.disabled = not formats
        self.show_radius(robot_radius)
        if names and tuple(names) != tuple(self.plan_maze.options):
            self.plan_maze.options = tuple(names)
        if name in self.plan_maze.options:
            self.plan_maze.value = name

    def show_radius(self, robot_radius: float) -> None:
        self.radius.value = robot_radius
        self._auto_fields(robot_radius)

    def mark_stale(self) -> None:
        if self.result.content and not self.result.content.startswith("**stale**"):
            self.result.content = ("**stale**: for the problem before the change\n\n"
                                   + self.result.content)  # fmt: skip

    def clear_result(self) -> None:
        self.result.content = ""

    def show_result(self, result: PlanResult, radius: str = "") -> None:
        """The result's status, metrics and timing; ``radius``: what it was planned for."""
        m = result.metrics

        def ms(key: str) -> str:
            v = m.get(key)
            return f"{v:.0f}" if isinstance(v, (int, float)) else "-"

        lines = [f"**{result.status}**" + (f": {result.reason}" if result.reason else "")
                 + (f" · {radius}" if radius else "")]
        if result.ok:
            lines.append(
                f"length {m['path_length_m']:.1f} m · smoothness "
                f"{m['smoothness_deg_per_m']:.2f} deg/m · curvature max "
                f"{m['curvature_max_deg_per_m']:.0f} deg/m · min clearance "
                f"{m['min_clearance_m']:.2f} m"
            )
        timing = breakdown_text(m)
        lines.append(
            (timing or f"total {ms('total_ms')} ms")
            + f" · re-planned parts {m.get('replanned_parts', 0)}"
            + (" · turns polished" if m.get("turns_polished") else "")
        )
        if result.sharp_turns_text():
            lines.append(f"{result.sharp_turns_text()} (red dots)")
        if result.margin_round_text():
            lines.append(result.margin_round_text())
        if result.detour_text():
            lines.append(result.detour_text())
        if result.final_pass_text():
            lines.append(result.final_pass_text())
        self.result.content = "\n\n".join(lines)
