"""Replays a plan's trace events as steps: GPMP2 iterates bending the purple path, the red
collision parts, each RRT tree growing in insertion order (cyan), the blue local paths, the
splice, the smoothing pass, the final path and its sharp turns (red dots). A detour round
starts afresh, with the places it keeps away from shown as brown disks; so does the final
pass, from the kept path (drawn where the spliced path is).

Step ``k`` is a pure function of the events, so the slider can jump anywhere; handles are
created once and updated (``handle.points = ...``), never re-added. What is drawn is capped
(``app.scene.budget``): the trees drawn at once share a few thousand edges (a bigger tree
is thinned, its step label says how), in two line sets (growing and done) whatever their
number; the result's path is sent before the trace, so it shows while the replay plays.
Each layer is drawn under its legend group (``app.scene.layers``), which a click on the
legend hides.
"""

from __future__ import annotations

import contextlib
import logging
import math
import threading
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import viser

from planner.core.trace import Event

from . import budget, style

log = logging.getLogger(__name__)

EDGES_PER_STEP = 400  # drawn edges a growing tree adds per step


@dataclass(frozen=True)
class Step:
    """Events ``[0, event]`` shown, the last one ``fraction`` done (trees grow over steps)."""

    event: int
    fraction: float
    label: str


def _tree_edges(event: Event) -> int:
    return int(np.count_nonzero(np.asarray(event.parents) >= 0))  # type: ignore[attr-defined]


def _label(event: Event) -> str:
    kind = event.kind
    if kind == "initial_path":
        return f"{event.stage}: initial trajectory ({event.method})"  # type: ignore[attr-defined]
    if kind == "gpmp2_iterate":
        return f"GPMP2 {event.stage} iteration {event.iteration}, cost {event.cost:.3g}"  # type: ignore[attr-defined]
    if kind == "gpmp2_path":
        free = "collision-free" if event.collision_free else "collides"  # type: ignore[attr-defined]
        return f"GPMP2 {event.stage} path: {free}"  # type: ignore[attr-defined]
    if kind == "collision_part":
        return f"collision part {event.index}"  # type: ignore[attr-defined]
    if kind == "rrt_tree":
        where = "global" if event.part < 0 else f"part {event.part}"  # type: ignore[attr-defined]
        ok = "solved" if event.solved else "no path"  # type: ignore[attr-defined]
        return f"RRT tree ({where}, attempt {event.attempt}): {len(event.vertices)} vertices, {ok}"  # type: ignore[attr-defined]
    if kind == "rrt_path":
        where = "global" if event.part < 0 else f"part {event.part}"  # type: ignore[attr-defined]
        return f"RRT path ({where})"
    if kind == "repair_path":
        return f"part {event.part}: the verified initial path put back in"  # type: ignore[attr-defined]
    if kind == "simplified_path":
        return (f"OMPL's simplifier: {len(event.points)} waypoints, the raw RRT path "  # type: ignore[attr-defined]
                "faint under it")
    if kind == "spliced_path":
        return "spliced: GPMP2 waypoints with the local paths put in"
    if kind == "smoothed_path":
        return "smoothing pass " + ("accepted" if event.accepted else "rejected")  # type: ignore[attr-defined]
    if kind == "final_path":
        return f"final path: {len(event.points)} waypoints"  # type: ignore[attr-defined]
    if kind == "sharp_turns":
        n, limit = len(event.points), event.limit_deg_per_m  # type: ignore[attr-defined]
        if not n:
            return f"no turn sharper than {limit:.0f} deg/m"
        return f"{n} turn{'s' if n > 1 else ''} sharper than {limit:.0f} deg/m (red dots)"
    if kind == "detour":
        n = len(event.points)  # type: ignore[attr-defined]
        return (f"detour round {event.round}: planning again on a route that keeps away from "  # type: ignore[attr-defined]
                f"{n} sharp turn{'s' if n > 1 else ''} (brown disks)")
    if kind == "final_pass":
        n = event.sharp_turns  # type: ignore[attr-defined]
        return (f"final pass: one more smoothing pass from the kept path, which turns sharply "
                f"in {n} place{'s' if n > 1 else ''}")
    if kind == "candidate":
        return f"candidate {event.index + 1}: {event.label}"  # type: ignore[attr-defined]
    if kind == "candidate_verdict":
        return f"candidate {event.index + 1}: {event.message}"  # type: ignore[attr-defined]
    if kind == "refine_step":
        kept = "kept" if event.kept else "not kept"  # type: ignore[attr-defined]
        return (f"GPMP2 {event.stage} refine step {event.step}: "  # type: ignore[attr-defined]
                f"{event.message}; {kept}")  # type: ignore[attr-defined]
    if kind == "note":
        return f"note: {event.message}"  # type: ignore[attr-defined]
    return kind


def tree_strides(events: Sequence[Event]) -> dict[int, int]:
    """Every RRT tree's stride (``events`` index -> draw every k-th edge), so the trees
    drawn at once (one a part at most) keep within ``budget.MAX_TREE_SEGMENTS``."""
    trees = [i for i, e in enumerate(events) if e.kind == "rrt_tree"]
    share = budget.tree_share(len({events[i].part for i in trees}))  # type: ignore[attr-defined]
    return {i: budget.tree_stride(_tree_edges(events[i]), share) for i in trees}


def thinned_text(edges: int, stride: int) -> str:
    """``3737 of its 52309 edges drawn (1 in 14)``: what a thinned tree's label adds."""
    return f"{math.ceil(edges / stride)} of its {edges} edges drawn (1 in {stride})"


def build_steps(events: Sequence[Event]) -> list[Step]:
    """One step per event; an RRT tree takes several, growing ``EDGES_PER_STEP`` drawn
    edges at a time over at most ``budget.growth_steps()``. The final path and its sharp
    turns (the event after it) show as one step."""
    steps: list[Step] = []
    strides = tree_strides(events)
    for i, event in enumerate(events):
        label = _label(event)
        if event.kind == "final_path" and i + 1 < len(events) and \
                events[i + 1].kind == "sharp_turns":
            continue
        if event.kind == "sharp_turns" and i and events[i - 1].kind == "final_path":
            label = f"{_label(events[i - 1])}, {label}"
        if event.kind == "rrt_tree":
            edges, stride = _tree_edges(event), strides[i]
            if stride > 1:
                label += f"; {thinned_text(edges, stride)}"
            drawn = math.ceil(edges / stride)
            n = min(budget.growth_steps(), max(1, math.ceil(drawn / EDGES_PER_STEP)))
            steps.extend(Step(i, (k + 1) / n, label) for k in range(n))
        else:
            steps.append(Step(i, 1.0, label))
    return steps


def trace_layers(events: Sequence[Event]) -> set[str]:
    """The legend's layers (``app.scene.layers``) a trace draws at some step."""
    keys: set[str] = set()
    for e in events:
        kind, stage = e.kind, getattr(e, "stage", None)
        if kind == "initial_path" and stage == "global":
            keys.add("initial")
        elif kind in ("gpmp2_iterate", "gpmp2_path") and stage == "global":
            keys.add("gpmp2")
        elif stage == "smoothing" or kind == "smoothed_path":
            keys.add("smoothing")
        elif kind in ("spliced_path", "final_pass"):
            keys.add("spliced")
        else:
            key = {"collision_part": "parts", "rrt_tree": "trees", "rrt_path": "rrt",
                   "repair_path": "rrt", "final_path": "final", "detour": "avoided"}.get(kind)
            if key is not None:
                keys.add(key)
            elif kind == "sharp_turns" and len(e.points):  # type: ignore[attr-defined]
                keys.add("sharp")
    return keys


@dataclass
class Frame:
    """What is drawn at one step (arrays are ``(N, 2)`` world points)."""

    initial: np.ndarray | None = None
    gpmp2: np.ndarray | None = None
    gpmp2_support: bool = False
    parts: list[np.ndarray] | None = None
    trees: dict[int, tuple[int, int]] | None = None  # event index -> (vertex count, part)
    solved_parts: set[int] | None = None  # parts whose RRT path is in
    rrt_paths: list[np.ndarray] | None = None
    spliced: np.ndarray | None = None
    smoothing: np.ndarray | None = None
    final: np.ndarray | None = None
    sharp: np.ndarray | None = None  # the final path's sharp turns
    avoided: np.ndarray | None = None  # the places the current detour round keeps away from
    avoided_radius: float = 0.0
    raw_faint: bool = False  # the RRT path is the raw one under its simplified path


def frame_at(events: Sequence[Event], step: Step) -> Frame:
    """The layers' contents after ``events[: step.event + 1]``."""
    f = Frame(parts=[], trees={}, rrt_paths=[], solved_parts=set())
    latest_tree: dict[int, int] = {}
    for i, e in enumerate(events[: step.event + 1]):
        kind = e.kind
        stage = getattr(e, "stage", None)
        if kind == "candidate" and e.index > 0:  # type: ignore[attr-defined]
            # another candidate route: what the earlier ones drew is done with
            f = Frame(parts=[], trees={}, rrt_paths=[], solved_parts=set())
            latest_tree.clear()
        elif kind == "detour":  # the whole plan again: what earlier rounds drew is done with
            f = Frame(parts=[], trees={}, rrt_paths=[], solved_parts=set(),
                      avoided=e.points, avoided_radius=e.radius)  # type: ignore[attr-defined]
            latest_tree.clear()
        elif kind == "final_pass":  # a pass from the kept path, drawn as what it starts from
            f = Frame(parts=[], trees={}, rrt_paths=[], solved_parts=set(),
                      spliced=e.points)  # type: ignore[attr-defined]
            latest_tree.clear()
        elif kind == "initial_path" and stage == "global":
            f.initial = e.points  # type: ignore[attr-defined]
        elif kind in ("gpmp2_iterate", "gpmp2_path") and stage == "global":
            if kind == "gpmp2_iterate" and e.iteration == 0:  # type: ignore[attr-defined]
                f.parts = []  # a new global run: the previous run's parts are gone
            f.gpmp2 = e.points  # type: ignore[attr-defined]
            f.gpmp2_support = kind == "gpmp2_iterate"
        elif stage == "smoothing" or kind == "smoothed_path":
            f.smoothing = e.points  # type: ignore[attr-defined]
        elif kind == "collision_part":
            f.parts.append(e.points)  # type: ignore[attr-defined]
        elif kind == "rrt_tree":
            latest_tree[e.part] = i  # type: ignore[attr-defined]
        elif kind in ("rrt_path", "repair_path"):
            f.rrt_paths.append(e.points)  # type: ignore[attr-defined]
            f.solved_parts.add(e.part)  # type: ignore[attr-defined]
        elif kind == "spliced_path":
            f.spliced = e.points  # type: ignore[attr-defined]
        elif kind == "simplified_path":
            f.raw_faint = True
        elif kind == "final_path":
            f.final = e.points  # type: ignore[attr-defined]
        elif kind == "sharp_turns":
            f.sharp = e.points  # type: ignore[attr-defined]
    for part, i in latest_tree.items():
        n = len(events[i].vertices)  # type: ignore[attr-defined]
        if i == step.event:
            n = max(1, int(round(n * step.fraction)))
        f.trees[i] = (n, part)
    return f


def _show_points(handle: viser.PointCloudHandle, xy: np.ndarray | None, z: float) -> None:
    """Draw ``(N, 2)`` points at height ``z`` with a point cloud, or hide it (none given)."""
    if xy is None or not len(xy):
        handle.visible = False
        return
    pts = np.zeros((len(xy), 3), np.float32)
    pts[:, :2] = xy
    pts[:, 2] = z
    handle.points = pts
    handle.visible = True


TREE_KINDS = ("growing", "done")  # the two line sets every tree is drawn in


class TracePlayer:
    """Plays a trace into the scene. ``on_step(k, n, label)`` reports progress to the GUI;
    ``on_layers(keys, notes)`` the legend's layers the trace draws (``app.scene.layers``);
    ``flush()`` sends what is queued (the result's path, before the trace)."""

    def __init__(
        self,
        scene: viser.SceneApi,
        atomic: Callable[[], object] | None = None,
        *,
        on_step: Callable[[int, int, str], None] | None = None,
        on_layers: Callable[[set[str], dict[str, str]], None] | None = None,
        flush: Callable[[], None] | None = None,
    ) -> None:
        self.scene = scene
        self.atomic = atomic
        self.on_step = on_step
        self.on_layers = on_layers
        self.flush = flush
        self.events: list[Event] = []
        self.steps: list[Step] = []
        self.step = -1
        self.speed = 30.0  # steps per second
        self._lock = threading.RLock()
        self._playing = threading.Event()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.scale = 1.0
        self.stale = False  # the trace is of a problem since changed: drawn faded
        self.layer_colours = {
            "initial": style.INITIAL, "gpmp2": style.GPMP2, "parts": style.PART,
            "rrt": style.RRT, "spliced": style.SPLICED, "smoothing": style.SMOOTHING,
            "final": style.FINAL,
        }  # fmt: skip
        self.layers = {
            "initial": self._lines("/trace/initial/lines", style.INITIAL, 1.5),
            "gpmp2": self._lines("/trace/gpmp2/lines", style.GPMP2, 6.0),
            "parts": self._lines("/trace/parts/lines", style.PART, 5.0),
            "rrt": self._lines("/trace/rrt_paths/lines", style.RRT, 4.0),
            "spliced": self._lines("/trace/spliced/lines", style.SPLICED, 2.0),
            "smoothing": self._lines("/trace/smoothing/lines", style.SMOOTHING, 3.0),
            # the result's path: faint from the moment the result arrives (before the trace),
            # in full once the replay reaches it
            "final": self._lines("/trace/final/lines", style.FINAL, 2.5),
        }
        self.result: np.ndarray | None = None  # the result's path, (N, 2)
        self.support = scene.add_point_cloud(
            "/trace/gpmp2/support", np.zeros((1, 3), np.float32), colors=style.GPMP2,
            point_size=1.0, point_shape="circle", visible=False,
        )
        self.sharp = scene.add_point_cloud(
            "/trace/sharp_turns/points", np.zeros((1, 3), np.float32), colors=style.SHARP,
            point_size=1.0, point_shape="circle", visible=False,
        )
        self.avoided = scene.add_point_cloud(
            "/trace/avoided/points", np.zeros((1, 3), np.float32), colors=style.AVOIDED,
            point_size=1.0, point_shape="circle", visible=False,
        )
        # every tree in one of two line sets: still growing (or unsolved), and done (its
        # part has its local path: faded)
        self.tree_lines = {
            kind: self._lines(f"/trace/trees/{kind}", colour, 1.0)
            for kind, colour in zip(TREE_KINDS, (style.TREE, style.TREE_DONE), strict=True)
        }
        self._tree_strides: dict[int, int] = {}
        self._tree_kept: dict[int, np.ndarray] = {}  # event -> the child vertices drawn
        self._tree_drawn: dict[str, tuple] = {}  # line set -> ((event, count), ...) it shows
        self._tree_slices: dict[int, tuple[str, int, int]] = {}  # event -> (set, from, to)

    def _lines(self, name: str, colour: style.Rgb, width: float) -> viser.LineSegmentsHandle:
        return self.scene.add_line_segments(
            name, style.EMPTY_SEGMENTS, colour, thickness=width, thickness_units="screen",
            visible=False,
        )

    # ---------------------------------------------------------------- loading
    @property
    def n_steps(self) -> int:
        return len(self.steps)

    @property
    def playing(self) -> bool:
        return self._playing.is_set()

    @property
    def trees(self) -> dict[int, tuple[str, int, int]]:
        """The trees drawn: event index -> (line set, first and last segment in it)."""
        return dict(self._tree_slices)

    def load(self, events: Sequence[Event], *, scale: float = 1.0, autoplay: bool = True,
             path: np.ndarray | None = None) -> None:
        """Take a new trace (``scale``: the map's size, for point sizes); shows step 0, or
        the last step (``autoplay`` off). ``path``, the result's, is sent first: drawn faint
        under the replay, it is there before the trace."""
        with self._lock:
            self.pause()
            self.events = list(events)
            self.steps = build_steps(self.events)
            self._tree_strides = tree_strides(self.events)
            self._tree_kept = {}
            self._tree_drawn = {}
            self._tree_slices = {}
            self.scale = scale
            self.support.point_size = max(scale * 0.006, 0.5)
            self.sharp.point_size = max(scale * 0.008, 0.6)  # visible, inside a 1 m corridor
            self.step = -1
            self.result = None if path is None else np.asarray(path, dtype=float)
            if self.result is not None:
                self._draw_final(None)
                if self.flush is not None:
                    self.flush()  # the path goes out now, the trace after it
        self._report_layers(path is not None)
        if not self.steps:
            self.clear(keep_result=True)
            return
        if autoplay:
            self.show(0)
            self.play()
        else:
            self.show(self.n_steps - 1)

    def _report_layers(self, has_path: bool) -> None:
        if self.on_layers is None:
            return
        keys = trace_layers(self.events) | ({"final"} if has_path else set())
        notes = {}
        stride = max(self._tree_strides.values(), default=1)
        if stride > 1:  # the legend says the trees are thinned, and how much at most
            notes["trees"] = f"1 in {stride} edges drawn"
        if any(e.kind == "simplified_path" for e in self.events):
            notes["rrt"] = "as found, faint under the simplified path"
        self.on_layers(keys, notes)

    def set_stale(self, stale: bool, *, redraw: bool = True) -> None:
        """Fade (or restore) every layer: what is drawn is of a problem that has changed.
        A stale trace stops playing; its points (support states, sharp turns) are hidden
        (``redraw=False``: not shown again, a new trace is about to load)."""
        with self._lock:
            if stale == self.stale:
                return
            self.stale = stale
            if stale:
                self.pause()
            with self.atomic() if self.atomic is not None else contextlib.nullcontext():  # type: ignore[attr-defined]
                for name, handle in self.layers.items():
                    handle.colors = np.array(self._colour(self.layer_colours[name]), np.uint8)
                for kind, colour in zip(TREE_KINDS, (style.TREE, style.TREE_DONE), strict=True):
                    faded = style.faded(style.TREE_DONE)
                    self.tree_lines[kind].colors = np.array(faded if stale else colour, np.uint8)
                if stale:
                    for handle in (self.support, self.sharp, self.avoided):
                        handle.visible = False
                elif redraw and self.steps and self.step >= 0:
                    self.show(self.step)

    def _colour(self, rgb: style.Rgb) -> style.Rgb:
        return style.faded(rgb) if self.stale else rgb

    def clear(self, *, keep_result: bool = False) -> None:
        """Hide every layer (the trace stays loaded); ``keep_result``: not the result's
        path."""
        with self._lock:
            self.pause()
            for name, handle in self.layers.items():
                if not (keep_result and name == "final" and self.result is not None):
                    handle.visible = False
            for handle in (*self.tree_lines.values(), self.support, self.sharp, self.avoided):
                handle.visible = False
            self._tree_drawn = {}
            self._tree_slices = {}
        if self.on_layers is not None and not keep_result:
            self.on_layers(set(), {})

    # ---------------------------------------------------------------- drawing
    def show(self, k: int) -> None:
        """Draw step ``k`` (clipped to the trace)."""
        with self._lock:
            if not self.steps or self._stop.is_set():
                return
            k = int(min(max(k, 0), self.n_steps - 1))
            step = self.steps[k]
            frame = frame_at(self.events, step)
            ctx = self.atomic() if self.atomic is not None else None
            if ctx is not None:
                with ctx:  # type: ignore[attr-defined]
                    self._draw(frame)
            else:
                self._draw(frame)
            self.step = k
        if self.on_step is not None:
            self.on_step(k, self.n_steps, step.label)

    def _set(self, name: str, segments: np.ndarray | None) -> None:
        handle = self.layers[name]
        if segments is None or len(segments) == 0:
            handle.visible = False
            return
        handle.points = segments
        handle.visible = True

    def _draw(self, f: Frame) -> None:
        def poly(points: np.ndarray | None, z: float, dashed: bool = False) -> np.ndarray | None:
            return None if points is None else style.polyline_segments(points, z, dashed=dashed)

        self._set("initial", poly(f.initial, style.Z_INITIAL))
        self._set("gpmp2", poly(f.gpmp2, style.Z_GPMP2))
        _show_points(self.support, f.gpmp2 if f.gpmp2_support else None, style.Z_GPMP2)
        parts = [style.polyline_segments(p, style.Z_PART) for p in f.parts or []]
        self._set("parts", np.concatenate(parts) if parts else None)
        rrt = [style.polyline_segments(p, style.Z_RRT) for p in f.rrt_paths or []]
        self._set("rrt", np.concatenate(rrt) if rrt else None)
        self._fade_raw(f.raw_faint)
        self._set("spliced", poly(f.spliced, style.Z_SPLICED, dashed=True))
        self._set("smoothing", poly(f.smoothing, style.Z_SMOOTHING))
        self._draw_final(f.final)
        _show_points(self.sharp, f.sharp, style.Z_SHARP)
        if f.avoided_radius > 0:
            self.avoided.point_size = 2.0 * f.avoided_radius  # the disk the route keeps out of
        _show_points(self.avoided, f.avoided, style.Z_AVOIDED)
        self._draw_trees(f)

    def _fade_raw(self, faint: bool) -> None:
        """The RRT path faint (the raw path under its simplified one) or in full; sent only
        when that changes."""
        colour = style.faded(style.RRT, 0.45) if faint else style.RRT
        if self.layer_colours["rrt"] != colour:
            self.layer_colours["rrt"] = colour
            self.layers["rrt"].colors = np.array(self._colour(colour), np.uint8)

    def _draw_final(self, final: np.ndarray | None) -> None:
        """The final path once the replay reached it, else the result's path, faint (the
        same points: a colour change, not a second path sent)."""
        handle = self.layers["final"]
        points = final if final is not None else self.result
        self._set("final", None if points is None
                  else style.polyline_segments(points, style.Z_FINAL))  # fmt: skip
        rgb = style.FINAL if final is not None else style.faded(style.FINAL, 0.5)
        handle.colors = np.array(self._colour(rgb), np.uint8)

    def _kept(self, i: int) -> np.ndarray:
        """The child vertices of tree ``events[i]`` whose edges are drawn (every k-th edge,
        in insertion order)."""
        kept = self._tree_kept.get(i)
        if kept is None:
            parents = np.asarray(self.events[i].parents, dtype=np.int64).reshape(-1)  # type: ignore[attr-defined]
            kept = np.flatnonzero(parents >= 0)[:: self._tree_strides.get(i, 1)]
            self._tree_kept[i] = kept
        return kept

    def _draw_trees(self, f: Frame) -> None:
        """Every tree of the frame in two line sets (growing, done), each sent only when
        what it shows changed."""
        sets: dict[str, list[tuple[int, int]]] = {kind: [] for kind in TREE_KINDS}
        for i, (count, part) in sorted((f.trees or {}).items()):
            kind = "done" if part in (f.solved_parts or ()) else "growing"
            sets[kind].append((i, count))
        for kind, shown in sets.items():
            handle = self.tree_lines[kind]
            key = tuple(shown)
            if self._tree_drawn.get(kind) == key:
                continue
            self._tree_drawn[kind] = key
            for i in [i for i, (k, _, _) in self._tree_slices.items() if k == kind]:
                del self._tree_slices[i]
            segments, at = [], 0
            for i, count in shown:
                e = self.events[i]
                kids = self._kept(i)
                kids = kids[kids < count]
                v = np.asarray(e.vertices, dtype=np.float32).reshape(-1, 2)  # type: ignore[attr-defined]
                par = np.asarray(e.parents, dtype=np.int64).reshape(-1)  # type: ignore[attr-defined]
                seg = np.empty((len(kids), 2, 3), dtype=np.float32)
                seg[:, 0, :2] = v[par[kids]]
                seg[:, 1, :2] = v[kids]
                seg[:, :, 2] = style.Z_TREE
                segments.append(seg)
                self._tree_slices[i] = (kind, at, at + len(seg))
                at += len(seg)
            if not at:
                handle.visible = False
                continue
            handle.points = np.concatenate(segments)
            handle.visible = True

    def tree_edge_count(self, event_index: int) -> int:
        """Edges currently drawn for the tree of ``events[event_index]`` (0 if hidden)."""
        return len(self.tree_points(event_index))

    def tree_points(self, event_index: int) -> np.ndarray:
        """The segments drawn for a tree, ``(E, 2, 3)``."""
        where = self._tree_slices.get(event_index)
        if where is None or not self.tree_lines[where[0]].visible:
            return np.zeros((0, 2, 3))
        kind, a, b = where
        return np.asarray(self.tree_lines[kind].points)[a:b]

    def tree_segments_drawn(self) -> int:
        """Tree edges drawn now, every tree together."""
        return sum(len(np.asarray(h.points)) for h in self.tree_lines.values() if h.visible)

    # ---------------------------------------------------------------- playback
    def play(self) -> None:
        if not self.steps:
            return
        if self.step >= self.n_steps - 1:
            self.show(0)
        self._playing.set()
        if self._thread is None or not self._thread.is_alive():
            self._stop.clear()
            self._thread = threading.Thread(target=self._run, name="trace-player", daemon=True)
            self._thread.start()

    def pause(self) -> None:
        self._playing.clear()

    def close(self) -> None:
        self._stop.set()
        self._playing.set()  # wake the thread so it sees the stop
        if self._thread is not None:
            self._thread.join(timeout=2.0)

    def _run(self) -> None:
        while not self._stop.is_set():
            if not self._playing.wait(timeout=0.5):
                continue
            if self._stop.is_set():
                return
            with self._lock:
                if self.step >= self.n_steps - 1:
                    self._playing.clear()
                    if self.on_step is not None:
                        self.on_step(self.step, self.n_steps, self.steps[self.step].label)
                    continue
                self.show(self.step + 1)
            self._stop.wait(1.0 / max(self.speed, 0.1))
