"""What the panel's tabs (app/scene/tabs/) may ask of their session, and what the session
tells the panel of its maze: the one interface both sides import. A tab holds its widgets
and their callbacks; each callback calls one of these actions, with the widget's value, the
moment it changes (the session never reads a widget). The session (app/scene/session.py)
decides what runs at once and what waits its turn on its worker.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol

if TYPE_CHECKING:
    from .boat import SailOptions


@dataclass(frozen=True)
class MazeInfo:
    """The maze line: the maze being edited."""

    name: str
    width: int  # cells
    height: int
    resolution: float  # m per cell
    walls: int  # wall cells
    edited: bool = False
    restored: str | None = None  # what the line says of a restored draft
    outer_walls: int = 0  # of them, the outer wall's (erasing leaves it)
    wall_mode: bool = True  # a click or a drag on the maze paints walls (False: erases)


class PlanActions(Protocol):
    """The Plan tab."""

    def press_plan(self) -> None: ...

    def press_cancel(self) -> None:
        """Drop the running plan or comparison (at once, not behind queued gestures)."""

    def turn_live(self, on: bool) -> None:
        """Live re-planning on or off."""

    def open_maze(self, name: str) -> None:
        """Load a bundled or saved maze (the Plan tab's and the Draw tab's pickers)."""

    def change_settings(self, by_user: bool, **fields: Any) -> None:
        """Plan form fields (``app.scene.plan_ctl.PlanForm``) changed; ``by_user``: in the
        browser, so a live session plans again with them."""

    def change_radius(self, robot_radius: float) -> None:
        """The user set the robot radius."""

    def download(self, fmt: str) -> None:
        """Send the path to the browser as a ``fmt`` file (``app.scene.download``)."""


class WatchActions(Protocol):
    """The Watch tab: the trace player. Each returns whether it plays afterwards."""

    def play_pause(self) -> bool: ...

    def set_play_speed(self, steps_per_s: float) -> None: ...

    def go_to_step(self, k: int) -> bool | None:
        """Pause on step ``k`` (0-based); ``None`` if it is there already."""

    def skip_to_end(self) -> bool: ...


class DrawActions(Protocol):
    """The Draw tab."""

    def choose_paint(self, wall: bool) -> None:
        """Strokes paint walls (``False``: erase them)."""

    def choose_brush(self, cells: int) -> None: ...

    def undo_edit(self) -> None: ...

    def redo_edit(self) -> None: ...

    def clear_walls(self) -> None: ...

    def generate_maze(self, kind: str, seed: int, size: int) -> None: ...

    def open_maze(self, name: str) -> None: ...

    def upload_maze(self, filename: str, content: bytes) -> None: ...

    def save_maze(self, name: str) -> None: ...


class CompareActions(Protocol):
    """The Compare tab."""

    def choose_planners(self, keys: tuple[str, ...]) -> None:
        """The planners ticked (``app.scene.compare.KEYS``), in the tab's order."""

    def choose_seeds(self, n: int) -> None: ...

    def press_compare(self) -> None: ...


class SailActions(Protocol):
    """The Sail tab."""

    def set_speedup(self, times: float) -> None:
        """The replay's speed-up (at once: it may be replaying)."""

    def choose_sail_options(self, options: SailOptions) -> None: ...

    def choose_follow(self, on: bool) -> None:
        """The camera follows the boat."""

    def choose_plan_for_hull(self, on: bool) -> None: ...

    def press_sail(self) -> None: ...

    def press_stop(self) -> None: ...


class ChartActions(Protocol):
    """The Chart tab (not for navigation)."""

    def open_chart(self, chart_id: str, bbox: str | None, resolution: float | None) -> None:
        """Open a chart (``app.scene.charts.list_charts``' id) cut to ``bbox`` (text
        ``LON_MIN LAT_MIN LON_MAX LAT_MAX``) at ``resolution`` m; ``None``: its harbour's."""

    def change_vessel(self, *, draft: float, ukc: float, air_draft: float | None) -> None:
        """The vessel's figures (m; ``air_draft`` ``None``: unknown) changed: the chart open
        is opened again for them and a live session plans again."""


class LegendActions(Protocol):
    """The legend: its entries hide and show their layers (``app.scene.layers``)."""

    def toggle_layer(self, key: str) -> None: ...

    def show_path_only(self) -> None:
        """A clean last frame: the replay at its end, every layer but the final path hidden."""

    def show_all_layers(self) -> None: ...


class Actions(PlanActions, WatchActions, DrawActions, CompareActions, SailActions,
              ChartActions, LegendActions, Protocol):
    """Everything the panel may ask: what a session offers."""
