"""The scene's layers as the legend shows them: each a group frame in the scene (hiding it
hides everything drawn under it, whatever its view does meanwhile), a label and a colour.

A view says which layers it has drawn (:meth:`Layers.show`, per source: the trace, the
comparison, the sailing boat); the legend lists those, and a click on an entry hides or
shows its layer (:meth:`Layers.toggle`). :meth:`Layers.only` keeps a few (the Legend's
*Path only*: a clean last frame of the replay).
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass

import viser

from . import style
from .compare import DRAW_ORDER, TITLES


@dataclass(frozen=True)
class Layer:
    key: str
    label: str
    colour: style.Rgb
    group: str  # the scene node every handle of the layer is drawn under


LAYERS: tuple[Layer, ...] = (
    Layer("initial", "initial guess", style.INITIAL, "/trace/initial"),
    Layer("gpmp2", "GPMP2 path", style.GPMP2, "/trace/gpmp2"),
    Layer("parts", "collision parts", style.PART, "/trace/parts"),
    Layer("trees", "RRT tree", style.TREE, "/trace/trees"),
    Layer("rrt", "RRT path", style.RRT, "/trace/rrt_paths"),
    Layer("spliced", "spliced path", style.SPLICED, "/trace/spliced"),
    Layer("smoothing", "smoothing pass", style.SMOOTHING, "/trace/smoothing"),
    Layer("final", "final path", style.FINAL, "/trace/final"),
    Layer("sharp", "sharp turns", style.SHARP, "/trace/sharp_turns"),
    Layer("avoided", "avoided by a detour", style.AVOIDED, "/trace/avoided"),
    *(Layer(f"compare:{key}", TITLES[key], style.COMPARE[key], f"/compare/{key}")
      for key in DRAW_ORDER[::-1]),
    Layer("wake", "boat wake", style.WAKE, "/sail/wake"),
    Layer("replanned", "re-planned under way", style.REPLANNED, "/sail/replanned"),
    Layer("left", "path left (faded)", style.LEFT, "/sail/left"),
    Layer("chart", "chart (not for navigation)", style.CHART, "/chart/map"),
    Layer("chart_hazards", "chart hazard points", style.CHART_HAZARDS, "/chart/hazards"),
    Layer("chart_edge", "chart coverage edge", style.CHART_EDGE, "/chart/edge"),
)
BY_KEY = {layer.key: layer for layer in LAYERS}
PATH_ONLY = ("final", "sharp")  # the Legend's "Path only": a clean last frame


@dataclass(frozen=True)
class Entry:
    """A legend entry: its layer, whether it is hidden, and a note (what is thinned)."""

    layer: Layer
    hidden: bool
    note: str = ""

    @property
    def text(self) -> str:
        label = self.layer.label + (f" · {self.note}" if self.note else "")
        return f"{label} (hidden)" if self.hidden else label


class Layers:
    """The group frames of ``scene``; ``on_change()`` is called (outside the lock) when the
    entries change: what is drawn, or what is hidden."""

    def __init__(self, scene: viser.SceneApi, *,
                 on_change: Callable[[], None] | None = None) -> None:
        self.frames = {layer.key: scene.add_frame(layer.group, show_axes=False)
                       for layer in LAYERS}  # fmt: skip
        self.on_change = on_change
        self.hidden: set[str] = set()
        self._present: dict[str, tuple[str, ...]] = {}  # source -> its layers drawn
        self._notes: dict[str, dict[str, str]] = {}  # source -> layer -> note
        self._lock = threading.Lock()

    @property
    def present(self) -> set[str]:
        with self._lock:
            return {key for keys in self._present.values() for key in keys}

    def show(self, source: str, keys: Iterable[str],
             notes: Mapping[str, str] | None = None) -> None:
        """``source`` (``"trace"``, ``"compare"``, ``"sail"``, ``"chart"``) has drawn
        ``keys`` now (and no other of its layers); ``notes``: what the legend adds to an
        entry."""
        wanted = set(keys)
        new = (tuple(k for k in BY_KEY if k in wanted), dict(notes or {}))
        with self._lock:
            changed = (self._present.get(source), self._notes.get(source, {})) != new
            self._present[source], self._notes[source] = new
        if changed:
            self._changed()

    def set_hidden(self, key: str, hidden: bool) -> None:
        with self._lock:
            if key not in BY_KEY or (key in self.hidden) == hidden:
                return
            self.hidden.symmetric_difference_update({key})
            self.frames[key].visible = not hidden
        self._changed()

    def toggle(self, key: str) -> bool:
        """Hide a shown layer, show a hidden one; returns whether it is hidden now."""
        hidden = key not in self.hidden
        self.set_hidden(key, hidden)
        return hidden

    def only(self, keys: Iterable[str]) -> None:
        """Hide every layer but ``keys`` (shown)."""
        keep = set(keys)
        with self._lock:
            hidden = {k for k in BY_KEY if k not in keep}
            if hidden == self.hidden:
                return
            for key, frame in self.frames.items():
                frame.visible = key not in hidden
            self.hidden = hidden
        self._changed()

    def show_all(self) -> None:
        self.only(BY_KEY)

    def entries(self) -> list[Entry]:
        """The legend: the layers drawn, in the legend's order."""
        with self._lock:
            present = {key for keys in self._present.values() for key in keys}
            notes = {k: v for source in self._notes.values() for k, v in source.items()}
            return [Entry(layer, layer.key in self.hidden, notes.get(layer.key, ""))
                    for layer in LAYERS if layer.key in present]  # fmt: skip

    def _changed(self) -> None:
        if self.on_change is not None:
            self.on_change()
