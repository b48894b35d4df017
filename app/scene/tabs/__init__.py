"""The GUI panel of one session: the status line, the maze line, the paint mode (shown over
every tab: a click on the maze paints or erases on all of them), the step line and the
progress bar over the Plan / Watch / Draw / Compare / Sail tabs (one module each, built
against ``app.scene.actions``) and the legend (its entries hide and show their layers).

Widgets push their values to the session as they change; the session tells the panel what
to show through :class:`Panel`'s ``set_*`` / ``show_*`` / ``maze_*`` methods, which do
nothing once the panel is closed (its tab is gone).
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Mapping, Sequence
from typing import Any, TypeVar

import viser

from planner.core.result import PlanResult

from .. import compare
from ..actions import Actions, MazeInfo
from ..chart_ctl import ChartShown
from ..charts import ChartSource
from ..layers import Entry
from .chart import ChartTab, notice_html
from .compare import CompareTab
from .draw import DrawTab, mode_html
from .legend import LegendTab
from .plan import PlanTab
from .sail import SailTab
from .watch import WatchTab

STATUS_COLOURS = {"ok": "#1b7f3b", "error": "#c62828", "info": "#37474f", "busy": "#1565c0",
                  "stale": "#8a4b00", "partial": "#8a4b00"}

F = TypeVar("F", bound=Callable[..., Any])


def _live(method: F) -> F:
    """Skip panel updates once the panel closed (its tab is gone)."""

    @functools.wraps(method)
    def wrapper(self: Panel, *args: Any, **kwargs: Any) -> Any:
        if not self.closed:
            return method(self, *args, **kwargs)
        return None

    return wrapper  # type: ignore[return-value]


def status_html(text: str, kind: str, seq: int = 0) -> str:
    """The status line; ``data-seq`` counts updates so a watcher can tell a new one."""
    colour = STATUS_COLOURS.get(kind, STATUS_COLOURS["info"])
    safe = text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
    banner = ("background:#fff3d6;border-left:4px solid #e0a000;border-radius:3px;"
              if kind == "stale" else "")  # a stale result: a banner, not just a line
    return (f'<div id="plan-status" data-kind="{kind}" data-seq="{seq}" style="color:{colour};'
            f'font-size:13px;font-weight:600;padding:2px 4px;{banner}">{safe}</div>')  # fmt: skip


# an image that cannot load: its handler tells the page around the scene (static/index.html)
# that the scene is drawn, so the page lifts its loading cover
READY_HTML = ('<img src="data:," alt="" style="display:none" '
              'onerror="window.parent.postMessage(\'rrt-gpmp2-scene-ready\', \'*\')">')


def maze_line(info: MazeInfo) -> str:
    edited = " (edited)" if info.edited else ""
    restored = f" · restored: {info.restored}" if info.restored else ""
    return (f"**{info.name}**{edited} · {info.width} x {info.height} cells · "
            f"{info.resolution:g} m/cell · walls: {info.walls} cells{restored}")


class Panel:
    """Builds the GUI in ``gui`` (a client's ``GuiApi``): ``names`` are the mazes the
    pickers offer, ``charts`` the charts the Chart tab offers, ``atomic`` the client's
    ``atomic()``."""

    def __init__(self, gui: viser.GuiApi, actions: Actions, *, names: Sequence[str],
                 atomic: Callable[[], object], charts: Sequence[ChartSource] = ()) -> None:
        self.gui = gui
        self.closed = False
        gui.configure_theme(control_width="large", show_share_button=False,
                            brand_color=(140, 40, 200))  # fmt: skip
        gui.set_panel_label("RRT-GPMP2")
        names = list(names) or ["paper-1"]
        self._seq = 0
        self._stale_why = ""
        self.status = gui.add_html(status_html("loading the maze...", "busy"))
        self.maze_info = gui.add_markdown("")
        self.paint_mode = gui.add_html(mode_html(True))  # painting works on every tab
        self.chart_notice = gui.add_html("", visible=False)  # NOT FOR NAVIGATION, on a chart
        self.step_label = gui.add_markdown("")
        self.progress = gui.add_progress_bar(100.0, animated=True, visible=False)
        tabs = gui.add_tab_group()
        with tabs.add_tab("Plan", icon=viser.Icon.ROUTE):
            self.plan = PlanTab(gui, actions, names)
        with tabs.add_tab("Watch", icon=viser.Icon.EYE):
            self.watch = WatchTab(gui, actions)
        with tabs.add_tab("Chart", icon=viser.Icon.MAP):
            self.chart = ChartTab(gui, actions, charts)
        with tabs.add_tab("Draw", icon=viser.Icon.PENCIL):
            self.draw = DrawTab(gui, actions, names)
        with tabs.add_tab("Compare", icon=viser.Icon.CHART_BAR):
            self.compare = CompareTab(gui, actions, atomic)
        with tabs.add_tab("Sail", icon=viser.Icon.SAILBOAT):
            self.sail = SailTab(gui, actions)
        with gui.add_folder("Legend", expand_by_default=True):
            self.legend = LegendTab(gui, actions)
        self.draw.add_commands(gui)

    def close(self) -> None:
        """The tab went away: no more updates."""
        self.closed = True

    # ---------------------------------------------------------------- status
    @_live
    def set_status(self, text: str, kind: str = "info") -> None:
        self._seq += 1
        self.status.content = status_html(text, kind, self._seq)

    @_live
    def set_busy(self, text: str, *, stale: bool = False) -> None:
        if stale:  # the banner stays: the path shown is still the old one
            self.set_stale(self._stale_why, pending=True)
        else:
            self.set_status(text, "busy")
        self.progress.visible = True
        self.plan.busy(True)
        self.compare.busy(True)

    @_live
    def set_idle(self) -> None:
        if not self.progress.visible and self.plan.idle:
            return  # idle already: no messages for nothing
        self.progress.visible = False
        self.progress.value, self.progress.animated = 100.0, True
        self.plan.busy(False)
        self.compare.busy(False)

    @_live
    def set_progress(self, done: int, total: int, text: str, *, stale: bool = False) -> None:
        self.progress.value = 100.0 * done / max(total, 1)
        self.progress.animated = False
        self.set_busy(text, stale=stale)

    @_live
    def set_stale(self, why: str, *, pending: bool) -> None:
        """The banner over a stale result: what changed, and whether a new plan is coming."""
        self._stale_why = why
        then = "re-planning..." if pending else "press Plan"
        self.set_status(f"STALE: the path shown is from before this change ({why}); {then}",
                        "stale")  # fmt: skip
        if self.step_label.content and not self.step_label.content.startswith("~~"):
            self.step_label.content = f"~~{self.step_label.content}~~ (stale)"
        self.plan.mark_stale()

    # ---------------------------------------------------------------- the maze
    @_live
    def maze_loaded(self, info: MazeInfo, *, names: Sequence[str], robot_radius: float,
                    brush: int, can_undo: bool = False, can_redo: bool = False,
                    formats: Sequence[str] | None = None) -> None:
        """A maze was loaded (or saved under a new name): its radius, brush, pickers, undo
        history and the export formats it can be written in; the results of the maze
        before go."""
        self.plan.maze_loaded(names, info.name, info.resolution, robot_radius, formats)
        self.draw.maze_loaded(names, info.name, brush)
        self.history_changed(can_undo, can_redo)
        self.maze_edited(info)
        self.plan.clear_result()
        self.hide_compare()
        self.sail.set_text("")

    @_live
    def show_radius(self, robot_radius: float) -> None:
        """The robot radius the session plans for (one the session refused put back)."""
        self.plan.show_radius(robot_radius)

    @_live
    def maze_edited(self, info: MazeInfo) -> None:
        self.maze_info.content = maze_line(info)
        self.paint_mode.content = mode_html(info.wall_mode)
        self.draw.maze_edited(info)

    # ---------------------------------------------------------------- a chart
    @_live
    def chart_opened(self, shown: ChartShown) -> None:
        """A chart is the world: the header says NOT FOR NAVIGATION (and that a click reads,
        not paints), the Chart tab shows its window, legend and provenance."""
        self.chart_notice.content = notice_html(shown.name)
        self.chart_notice.visible = True
        self.paint_mode.visible = False
        self.chart.opened(shown)

    @_live
    def chart_closed(self) -> None:
        self.chart_notice.visible = False
        self.paint_mode.visible = True
        self.chart.closed()

    @_live
    def show_readout(self, text: str) -> None:
        self.chart.show_readout(text)

    @_live
    def show_legend(self, entries: Sequence[Entry]) -> None:
        self.legend.show(entries)

    @_live
    def scene_ready(self) -> None:
        """The maze is drawn: the page around the scene stops saying it is loading."""
        self.gui.add_html(READY_HTML)

    @_live
    def history_changed(self, can_undo: bool, can_redo: bool) -> None:
        self.draw.history_changed(can_undo, can_redo)

    # ---------------------------------------------------------------- results
    @_live
    def show_step(self, k: int, n: int, label: str, *, playing: bool) -> None:
        """Step ``k`` (0-based) of ``n``; the slider and the label count from 1."""
        self.watch.show_step(k, n, playing)
        self.step_label.content = f"step {k + 1} / {n}: {label}"

    @_live
    def show_result(self, result: PlanResult, radius: str = "") -> None:
        self.plan.show_result(result, radius)

    @_live
    def hide_compare(self) -> None:
        self.compare.hide()

    @_live
    def show_compare(self, summaries: Mapping[str, compare.PlannerSummary]) -> None:
        self.step_label.content = ""  # the trace player was cleared for the compared paths
        self.compare.show(summaries)

    @_live
    def set_sail_text(self, text: str) -> None:
        self.sail.set_text(text)
