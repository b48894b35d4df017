"""The Compare tab: planners and seeds to run (RRT* ticked: a note that it spends the whole
time limit), the strip charts, legend, table and each planner's median run in parts."""

from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np
import viser

from planner.core.planners import SPECS

from .. import compare
from ..actions import CompareActions


class CompareTab:
    """``atomic``: the client's ``atomic()``, so a chart's fields arrive together."""

    def __init__(self, gui: viser.GuiApi, actions: CompareActions,
                 atomic: Callable[[], object]) -> None:
        self.actions = actions
        self.atomic = atomic
        gui.add_markdown("Runs each chosen planner on the same problem and Plan settings, "
                         "once per seed (from the Plan tab's seed up).")  # fmt: skip
        self.compare_pick = {
            key: gui.add_checkbox(compare.TITLES[key], key in compare.DEFAULT_CHOSEN,
                                  hint=SPECS[key].note or None)
            for key in compare.KEYS
        }
        self.rrtstar_note = gui.add_markdown(
            f"{SPECS['rrtstar'].note} (the Plan tab's *Time limit*)",
            visible="rrtstar" in compare.DEFAULT_CHOSEN)
        self.compare_seeds = gui.add_number("Seeds", compare.DEFAULT_SEEDS, min=1, max=50,
                                            step=1)  # fmt: skip
        self.compare_button = gui.add_button("Compare", icon=viser.Icon.SCALE)
        self.compare_legend = gui.add_html("", visible=False)
        self.charts = {
            name: gui.add_uplot((np.zeros(2), np.zeros(2)), ({"label": "x"}, {"label": "y"}),
                                title=title, aspect=1.45, visible=False)
            for name, title, _, _ in compare.METRICS
        }
        self.table = gui.add_html("")
        self.breakdown = gui.add_markdown("")
        self._bind()

    def _bind(self) -> None:
        a = self.actions
        for box in self.compare_pick.values():
            box.on_update(lambda _: a.choose_planners(self.chosen()))

        @self.compare_pick["rrtstar"].on_update
        def _(_: viser.GuiEvent) -> None:
            self.rrtstar_note.visible = bool(self.compare_pick["rrtstar"].value)
        self.compare_seeds.on_update(lambda _: a.choose_seeds(int(self.compare_seeds.value)))
        self.compare_button.on_click(lambda _: a.press_compare())

    def chosen(self) -> tuple[str, ...]:
        """The ticked planners, in the tab's order."""
        return tuple(key for key, box in self.compare_pick.items() if box.value)

    # ---------------------------------------------------------------- session -> tab
    def busy(self, on: bool) -> None:
        self.compare_button.disabled = on

    def hide(self) -> None:
        for chart in self.charts.values():
            chart.visible = False
        self.compare_legend.visible = False
        self.table.content = ""
        self.breakdown.content = ""

    def show(self, summaries: Mapping[str, compare.PlannerSummary]) -> None:
        """The charts (median ringed, runs as dots), the legend and the table."""
        self.compare_legend.content = compare.legend_html(list(summaries))
        self.compare_legend.visible = True
        self.table.content = compare.table_html(summaries)
        self.breakdown.content = compare.breakdown_markdown(summaries)
        # the charts show last: callers (and the tests) take visible charts to mean that
        # the whole comparison is on screen
        for name, handle in self.charts.items():
            chart = compare.strip_chart(summaries, name)
            with self.atomic():  # type: ignore[attr-defined]
                handle.data = chart.data
                handle.series = chart.series
                handle.scales = chart.scales
                handle.axes = chart.axes
                handle.legend = {"show": False}
                handle.title = chart.title
                handle.visible = True
