"""A chart as the session's world (not for navigation): open a chart window for the vessel
(``app.scene.charts``), make its conservative raster the maze the session plans, sails and
exports on, draw its picture (``ChartView``), judge start and goal by the chart's own words
(on land, too shallow for the draft...), say where a click is in latitude and longitude,
check each plan's path against the chart's vectors, and re-open the window when the draft,
under-keel clearance, air draft or robot radius change (live re-planning then plans again):
the robot radius on a chart is the vessel's, one figure for the raster, the vector check and
the start and goal checks. A chart is re-opened, picture and all, from a :class:`ChartRef`
(a draft after a reload, Undo and Redo). A nav2 map has no latitudes: it opens as a plain
maze in metres.

viser 1.x reports pointer clicks and rectangle selections, not hover
(``SceneApi.on_pointer_event`` takes ``"click"`` or ``"rect-select"``): the readout gives
the latitude and longitude of the last point clicked and of the start and goal markers.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from contextlib import AbstractContextManager
from dataclasses import dataclass, replace
from typing import Any, Protocol

import numpy as np

from planner.charts_mission import chart_vessel
from planner.core.result import PlanResult
from planner.world.charts import NOT_FOR_NAVIGATION, ChartError, ChartVessel
from planner.world.charts.picture import LegendEntry
from planner.world.maze import Maze

from .chart_view import ChartView
from .charts import (
    Bbox,
    ChartRef,
    ChartSource,
    OpenChart,
    find_chart,
    harbour,
    list_charts,
    nav2_maze,
    open_chart,
)
from .library import spread_endpoints

log = logging.getLogger(__name__)

XY = tuple[float, float]


class ChartHost(Protocol):
    """The session as the chart controller sees it."""

    lock: AbstractContextManager[Any]
    start: XY
    goal: XY

    def load_maze(self, maze: Maze, *, plan: bool | None = None, undoable: bool = True,
                  fit: bool = True) -> None: ...

    def notify(self, title: str, body: str, *, error: bool = False) -> None: ...


@dataclass(frozen=True)
class ChartShown:
    """What the panel shows of the chart open: its name, window, vessel, legend and
    provenance."""

    chart_id: str
    name: str
    bbox: Bbox
    resolution: float
    vessel: ChartVessel
    legend: tuple[LegendEntry, ...]
    provenance: str


class ChartPanel(Protocol):
    def chart_opened(self, shown: ChartShown) -> None: ...

    def chart_closed(self) -> None: ...

    def show_readout(self, text: str) -> None: ...

    def set_status(self, text: str, kind: str = "info") -> None: ...


def provenance_text(prov: dict) -> str:
    """``US4MD81M: edition 3, update 3, issued 2024-...; scale 1:40000 · S-57 ENC``, or
    ``island.geojson, layer island (EPSG:3857, 2 features) · GIS layer``."""
    if prov.get("source") == "GIS":
        where = f", where {prov['where']}" if prov.get("where") else ""
        return (f"{prov.get('file')}, layer {prov.get('layer')} ({prov.get('crs')}, "
                f"{prov.get('features')} features{where}) · GIS layer")
    if prov.get("source") != "S-57 ENC":
        return str(prov.get("source", "chart"))
    return (f"{prov.get('cell')}: edition {prov.get('edition')}, update {prov.get('update')}, "
            f"issued {prov.get('issue_date')}; scale 1:{prov.get('scale')} · S-57 ENC")


class ChartController:
    """One session's chart. ``layers(keys)`` tells the legend which chart layers are drawn;
    ``hide_maze(hidden)`` hides the raster's own tiles and grid under the picture."""

    def __init__(self, host: ChartHost, view: ChartView, ui: ChartPanel, *,
                 layers: Callable[[tuple[str, ...]], None],
                 hide_maze: Callable[[bool], None],
                 listing: Callable[[], list[ChartSource]] = list_charts) -> None:
        self.host = host
        self.listing = listing  # the charts there are (charts.list_charts / store_charts)
        self.view = view
        self.ui = ui
        self.layers = layers
        self.hide_maze = hide_maze
        self.vessel = chart_vessel()  # the Chart tab's draft, ukc and air draft
        self.opened: OpenChart | None = None
        self._shown: ChartRef | None = None  # the chart the session shows (once loaded)
        self.last_click: XY | None = None
        self._opening = False

    @property
    def active(self) -> bool:
        return self.opened is not None

    # ---------------------------------------------------------------- opening
    def open(self, chart_id: str, bbox: Bbox | None = None,
             resolution: float | None = None) -> OpenChart | None:
        """Open ``chart_id`` cut to ``bbox`` at ``resolution`` (default: its harbour
        window) as the session's world, start and goal at the harbour's (or kept, when they
        lie in the new window), and plan it when live. A nav2 map opens as a plain maze
        (:meth:`_open_nav2`; ``None`` returned)."""
        try:
            entry = find_chart(chart_id, self.listing())
            if entry.kind == "nav2":
                self._open_nav2(entry)
                return None
            home = harbour(entry)
            bbox = home.bbox if bbox is None else bbox
            resolution = home.resolution if resolution is None else resolution
            opened = open_chart(entry, bbox, resolution, self.vessel)
        except (ChartError, OSError) as exc:
            self.host.notify("Cannot open the chart", str(exc), error=True)
            return None
        ends = self._endpoints(opened, entry, bbox)
        self._show(opened, ends, fit=True, undoable=not self.active)
        return opened

    def _open_nav2(self, entry: ChartSource) -> None:
        """A nav2 map as the session's maze: no latitudes, so no chart picture and no
        latitude / longitude readout; planned (and painted) in metres, as ``--maze
        map.yaml`` plans on it."""
        maze = nav2_maze(entry)
        self.host.load_maze(maze)
        self.host.notify("nav2 map opened as a maze",
                         f"{entry.name} has no latitudes: it is planned in metres as a maze "
                         f"({maze.width} x {maze.height} cells of {maze.resolution:g} m; its "
                         "occupied and unknown cells are walls), no lat/lon readout")

    def restore(self, ref: ChartRef, ends: tuple[XY, XY] | None, *, plan: bool | None = None,
                undoable: bool = False) -> bool:
        """Open the window of ``ref`` again for its vessel (a draft after a reload, Undo,
        Redo), picture and all, start and goal at ``ends`` when the vessel may be there;
        ``False`` (said in a notification) when the chart cannot be opened any more."""
        try:
            entry = find_chart(ref.chart_id, self.listing())
            opened = open_chart(entry, ref.bbox, ref.resolution, ref.vessel)
        except (ChartError, OSError) as exc:
            self.host.notify("Cannot open the chart again", str(exc), error=True)
            return False
        self.vessel = ref.vessel
        world = opened.world
        if ends is None or any(world.why_not_navigable(np.asarray(p, dtype=float))
                               for p in ends):
            ends = self._apart(opened)
        self._show(opened, ends, fit=True, undoable=undoable, plan=plan)
        return True

    def ref(self) -> ChartRef | None:
        """What a draft and Undo keep of the chart shown (``None``: none is); while a chart
        is being opened, still the one before it (what Undo brings back)."""
        return self._shown

    def set_vessel(self, *, draft: float, ukc: float, air_draft: float | None) -> bool:
        """New vessel figures: the open window is opened again for them (the hazards and the
        raster depend on them; cached), start and goal kept, and a live session plans
        again. A start or goal the new vessel cannot be at is a notification."""
        try:
            vessel = replace(self.vessel, draft=draft, ukc=ukc, air_draft=air_draft)
        except ChartError as exc:
            self.host.notify("Cannot use these vessel figures", str(exc), error=True)
            return False
        return self._revessel(vessel)

    def set_radius(self, radius: float) -> bool:
        """The Plan tab's robot radius while a chart is open: the vessel's from now on, the
        window opened again for it (the raster's World, the vector check and the start and
        goal checks all read it), as a draft change does; ``False`` if it cannot be."""
        try:
            vessel = replace(self.vessel, radius=radius)
        except ChartError as exc:
            self.host.notify("Cannot use this robot radius", str(exc), error=True)
            return False
        return self._revessel(vessel) or vessel == self.vessel

    def _revessel(self, vessel: ChartVessel) -> bool:
        """The open window opened again for ``vessel``, start and goal kept (a notification
        for one the vessel cannot be at); ``False`` when nothing changed or it failed."""
        if vessel == self.vessel:
            return False
        if self.opened is None:
            self.vessel = vessel
            return True
        o = self.opened
        window = o.world.window
        assert window is not None
        try:
            again = open_chart(o.source, window.bbox, window.resolution, vessel)
        except ChartError as exc:
            self.host.notify("Cannot open the chart", str(exc), error=True)
            return False
        self.vessel = vessel
        with self.host.lock:
            ends = (self.host.start, self.host.goal)
        self._show(again, ends, fit=False, undoable=False)
        for name, xy in zip(("start", "goal"), ends):
            message = self.refusal(name, xy)
            if message:
                self.host.notify(f"{name.capitalize()} not navigable for this vessel", message,
                                 error=True)
        return True

    def _endpoints(self, opened: OpenChart, entry: ChartSource, bbox: Bbox
                   ) -> tuple[XY, XY] | None:
        """The harbour's start and goal for its own window; the current ones when the new
        window holds them; else ``None`` (the session spreads them apart)."""
        world = opened.world
        home = harbour(entry)
        if home.start is not None and home.goal is not None and tuple(bbox) == home.bbox:
            s, g = world.to_local(np.array([home.start, home.goal]))
            return (float(s[0]), float(s[1])), (float(g[0]), float(g[1]))
        if self.opened is None or self.opened.world.window is None:
            return self._apart(opened)
        with self.host.lock:
            ends = np.array([self.host.start, self.host.goal], dtype=float)
        moved = world.to_local(self.opened.world.to_lat_lon(ends))
        if all(world.why_not_navigable(p) is None for p in moved):
            return (float(moved[0, 0]), float(moved[0, 1])), (float(moved[1, 0]),
                                                              float(moved[1, 1]))
        return self._apart(opened)

    @staticmethod
    def _apart(opened: OpenChart) -> tuple[XY, XY] | None:
        """A start and a goal far apart in the window's water, at the vessel's radius (never
        a smaller one, as a maze without endpoints may get)."""
        maze = opened.world.maze
        try:
            start, goal, _ = spread_endpoints(maze.blocked, maze.resolution,
                                              opened.world.radius, min_fraction=0.0)
        except ValueError:
            return None
        return tuple(start), tuple(goal)  # type: ignore[return-value]

    def _show(self, opened: OpenChart, ends: tuple[XY, XY] | None, *, fit: bool,
              undoable: bool, plan: bool | None = None) -> None:
        world = opened.world
        maze = world.maze if ends is None else replace(world.maze, start=ends[0], goal=ends[1])
        self._opening = True
        try:
            self.opened = opened
            self.host.load_maze(maze, plan=plan, undoable=undoable, fit=fit)
        finally:
            self._opening = False
        self._shown = opened.ref()
        self.hide_maze(True)
        self.layers(self.view.show(opened.picture, world.maze.name))
        window = world.window
        assert window is not None
        self.ui.chart_opened(ChartShown(opened.source.id, world.maze.name, window.bbox,
                                        window.resolution, world.vessel,
                                        opened.picture.legend,
                                        provenance_text(world.provenance)))
        self.show_readout()

    def maze_loaded(self, maze: Maze) -> None:
        """The session loaded a maze: one not opened here (a maze picked, an undo) closes the
        chart."""
        if self._opening or self.opened is None:
            return
        self.opened = self._shown = None
        self.last_click = None
        self.view.hide()
        self.hide_maze(False)
        self.layers(())
        self.ui.chart_closed()

    # ---------------------------------------------------------------- start, goal, pointer
    def endpoint_problem(self, xy: XY) -> str | None:
        """Why the vessel cannot be at ``xy`` on the chart (``None``: it can), in the
        chart's words."""
        assert self.opened is not None
        why = self.opened.world.why_not_navigable(np.asarray(xy, dtype=float))
        if why is None:
            return None
        return why[3:] if why.startswith("is ") else why

    def refusal(self, name: str, xy: XY) -> str | None:
        """The library's whole message for a start or goal the vessel cannot be at: what is
        there and how far the nearest navigable water is (``None``: it can be there)."""
        if self.opened is None:
            return None
        try:
            self.opened.world.check_endpoint(np.asarray(xy, dtype=float), name)
        except ChartError as exc:
            return str(exc)
        return None

    def click(self, xy: XY) -> str:
        """A click on the chart: its latitude and longitude, and whether the vessel may be
        there, in the readout."""
        self.last_click = (float(xy[0]), float(xy[1]))
        if self.opened is not None:
            self.view.show_click(self.last_click, "+ " + self.opened.world.describe_point(
                np.asarray(xy, dtype=float)))
        return self.show_readout()

    def describe(self, xy: XY) -> str:
        assert self.opened is not None
        world = self.opened.world
        problem = self.endpoint_problem(xy)
        where = world.describe_point(np.asarray(xy, dtype=float))
        return f"{where}: " + ("navigable for this vessel" if problem is None else problem)

    def show_readout(self) -> str:
        """The readout: the last click's and the markers' latitude and longitude."""
        if self.opened is None:
            return ""
        with self.host.lock:
            ends = (("start", self.host.start), ("goal", self.host.goal))
        lines = ["**last click** " + (self.describe(self.last_click) if self.last_click
                                      else "(click the chart: viser reports clicks, not "
                                      "hover)")]
        lines += [f"**{name}** {self.describe(xy)}" for name, xy in ends]
        text = "\n\n".join(lines)
        self.ui.show_readout(text)
        return text

    # ---------------------------------------------------------------- results
    def annotate(self, result: PlanResult) -> str:
        """What the status adds of a path on the chart: its exact clearance against the
        chart's vector hazards (the raster is conservative; this is the check)."""
        if self.opened is None or not result.ok:
            return ""
        check = self.opened.world.check_path(result.path)
        if check.clear:
            return (f" · clear of the chart's hazards by {check.min_clearance:.1f} m "
                    f"({NOT_FOR_NAVIGATION.lower()})")
        where = self.opened.world.describe_point(np.array(check.at))
        return (f" · NOT CLEAR: {check.min_clearance:.1f} m from {check.hazard_class} at "
                f"{where}, under the radius {check.radius:g} m")
