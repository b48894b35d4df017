"""The Chart tab (not for navigation): pick a chart and its window (bbox and resolution; the
harbour window by default, filled in when a chart is picked) and open it as the world; the
vessel's draft, under-keel clearance and air draft (a change re-opens the window and
re-plans) and its radius (the Plan tab's robot radius); the latitude and longitude of the
last click and of the markers; the chart's legend and provenance. A nav2 map has no window:
it opens as a plain maze in metres."""

from __future__ import annotations

from collections.abc import Sequence

import viser

from planner.charts_mission import chart_vessel
from planner.world.charts import NOT_FOR_NAVIGATION, ChartError
from planner.world.charts.picture import LegendEntry

from .. import style
from ..actions import ChartActions
from ..chart_ctl import ChartShown
from ..charts import ChartSource, Harbour, bbox_text, harbour

NOTICE_HTML = (f'<div id="chart-notice" style="color:#fff;background:'
               f'{style.hex_colour(style.NOT_FOR_NAVIGATION)};font-weight:700;font-size:12px;'
               f'padding:2px 6px;border-radius:3px;letter-spacing:0.04em">'
               f'{NOT_FOR_NAVIGATION}</div>')


def notice_html(name: str) -> str:
    """The panel header's line while a chart is shown (a click reads, never paints)."""
    return NOTICE_HTML.replace(f"{NOT_FOR_NAVIGATION}<",
                               f"{NOT_FOR_NAVIGATION} · chart {name} · a click on it "
                               "shows its latitude and longitude (no painting)<")


def legend_html(entries: Sequence[LegendEntry]) -> str:
    """The chart's legend: a swatch per entry, drawn as the picture draws it."""
    def swatch(e: LegendEntry) -> str:
        colour = style.hex_colour(e.colour)
        shape = {"area": f"background:{colour}",
                 "hatch": f"background:repeating-linear-gradient(135deg,{colour} 0 2px,"
                          "#d6ecfc 2px 5px)",
                 "line": f"background:{colour};height:3px",
                 "point": f"background:{colour};border-radius:50%;width:9px"}[e.kind]
        return (f'<span style="display:inline-block;width:18px;height:11px;'
                f'border:1px solid #999;{shape}"></span>')

    rows = "".join(f'<div style="display:flex;align-items:center;gap:6px">{swatch(e)}'
                   f"<span>{e.label}</span></div>" for e in entries)
    return (f'<div id="chart-legend" style="font-size:12px;line-height:1.5;padding:2px 4px">'
            f"{rows}</div>")


def default_window(entry: ChartSource) -> Harbour | None:
    """The window ``entry`` opens on (``None``: a nav2 map, or a layer that cannot be read:
    opening it says why)."""
    try:
        return harbour(entry)
    except (ChartError, OSError):
        return None


def radius_text(radius: float) -> str:
    return (f"Radius **{round(radius, 2):g} m**: the Plan tab's *Robot radius* (default the hull's "
            "reach + tracking margin); a change there opens the window again for it.")


class ChartTab:
    """Built inside the tab group's "Chart" tab; ``charts``: what ``list_charts`` gave."""

    def __init__(self, gui: viser.GuiApi, actions: ChartActions,
                 charts: Sequence[ChartSource]) -> None:
        self.actions = actions
        self.charts = {c.label: c for c in charts}
        labels = tuple(self.charts) or ("none",)
        gui.add_markdown(f"**{NOT_FOR_NAVIGATION}.** Real charts as the world (S-57 ENC "
                         "cells; GIS layers of land polygons, which have no depths): the "
                         "planner plans on a conservative raster and checks the path against "
                         "the chart's vector hazards. A nav2 map has no latitudes: it opens "
                         "as a plain maze in metres.")
        self.chart = gui.add_dropdown("Chart", labels, initial_value=labels[0])
        home = default_window(charts[0]) if charts else None
        self.bbox = gui.add_text(
            "Window", bbox_text(home.bbox) if home else "",
            hint="LON_MIN LAT_MIN LON_MAX LAT_MAX (degrees, the GIS order); a few km opens "
            "in a second or two")
        self.resolution = gui.add_number("Resolution (m)", home.resolution if home else 5.0,
                                         min=1.0, max=100.0, step=1.0,
                                         hint="the raster's cell, metres")
        self.harbour = gui.add_button("Harbour window", icon=viser.Icon.ANCHOR,
                                      hint="the chart's default window")
        self.open_button = gui.add_button("Open chart", icon=viser.Icon.MAP,
                                          disabled=not charts, color="violet")
        self.readout = gui.add_markdown("")
        with gui.add_folder("Chart legend", expand_by_default=True):
            self.legend = gui.add_html("")
            self.provenance = gui.add_markdown("")
        v = chart_vessel()
        with gui.add_folder("Vessel", expand_by_default=True):
            self.draft = gui.add_number("Draft (m)", v.draft, min=0.0, max=30.0, step=0.1,
                                        hint="the hull below the waterline (default the "
                                        "WAM-V 20's)")
            self.ukc = gui.add_number("Under-keel clearance (m)", v.ukc, min=0.0, max=10.0,
                                      step=0.1, hint="kept under the keel beyond the draft")
            self.air_draft = gui.add_number(
                "Air draft (m)", v.air_draft if v.air_draft is not None else 0.0, min=0.0,
                max=100.0, step=0.1, hint="the highest point above the waterline: bridges "
                "and overhead cables lower than this are hazards (0: unknown, all are)")
            self.radius = gui.add_markdown(radius_text(v.radius))
        self._bind()

    def _bind(self) -> None:
        a = self.actions

        @self.open_button.on_click
        def _(_: viser.GuiEvent) -> None:
            entry = self.charts.get(self.chart.value)
            if entry is not None:
                window = self.bbox.value if entry.kind != "nav2" else None
                a.open_chart(entry.id, window, float(self.resolution.value))

        @self.harbour.on_click
        def _(_: viser.GuiEvent) -> None:
            entry = self.charts.get(self.chart.value)
            if entry is not None:
                self._show_window(entry)
                a.open_chart(entry.id, None, None)

        @self.chart.on_update
        def _(event: viser.GuiEvent) -> None:
            entry = self.charts.get(self.chart.value)
            if entry is not None and event.client is not None:
                self._show_window(entry)  # its own window, not the last chart's

        for handle in (self.draft, self.ukc, self.air_draft):
            handle.on_update(lambda event: a.change_vessel(**self.vessel_fields())
                             if event.client is not None else None)

    def _show_window(self, entry: ChartSource) -> None:
        """The window and resolution ``entry`` opens on (none for a nav2 map)."""
        home = default_window(entry)
        self.bbox.value = bbox_text(home.bbox) if home else ""
        self.bbox.disabled = self.resolution.disabled = home is None
        if home is not None:
            self.resolution.value = home.resolution

    def vessel_fields(self) -> dict:
        air = float(self.air_draft.value)
        return {"draft": float(self.draft.value), "ukc": float(self.ukc.value),
                "air_draft": air if air > 0 else None}

    # ---------------------------------------------------------------- session -> tab
    def opened(self, shown: ChartShown) -> None:
        """A chart opened (from here, a draft, Undo or Redo): its window and its vessel."""
        label = next((k for k, c in self.charts.items() if c.id == shown.chart_id), None)
        if label is not None:
            self.chart.value = label
        self.bbox.value = bbox_text(shown.bbox)
        self.resolution.value = shown.resolution
        self.bbox.disabled = self.resolution.disabled = False
        v = shown.vessel
        self.draft.value, self.ukc.value = v.draft, v.ukc
        self.air_draft.value = v.air_draft if v.air_draft is not None else 0.0
        self.radius.content = radius_text(v.radius)
        self.provenance.content = (f"{shown.provenance} · {NOT_FOR_NAVIGATION.lower()}")
        self.legend.content = legend_html(shown.legend)

    def closed(self) -> None:
        self.readout.content = ""
        self.provenance.content = ""
        self.legend.content = ""

    def show_readout(self, text: str) -> None:
        self.readout.content = text
