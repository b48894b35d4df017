"""One browser tab's session: its own maze, start, goal, plans and views.

All edits arrive through :meth:`Session.post` and run in order on the session's own worker
thread, so pointer events never block viser's event loop and two gestures never interleave.
The direct methods (``paint_at``, ``fill_rect``, ``plan``...) are what that worker calls and
what the tests drive. Planning goes through the shared :class:`app.jobs.JobPool`.

The session keeps that queue, the problem (maze, start, goal) and the wiring: the maze
editor (``editor``) and drawing (``draw_ctl``), planning (``plan_ctl``), comparisons
(``compare_ctl``), sailing (``sail_ctl``) and the draft (``drafts``) each have their own
module; the panel (``tabs``) asks for what the user does through the actions of
``app.scene.actions``, which the session implements at the end of this class.
"""

from __future__ import annotations

import logging
import queue
import threading
import time
from collections.abc import Callable
from concurrent.futures import Future
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import viser

from planner.core.result import PlanResult
from planner.usv import MissionResult
from planner.world.charts import ChartError
from planner.world.generate import generate
from planner.world.grid_checks import clearance_at
from planner.world.maze import Maze, MazeError

from . import camera, style
from .actions import MazeInfo
from .boat import BoatView, SailOptions
from .chart_ctl import ChartController
from .chart_view import ChartView
from .charts import ChartRef, ChartSource, list_charts, parse_bbox
from .compare import CompareView, Run
from .compare_ctl import CompareController, CompareRun
from .download import download_path, writable
from .drafts import Draft, DraftKeeper, DraftStore
from .draw_ctl import DrawController
from .editor import EditorState, MazeEditor
from .layers import PATH_ONLY, Layers
from .library import BundledLibrary, MazeLibrary, parse_upload, spread_endpoints
from .markers import Endpoint
from .maze_view import MazeView
from .plan_ctl import PlanController, PlanForm, PlanPool
from .sail_ctl import SailController
from .tabs import Panel
from .trace_player import TracePlayer

log = logging.getLogger(__name__)

XY = tuple[float, float]
MAX_LOADS = 10  # loads Undo can take back


@dataclass(frozen=True)
class Loaded:
    """A maze as it was shown when another was loaded: Undo brings it back."""

    editor: EditorState
    name: str
    origin: Any
    start: XY
    goal: XY
    robot_radius: float  # the Plan form's
    maze_radius: float | None  # the one the maze declared
    chart: ChartRef | None = None  # the chart window it was the raster of


class Session:
    """The state and views of one client. ``client`` is a ``viser.ClientHandle``."""

    def __init__(
        self,
        client: viser.ClientHandle,
        pool: PlanPool,
        maze: Maze,
        *,
        library: MazeLibrary | None = None,
        plan_on_connect: bool = True,
        live: bool = True,
        drafts: DraftStore | None = None,
        charts: Callable[[], list[ChartSource]] = list_charts,
    ) -> None:
        self.client = client
        self.library: MazeLibrary = library or BundledLibrary()
        self.lock = threading.RLock()
        self.closed = False
        self.editor = MazeEditor(maze.blocked, maze.resolution)
        self.maze_name = maze.name
        self.origin = maze.origin  # geo-reference for the download button's exports
        self.start: XY = (0.0, 0.0)
        self.goal: XY = (0.0, 0.0)
        self.maze_radius: float | None = None  # the robot radius the loaded maze declares
        self._connected = False  # the first maze (on connect) changes no radius the user set
        self._queue: queue.Queue[tuple[Callable[..., Any], tuple, dict] | None] = queue.Queue()
        self._pending = 0  # posted calls not yet run (and their texture refresh not done)
        self._idle = threading.Condition()
        self._worker = threading.Thread(
            target=self._work, name=f"session-{client.client_id}", daemon=True
        )

        scene = client.scene
        self.ui = Panel(client.gui, self, names=self.library.names(), atomic=client.atomic,
                        charts=charts())
        self._flush()  # the panel (saying "loading the maze...") first, before the tiles
        # the legend's layers: their group frames come before anything drawn under them
        self.layers = Layers(scene, on_change=lambda: self.ui.show_legend(self.layers.entries()))
        self.view = MazeView(
            scene, camera=self._camera_position, on_click=lambda xy: self.post(self.click, xy),
            on_stroke=lambda phase, xy: self.post(self.stroke, phase, xy),
            on_rect=lambda phase, a, b: self.post(self.rect_gesture, phase, a, b),
        )
        self.player = TracePlayer(
            scene, client.atomic,
            on_step=lambda k, n, label: self.ui.show_step(k, n, label,
                                                          playing=self.player.playing),
            on_layers=lambda keys, notes: self.layers.show("trace", keys, notes),
            flush=self._flush,
        )
        self.compare_view = CompareView(
            scene, on_layers=lambda keys: self.layers.show("compare", keys))
        self.boat = BoatView(scene, on_progress=lambda *a: self.sailing.progress(*a),
                             on_layers=lambda keys: self.layers.show("sail", keys))
        self.plans = PlanController(self, pool, self.ui, player=self.player,
                                    compare_view=self.compare_view, boat=self.boat, live=live,
                                    held=lambda: self.sailing.boat_sailing)  # fmt: skip
        self.comparing = CompareController(self, self.plans, self.ui, player=self.player,
                                           compare_view=self.compare_view, boat=self.boat)
        self.sailing = SailController(self, self.plans, self.ui, boat=self.boat,
                                      player=self.player, compare_view=self.compare_view,
                                      camera=lambda: client.camera)  # fmt: skip
        # loads Undo can take back (the maze before each, with its own edits and history),
        # newest last, and those Redo can load again
        self._loads: list[Loaded] = []
        self._unloads: list[Loaded] = []
        self.drawing = DrawController(self, self.editor, self.view, self.ui, plans=self.plans,
                                      sailing=self.sailing,
                                      drafts_changed=lambda: self.drafts.changed(),
                                      loads=self._load_history, step_load=self._step_load,
                                      edited=self._unloads.clear)  # fmt: skip
        # a chart as the world (not for navigation): its picture over the raster's tiles
        self.charts = ChartController(
            self, ChartView(scene), self.ui,
            layers=lambda keys: self.layers.show("chart", keys),
            hide_maze=lambda hidden: self.view.set_cells_visible(not hidden), listing=charts)
        self.plans.annotate = self.charts.annotate
        self.markers = {
            name: Endpoint(
                scene, name, colour, validate=self.endpoint_problem,
                on_moved=self._endpoint_moved, on_refused=self._endpoint_refused,
            )
            for name, colour in (("start", style.START), ("goal", style.GOAL))
        }
        self._worker.start()
        # a reload of the same browser opens on its draft (app.scene.drafts)
        self.drafts = DraftKeeper(drafts, snapshot=self._draft_snapshot, post=self.post,
                                  notify=self.notify)  # fmt: skip
        # what the maze line says of a restored draft
        draft, self.restored = self.drafts.find(client)
        self._load_first(draft, maze, plan=plan_on_connect)
        if draft is not None:
            self.editor.edited = draft.edited
            self.ui.maze_edited(self.maze_info())
        # the panel and the maze are drawn: the page around the scene lifts its loading cover
        self.ui.scene_ready()

    # ---------------------------------------------------------------- plumbing
    def post(self, fn: Callable[..., Any], *args: Any, **kwargs: Any) -> None:
        """Run ``fn(*args, **kwargs)`` on this session's worker, after everything posted
        before."""
        if not self.closed:
            with self._idle:
                self._pending += 1
            self._queue.put((fn, args, kwargs))

    def wait_idle(self, timeout: float = 10.0) -> bool:
        """Block until every posted call has run (for tests and shutdown)."""
        with self._idle:
            return self._idle.wait_for(lambda: self._pending == 0, timeout)

    def _work(self) -> None:
        """Run posted calls; a burst of queued edits shares one texture refresh."""
        while True:
            item = self._queue.get()
            done = 0
            self.drawing.deferred = True
            while item is not None:
                fn, args, kwargs = item
                done += 1
                try:
                    fn(*args, **kwargs)
                except Exception:  # a bad gesture must not kill the session
                    log.exception("session %s: %s failed", self.client.client_id, fn.__name__)
                try:
                    item = self._queue.get_nowait()
                except queue.Empty:
                    break
            self.drawing.deferred = False
            try:
                self.flush()
            except Exception:
                log.exception("texture refresh failed")
            with self._idle:
                self._pending -= done
                self._idle.notify_all()
            if item is None:
                return

    def close(self) -> None:
        """Stop threads; pending plan results are dropped."""
        with self.lock:
            self.closed = True
            self.ui.close()
            self.plans.close()
            unsaved = self.drafts.stop()
        self._queue.put(None)
        if unsaved:  # an edit's draft not yet written: now, before the tab's state goes
            self.drafts.save()
        self.player.close()
        self.boat.stop()
        self._worker.join(timeout=2.0)

    def _camera_position(self) -> np.ndarray | None:
        try:
            pos = np.asarray(self.client.camera.position, dtype=float)
        except Exception:  # no camera message yet
            return None
        return pos if pos.shape == (3,) and np.any(pos != 0) else None

    def _flush(self) -> None:
        """Send what is queued for this tab now."""
        try:
            self.client.flush()
        except Exception:  # the tab went away
            log.debug("flush not delivered", exc_info=True)

    def notify(self, title: str, body: str, *, error: bool = False) -> None:
        log.info("session %s: %s: %s", self.client.client_id, title, body)
        try:
            self.client.add_notification(
                title, body, color="red" if error else "blue", auto_close_seconds=6.0
            )
        except Exception:  # the tab went away
            log.debug("notification not delivered", exc_info=True)

    # ---------------------------------------------------------------- the editor's state
    @property
    def grid(self) -> np.ndarray:
        return self.editor.grid

    @property
    def resolution(self) -> float:
        return self.editor.resolution

    @property
    def walls(self) -> int:
        return self.editor.walls

    @property
    def edited(self) -> bool:
        return self.editor.edited

    @property
    def brush(self) -> int:
        return self.editor.brush

    @brush.setter
    def brush(self, cells: int) -> None:
        self.editor.brush = int(cells)

    @property
    def wall_mode(self) -> bool:
        return self.editor.wall_mode

    @wall_mode.setter
    def wall_mode(self, wall: bool) -> None:
        self.editor.wall_mode = bool(wall)

    # ---------------------------------------------------------------- the planner's state
    @property
    def pool(self) -> PlanPool:
        return self.plans.pool

    @pool.setter
    def pool(self, pool: PlanPool) -> None:
        self.plans.pool = pool

    @property
    def form(self) -> PlanForm:
        return self.plans.form

    @property
    def result(self) -> PlanResult | None:
        return self.plans.result

    @property
    def stale(self) -> bool:
        return self.plans.stale

    @property
    def live(self) -> bool:
        return self.plans.live

    # ---------------------------------------------------------------- drafts
    def _draft_snapshot(self) -> Draft:
        with self.lock:
            return Draft(replace(self.maze(), origin=self.origin), self.edited, time.time(),
                         self.charts.ref())

    def _load_first(self, draft: Draft | None, maze: Maze, *, plan: bool) -> None:
        """The tab's first maze: its draft (a chart's opened again, picture and all; its
        raster as a plain maze only when the chart cannot be opened any more, said so), else
        ``maze``."""
        if draft is None:
            self.load_maze(maze, plan=plan)
            return
        ends = (draft.maze.start, draft.maze.goal)
        if draft.chart is not None and self.charts.restore(
                draft.chart, None if None in ends else ends, plan=plan):  # type: ignore[arg-type]
            return
        self.load_maze(draft.maze, plan=plan)

    # ---------------------------------------------------------------- the maze
    def maze_info(self) -> MazeInfo:
        """The maze line's facts."""
        h, w = self.grid.shape
        return MazeInfo(self.maze_name, w, h, self.resolution, self.walls, self.edited,
                        self.restored, self.editor.outer_walls, self.wall_mode)  # fmt: skip

    def _show_maze_loaded(self) -> None:
        can_undo, can_redo = self.drawing.can_undo_redo
        self.ui.maze_loaded(self.maze_info(), names=self.library.names(),
                            robot_radius=self.form.robot_radius, brush=self.brush,
                            can_undo=can_undo, can_redo=can_redo,
                            formats=writable(self.origin is not None))  # fmt: skip

    def maze(self) -> Maze:
        """A frozen snapshot of the current grid and problem."""
        with self.lock:
            return Maze(
                blocked=self.grid.copy(), resolution=self.resolution, name=self.maze_name,
                start=self.start, goal=self.goal, robot_radius=self.form.robot_radius,
            )

    @property
    def extent(self) -> tuple[float, float]:
        return self.editor.extent

    def load_maze(self, maze: Maze, *, plan: bool | None = None, undoable: bool = True,
                  fit: bool = True) -> None:
        """Show ``maze`` (its start, goal and robot radius when it has them) and fit the view
        (``fit``); ``plan`` (default: when live re-planning is on) plans it at once. Undo
        (``undoable``) brings back the maze shown before, with its edits and their history.
        A maze the chart controller did not open closes the chart shown."""
        plan = self.live if plan is None else plan
        with self.lock:
            if undoable and self._connected:
                self._loads.append(self._loaded())
                del self._loads[:-MAX_LOADS]
                self._unloads.clear()
            self.plans.invalidate()
            radius_before = self.form.robot_radius
            self.editor.load(maze.blocked, maze.resolution)
            self.maze_name = maze.name
            self.origin = maze.origin
            self.plans.new_maze()
            if maze.robot_radius is not None:
                self.plans.form = replace(self.form, robot_radius=maze.robot_radius)
            self.maze_radius = maze.robot_radius
            self.comparing.compared = {}
            self.sailing.new_maze()
            self.player.set_stale(False)
            self.player.load([])
            self.compare_view.hide()
            self.boat.hide()
            self.charts.maze_loaded(maze)
            with self.client.atomic():
                self.view.show(self.grid, self.resolution)
                start, goal = maze.start, maze.goal
                if start is None or goal is None:
                    try:  # apart, at a radius that fits the maze's doors
                        start, goal, radius = spread_endpoints(
                            self.grid, self.resolution, self.form.robot_radius
                        )
                        self.plans.form = replace(self.form, robot_radius=radius)
                    except ValueError:
                        start, goal = (0.0, 0.0), self.extent
                self.start, self.goal = tuple(start), tuple(goal)  # type: ignore[assignment]
                self._place_markers()
                self.boat.set_scale(max(self.extent))
            if fit:
                self.fit_camera()
            self._show_maze_loaded()
            self.ui.set_status(f"{maze.name}: " + ("planning..." if plan else "press Plan"),
                               "info")  # fmt: skip
            if self.form.robot_radius != radius_before and self._connected:
                why = (f"{maze.name} sets the robot radius to" if maze.robot_radius is not None
                       else f"{maze.name} brings no start and goal: they were placed apart "
                       "at a robot radius that fits its doors,")
                self.notify("Robot radius changed",
                            f"{why} {self.form.robot_radius:.3g} m "
                            f"(was {radius_before:.3g} m)")  # fmt: skip
        first, self._connected = not self._connected, True
        if not first:
            self.restored = None  # a maze loaded by hand is no longer the restored draft
            self.drafts.changed()
        if plan:  # the tab's first plan replays its trace; a later load draws the path at once
            self.plans.changed_at = time.monotonic()
            self.plan(live=not first)

    # ---------------------------------------------------------------- undoing a load
    def _loaded(self) -> Loaded:
        """The maze shown now, as Undo after a load brings it back."""
        return Loaded(self.editor.snapshot(), self.maze_name, self.origin, self.start,
                      self.goal, self.form.robot_radius, self.maze_radius,
                      self.charts.ref())  # fmt: skip

    def _load_history(self) -> tuple[bool, bool]:
        return bool(self._loads), bool(self._unloads)

    def _step_load(self, redo: bool) -> bool:
        """Undo a load (the maze before it back, edits and history too) or redo it; ``False``
        if there is none."""
        with self.lock:
            source, target = (self._unloads, self._loads) if redo else (self._loads,
                                                                        self._unloads)
            if not source:
                return False
            back = source.pop()
            target.append(self._loaded())
            gone = self.maze_name
            if back.chart is None or not self.charts.restore(back.chart,
                                                             (back.start, back.goal)):
                maze = Maze(blocked=back.editor.grid, resolution=back.editor.resolution,
                            name=back.name, start=back.start, goal=back.goal,
                            robot_radius=back.robot_radius, origin=back.origin)  # fmt: skip
                self.load_maze(maze, undoable=False)
                self.editor.restore(back.editor)
            self.maze_radius = back.maze_radius
            self._show_maze_loaded()
            if not self.live:
                word = "redo" if redo else "undo"
                self.ui.set_status(f"{word}: {back.name} back (instead of {gone}); press Plan",
                                   "info")  # fmt: skip
            return True

    def _place_markers(self) -> None:
        size = max(self.form.robot_radius, 0.018 * max(self.extent))
        for name, xy in (("start", self.start), ("goal", self.goal)):
            self.markers[name].place(xy, size=size, limits=self.extent)

    def fit_camera(self) -> None:
        """Top-down view of the whole maze, north up, left of the GUI panel and clear of the
        notifications on wide screens."""
        cam = self.client.camera
        camera.place(cam, camera.overview(self.extent, *camera.lens(cam), camera.width_px(cam)))

    # ---------------------------------------------------------------- drawing
    # the direct calls of pointer gestures, Clear all, undo and redo (``DrawController``)
    def flush(self) -> None:
        """Re-encode the texture tiles that edits touched since the last flush."""
        self.drawing.flush()

    def maze_cell(self, xy: XY) -> tuple[np.ndarray, np.ndarray]:
        """Text ``(row, col)`` of the cell holding world point ``xy``."""
        return self.editor.cell(xy)

    def paint_cells(self, rows: slice, cols: slice, wall: bool) -> int:
        return self.drawing.paint_cells(rows, cols, wall)

    def paint_at(self, xy: XY, wall: bool | None = None, brush: int | None = None) -> int:
        return self.drawing.paint_at(xy, wall, brush)

    def click(self, xy: XY) -> int:
        """Paint (or erase) under a click; on a chart, show where it is instead."""
        if self.charts.active:
            self.charts.click(xy)
            return 0
        return self.drawing.click(xy)

    def stroke(self, phase: str, xy: XY) -> int:
        return 0 if self.charts.active else self.drawing.stroke(phase, xy)

    def fill_rect(self, a: XY, b: XY, wall: bool | None = None) -> int:
        return self.drawing.fill_rect(a, b, wall)

    def rect_gesture(self, phase: str, a: XY, b: XY) -> None:
        if not self.charts.active:
            self.drawing.rect_gesture(phase, a, b)

    def clear_all(self) -> int:
        """Erase every wall; on a chart, nothing (its raster is the chart's), said so."""
        if self.charts.active:
            self.notify("Nothing cleared", "a chart's raster comes from the chart and is not "
                        "painted: load a maze to paint or clear walls", error=True)
            return 0
        return self.drawing.clear_all()

    def edit_done(self, why: str) -> bool:
        return self.drawing.edit_done(why)

    def undo(self) -> bool:
        return self.drawing.undo()

    def redo(self) -> bool:
        return self.drawing.redo()

    # ---------------------------------------------------------------- the library
    def generate(self, kind: str, seed: int, size: int) -> Maze | None:
        """Show a new seeded maze from :func:`planner.world.generate.generate`."""
        try:
            maze = generate(kind, seed=int(seed), size=int(size))
        except ValueError as exc:
            self.notify("Cannot generate", str(exc), error=True)
            return None
        self.load_maze(maze)
        return maze

    def load_named(self, name: str, *, plan: bool | None = None) -> Maze | None:
        try:
            maze = self.library.load(name)
        except (MazeError, OSError) as exc:
            self.notify("Cannot load maze", str(exc), error=True)
            return None
        self.load_maze(maze, plan=plan)
        return maze

    def upload(self, filename: str, content: bytes) -> Maze | None:
        """Load an uploaded maze file (JSON, Moving AI ``.map``, PNG); a file that cannot be
        read is a red notification naming its problem, never an exception of the handler."""
        try:
            maze = parse_upload(filename, content)
        except MazeError as exc:
            self.notify("Cannot read the maze file", str(exc), error=True)
            return None
        except Exception:  # a defect of the parser: the user still hears of it
            log.exception("session %s: upload of %r failed", self.client.client_id, filename)
            self.notify("Cannot read the maze file",
                        "it could not be loaded (the error is logged on the server)",
                        error=True)
            return None
        self.load_maze(maze)
        return maze

    def save(self, name: str) -> bool:
        name = name.strip()
        if not name:
            self.notify("Cannot save", "give the maze a name first", error=True)
            return False
        try:
            message = self.library.save(replace(self.maze(), name=name), name)
        except Exception as exc:  # the store's own validation (name, size, quota)
            self.notify("Cannot save", str(exc), error=True)
            return False
        self.maze_name = name
        self.notify("Maze saved", message)
        self._show_maze_loaded()
        return True

    # ---------------------------------------------------------------- start and goal
    def endpoint_problem(self, xy: XY) -> str | None:
        """Why ``xy`` cannot be a start or goal (``None`` if it can); on a chart, in the
        chart's words (on land, too shallow for the draft...)."""
        if self.charts.active:
            return self.charts.endpoint_problem(xy)
        w, h = self.extent
        if not (0 <= xy[0] <= w and 0 <= xy[1] <= h):
            return "outside the map"
        clearance = clearance_at(self.grid, self.resolution, xy)
        if clearance <= 0:
            return "inside a wall"
        if clearance < self.form.robot_radius:
            return (f"{clearance:.1f} m from a wall, closer than the robot radius "
                    f"{self.form.robot_radius:g} m")  # fmt: skip
        return None

    def move_endpoint(self, which: str, xy: XY) -> bool:
        """Drop ``start`` or ``goal`` at ``xy``; a refused drop snaps back with a notification."""
        return self.markers[which].drop(xy)

    def _endpoint_moved(self, which: str, xy: XY) -> None:
        with self.lock:
            setattr(self, which, xy)
            self.changed(f"{which} moved to ({xy[0]:.1f}, {xy[1]:.1f})", done=True)
            self.drafts.changed()
            self.charts.show_readout()

    def _endpoint_refused(self, which: str, xy: XY, reason: str) -> None:
        self.ui.set_status(f"{which} refused at ({xy[0]:.1f}, {xy[1]:.1f}): {reason}", "error")
        message = self.charts.refusal(which, xy) or f"({xy[0]:.1f}, {xy[1]:.1f}) is {reason}"
        self.notify(f"{which.capitalize()} refused", message, error=True)

    def set_form(self, **changes: Any) -> None:
        """New Plan form fields; a robot radius while a chart is open is the vessel's: the
        chart's window is opened again for it (``ChartController.set_radius``)."""
        with self.lock:
            before = self.form
            self.plans.form = replace(before, **changes)
            if self.charts.active and self.form.robot_radius != before.robot_radius:
                if not self.charts.set_radius(self.form.robot_radius):  # refused: put back
                    self.plans.form = replace(self.form, robot_radius=before.robot_radius)
                    self.ui.show_radius(before.robot_radius)
                return
            if "robot_radius" in changes:
                self._place_markers()
            if self.form.robot_radius != before.robot_radius:
                self.changed(f"robot radius {self.form.robot_radius:g} m")
                self.drafts.changed()

    # ---------------------------------------------------------------- planning
    def problem_error(self) -> str | None:
        """Why the start or goal cannot be planned from (``None``: they can); on a chart, the
        chart's whole message (with the nearest navigable water)."""
        for name in ("start", "goal"):
            if self.charts.active:
                message = self.charts.refusal(name, getattr(self, name))
                if message:
                    return message
                continue
            reason = self.endpoint_problem(getattr(self, name))
            if reason:
                return f"{name} is {reason}"
        return None

    def changed(self, why: str, *, done: bool = False) -> None:
        """The problem changed: the result shown is stale, and a live session plans again
        (``PlanController.changed``)."""
        self.plans.changed(why, done=done)

    def plan(self, planner: str | None = None, *, live: bool = False) -> Future | None:
        """Plan with the form's settings (``PlanController.plan``)."""
        return self.plans.plan(planner, live=live)

    def set_live(self, on: bool) -> None:
        self.plans.set_live(on)

    def cancel(self) -> None:
        self.plans.cancel()

    def compare(self, planners: tuple[str, ...] | None = None,
                seeds: int | None = None) -> CompareRun | None:
        """Run ``planners`` over ``seeds`` seeds (``CompareController.compare``)."""
        return self.comparing.compare(planners, seeds)

    @property
    def compared(self) -> dict[str, list[Run]]:
        return self.comparing.compared

    # ---------------------------------------------------------------- sailing
    def sail(self, options: SailOptions | None = None, *, animate: bool = True
             ) -> Future[MissionResult | None]:
        """Sail the path shown (``SailController.sail``); the future holds the mission."""
        return self.sailing.sail(options, animate=animate)

    def set_plan_for_hull(self, on: bool) -> None:
        self.sailing.set_plan_for_hull(on)

    @property
    def mission(self) -> MissionResult | None:
        return self.sailing.mission

    # ---------------------------------------------------------------- actions
    # what the panel's tabs ask (app.scene.actions.Actions), from viser's threads: a change
    # of the problem or of the maze waits its turn on the worker; the player, the replay
    # and the choices a later action reads are set at once
    def press_plan(self) -> None:
        self.post(self.plan)

    def press_cancel(self) -> None:
        self.cancel()  # at once, not behind queued gestures

    def turn_live(self, on: bool) -> None:
        self.post(self.set_live, on)

    def open_maze(self, name: str) -> None:
        self.post(self.load_named, name)

    def change_settings(self, by_user: bool, **fields: Any) -> None:
        self.post(self._settings_changed, by_user, fields)

    def _settings_changed(self, by_user: bool, fields: dict[str, Any]) -> None:
        """Plan settings changed; in the browser (``by_user``), a live session plans again."""
        with self.lock:
            self.set_form(**fields)
            if by_user and self.live:
                self.changed("settings changed")

    def open_chart(self, chart_id: str, bbox: str | None, resolution: float | None) -> None:
        self.post(self._open_chart, chart_id, bbox, resolution)

    def _open_chart(self, chart_id: str, bbox: str | None, resolution: float | None) -> None:
        try:
            window = None if bbox is None else parse_bbox(bbox)
        except ChartError as exc:
            self.notify("Cannot open the chart", str(exc), error=True)
            return
        self.ui.set_status(f"opening {chart_id}...", "busy")
        self.charts.open(chart_id, window, resolution)

    def change_vessel(self, *, draft: float, ukc: float, air_draft: float | None) -> None:
        self.post(self.charts.set_vessel, draft=draft, ukc=ukc, air_draft=air_draft)

    def change_radius(self, robot_radius: float) -> None:
        self.post(self.set_form, robot_radius=robot_radius)

    def download(self, fmt: str) -> None:
        self.post(download_path, self, fmt)

    def play_pause(self) -> bool:
        if self.player.playing:
            self.player.pause()
        else:
            self.player.play()
        return self.player.playing

    def set_play_speed(self, steps_per_s: float) -> None:
        self.player.speed = float(steps_per_s)

    def go_to_step(self, k: int) -> bool | None:
        if k == self.player.step:
            return None
        self.player.pause()
        self.player.show(k)
        return self.player.playing

    def skip_to_end(self) -> bool:
        self.player.pause()
        self.player.show(self.player.n_steps - 1)
        return self.player.playing

    def choose_paint(self, wall: bool) -> None:
        self.post(self._set_paint_mode, bool(wall))

    def _set_paint_mode(self, wall: bool) -> None:
        with self.lock:
            self.editor.wall_mode = wall
            self.ui.maze_edited(self.maze_info())  # the header's paint mode

    def choose_brush(self, cells: int) -> None:
        self.post(setattr, self.editor, "brush", int(cells))

    def undo_edit(self) -> None:
        self.post(self.undo)

    def redo_edit(self) -> None:
        self.post(self.redo)

    def clear_walls(self) -> None:
        self.post(self.clear_all)

    def generate_maze(self, kind: str, seed: int, size: int) -> None:
        self.post(self.generate, kind, seed, size)

    def upload_maze(self, filename: str, content: bytes) -> None:
        self.post(self.upload, filename, content)

    def save_maze(self, name: str) -> None:
        self.post(self.save, name)

    def choose_planners(self, keys: tuple[str, ...]) -> None:
        self.comparing.choice = tuple(keys)

    def choose_seeds(self, n: int) -> None:
        self.comparing.seeds = int(n)

    def press_compare(self) -> None:
        self.post(self.compare)

    def set_speedup(self, times: float) -> None:
        self.boat.speedup = float(times)

    def choose_sail_options(self, options: SailOptions) -> None:
        self.sailing.options = options

    def choose_follow(self, on: bool) -> None:
        self.sailing.follow = bool(on)

    def choose_plan_for_hull(self, on: bool) -> None:
        self.post(self.set_plan_for_hull, on)

    def press_sail(self) -> None:
        self.post(self.sail)

    def press_stop(self) -> None:
        self.boat.stop()

    def toggle_layer(self, key: str) -> None:
        self.layers.toggle(key)

    def show_path_only(self) -> None:
        self.layers.only(PATH_ONLY)
        if self.player.n_steps:
            self.skip_to_end()  # the Watch tab hears of it from the player

    def show_all_layers(self) -> None:
        self.layers.show_all()
