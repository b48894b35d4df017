"""Planning in a session: the Plan form, the result shown and whether it is stale, live
re-planning (a change stales the result and, after a debounce, plans again; a newer change
drops an older plan's result) and the jobs sent to the shared pool, each with the World
edits since the job before so a worker holding that World updates it."""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Callable
from concurrent.futures import Future
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Protocol

import numpy as np

from app.jobs import PlanJob, QueueFull
from app.settings import PLAN_GRACE_S as SERVER_PLAN_GRACE_S
from planner.core.errors import PlanError
from planner.core.params import PlanParams
from planner.core.planners import SPECS, TITLES
from planner.core.result import PlanResult
from planner.world.maze import Maze
from planner.world.sdf import maze_key
from planner.world.world import edits_between

if TYPE_CHECKING:
    from .boat import BoatView
    from .compare import CompareView
    from .trace_player import TracePlayer
    from .views import Host, PlanPanel

log = logging.getLogger(__name__)

PLAN_GRACE_S = SERVER_PLAN_GRACE_S  # a worker's hard timeout beyond the plan's time limit
LIVE_DEBOUNCE_S = 0.1  # live re-planning waits this long after the last change
# a windowed World update costs about a sixth of a build (500 x 500: ~8 ms vs ~50 ms), so
# a change of more rectangles than this is sent as a new maze
MAX_WORLD_EDITS = 6


class PlanPool(Protocol):
    def submit_plan(self, job: PlanJob, timeout: float | None = None) -> Future: ...


_PLAN = PlanParams()  # the form's defaults are the engine's (planner.core.params)


@dataclass(frozen=True)
class PlanForm:
    """The Plan panel's choices. ``safety_margin`` and ``turning_radius`` ``None`` let the
    planner pick them."""

    planner: str = _PLAN.planner
    init: str = _PLAN.init
    step: float = _PLAN.rrt.step
    seed: int = _PLAN.seed
    robot_radius: float = _PLAN.robot_radius
    safety_margin: float | None = None
    turning_radius: float | None = None
    n_support: int = _PLAN.n_support
    time_limit_s: float = _PLAN.time_limit_s
    detour_rounds: int = _PLAN.detour_rounds
    final_pass: bool = _PLAN.final_pass

    def params(self, planner: str | None = None, seed: int | None = None) -> PlanParams:
        """The engine's parameters; ``planner``: another planner than the form's (a
        Compare key)."""
        base = PlanParams()
        return replace(
            base, planner=planner or self.planner, init=self.init,
            seed=int(self.seed if seed is None else seed),
            robot_radius=float(self.robot_radius), safety_margin=self.safety_margin,
            turning_radius=self.turning_radius,
            n_support=int(self.n_support), time_limit_s=float(self.time_limit_s),
            detour_rounds=int(self.detour_rounds), final_pass=bool(self.final_pass),
            rrt=replace(base.rrt, step=float(self.step)),
        )


def summary(result: PlanResult) -> str:
    """``success: 913 m in 804 ms`` or ``failure: <reason>``."""
    if result.ok:
        m = result.metrics
        return f"success: {m['path_length_m']:.0f} m in {m.get('total_ms', 0):.0f} ms"
    return f"failure: {result.reason}"


class PlanController:
    """One session's planning. ``held()`` true: changes neither stale the result nor
    re-plan (the sailing boat re-plans round new walls itself). Every method takes the
    host's lock; the done callbacks come from the pool's threads."""

    def __init__(
        self,
        host: Host,
        pool: PlanPool,
        ui: PlanPanel,
        *,
        player: TracePlayer,
        compare_view: CompareView,
        boat: BoatView,
        live: bool = True,
        held: Callable[[], bool] = lambda: False,
    ) -> None:
        self.host = host
        self.pool = pool
        self.ui = ui
        self.player = player
        self.compare_view = compare_view
        self.boat = boat
        self.held = held
        self.form = PlanForm()
        # what the status adds of a result (a chart's vector check: app.scene.chart_ctl)
        self.annotate: Callable[[PlanResult], str] = lambda result: ""
        self.result: PlanResult | None = None
        self.result_params: PlanParams | None = None  # what ``result`` was planned with
        # live re-planning: a change marks the result stale and, after ``debounce_s``
        # without another, plans again; a newer change supersedes (drops) an older plan
        self.live = live
        self.debounce_s = LIVE_DEBOUNCE_S
        self.stale = False
        self.live_latency_ms: float | None = None  # last change -> its plan's result shown
        self.live_timing: dict[str, float] = {}  # where that time went (bench/bench_live_scene)
        self.changed_at: float | None = None  # when the problem last changed
        self.token = 0  # a result of a plan submitted under an older token is dropped
        self.future: Future | None = None  # the newest plan's, while it may still be queued
        self._future_base: tuple | None = None  # the World base its job was sent with
        self._submitted_at = 0.0
        self._timer: threading.Timer | None = None
        self._live_gen = 0
        # the content key and grid of the maze last sent to the planner: the next job carries
        # the rectangles changed since, so a worker holding that World updates it
        self._planned_key: str | None = None
        self._planned_grid: np.ndarray | None = None

    @property
    def pending(self) -> bool:
        """A plan is on its way: debouncing, or its job may still be queued."""
        return self._timer is not None or self.future is not None

    def new_maze(self) -> None:
        """A maze was loaded: no result, and its World is new to the workers."""
        self.result, self.result_params, self.stale = None, None, False
        self._planned_key, self._planned_grid = None, None

    def close(self) -> None:
        with self.host.lock:
            self.token += 1
            if self._timer is not None:
                self._timer.cancel()

    # ---------------------------------------------------------------- jobs
    def _edits_since(self, maze: Maze) -> tuple | None:
        """The maze the last job was sent with, and the rectangles that turn it into
        ``maze`` (a stroke's brush squares merged into a few runs: each rectangle costs the
        worker one windowed World update), for ``planner.world.world.world_for``."""
        if self._planned_key is None or self._planned_grid is None:
            return None
        if self._planned_grid.shape != maze.shape:
            return None
        changed = self._planned_grid != maze.blocked
        runs_ = np.count_nonzero(changed & ~np.pad(changed, ((0, 0), (1, 0)))[:, :-1])
        if runs_ > 40 * MAX_WORLD_EDITS:  # row runs bound the rectangles: not worth merging
            return None
        old = Maze(blocked=self._planned_grid, resolution=maze.resolution)
        edits = edits_between(old, maze)
        if edits is None or len(edits) > MAX_WORLD_EDITS:
            return None  # Clear all, a big undo: a fresh World is cheaper than the updates
        return self._planned_key, edits

    def submit(self, params: PlanParams) -> Future | None:
        """Send the current maze, start and goal with ``params`` to the pool."""
        host = self.host
        maze = host.maze()
        job = PlanJob(maze, host.start, host.goal, params, edits=self._edits_since(maze))
        base = (self._planned_key, self._planned_grid)
        self._planned_key, self._planned_grid = maze_key(maze), maze.blocked
        try:
            future = self.pool.submit_plan(job, timeout=params.time_limit_s + PLAN_GRACE_S)
            self.future, self._future_base = future, base
            return future
        except QueueFull:
            host.notify("Planner busy", "every worker is busy; try again in a moment", error=True)
            self.ui.set_status("planner busy: try again", "error")
            return None

    def _cancel_queued(self) -> None:
        """Drop the newest plan job if no worker took it yet (a running one runs on, its
        result dropped by token). A job that never ran moved no worker's World on, so the
        next job's edits start from its base."""
        future, self.future = self.future, None
        if future is not None and future.cancel():
            self._planned_key, self._planned_grid = self._future_base or (None, None)

    # ---------------------------------------------------------------- live re-planning
    def invalidate(self, why: str | None = None) -> None:
        """Drop what is pending (a debounce timer, a plan's result); with ``why``, the result
        shown is stale: dimmed, and the status says so."""
        with self.host.lock:
            self.token += 1
            self._live_gen += 1  # a live plan posted but not yet run is dropped too
            if self._timer is not None:
                self._timer.cancel()
                self._timer = None
            self._cancel_queued()
            self.ui.set_idle()
            if why is not None and self.player.n_steps:
                self.stale = True
                self.player.set_stale(True)
                self.compare_view.hide()
                self.ui.set_stale(why, pending=self.live)

    def changed(self, why: str, *, done: bool = False) -> None:
        """The problem changed (``why``, for the status): the shown result is stale and,
        when live, a plan follows once nothing else changed for ``debounce_s``; at once
        when the change is ``done`` (a gesture ended: a stroke's pointer up, a drop, an
        undo), behind whatever gestures are already queued (a newer one supersedes it)."""
        host = self.host
        with host.lock:
            if self.held():
                return
            self.invalidate(why)
            if host.closed:
                return
            if not self.live:
                if not self.stale:
                    self.ui.set_status(f"{why}: press Plan", "info")
                return
            self.changed_at = time.monotonic()
            self._live_gen += 1
            if done:
                host.post(self._live_plan, self._live_gen)
            else:
                self._timer = threading.Timer(self.debounce_s, host.post,
                                              args=(self._live_plan, self._live_gen))  # fmt: skip
                self._timer.daemon = True
                self._timer.start()
            if not self.stale:
                self.ui.set_status(f"{why}: planning...", "busy")

    def _live_plan(self, gen: int) -> None:
        with self.host.lock:
            if gen != self._live_gen or self.host.closed or not self.live:
                return  # a newer change is on its way, or live re-planning was turned off
            self._timer = None
            # the stroke's texture first: the user sees the wall before the path, and its
            # encoding does not compete with the worker's plan for the CPU
            self.host.flush()
            self.plan(live=True)

    def set_live(self, on: bool) -> None:
        """Turn live re-planning on (re-planning a stale result at once) or off."""
        with self.host.lock:
            self.live = bool(on)
            if not self.live:
                self.invalidate()
                if self.stale:
                    self.ui.set_stale("the problem changed", pending=False)
            elif self.stale:
                self.changed("live re-planning on")

    def cancel(self) -> None:
        """Stop waiting for the running plan or comparison: its result is dropped (a worker
        may still finish it), what is shown stays as it is, stale if it was."""
        with self.host.lock:
            self.invalidate()
            if self.stale:
                self.ui.set_stale("cancelled", pending=False)
            else:
                self.ui.set_status("cancelled", "info")

    # ---------------------------------------------------------------- planning
    def plan(self, planner: str | None = None, *, live: bool = False) -> Future | None:
        """Plan with the form's settings; a newer plan drops this one's result. The result
        replays in the trace player (``live``: drawn at once, as a re-plan after a change)."""
        host = self.host
        with host.lock:
            problem = host.problem_error()
            if problem:
                self.ui.set_status(f"cannot plan: {problem}", "error")
                if not live:  # a live re-plan says it in the status only, not at every drag
                    host.notify("Cannot plan", problem, error=True)
                return None
            self.invalidate()
            token = self.token
            planner = planner or self.form.planner
            params = self.form.params(planner)
            future = self.submit(params)
            if future is None:
                return None
            note = SPECS[planner].note  # RRT*: it spends the whole time limit
            doing = (f"planning with {TITLES[planner]}"
                     + (f": {note} ({params.time_limit_s:g} s)..." if note else "..."))
            self.ui.set_busy("re-planning..." if live and self.stale else doing,
                             stale=self.stale)  # fmt: skip
            changed_at = self.changed_at if live else None
            self._submitted_at = time.monotonic()
        future.add_done_callback(lambda f: self._planned(f, token, changed_at, params))
        return future

    def _planned(self, future: Future, token: int, changed_at: float | None = None,
                 params: PlanParams | None = None) -> None:
        done_at = time.monotonic()
        host = self.host
        with host.lock:
            if token != self.token or host.closed or future.cancelled():
                return
            self.future = None
            self.ui.set_idle()
            try:
                result: PlanResult = future.result()
            except PlanError as exc:
                self.ui.set_status(f"error: {exc}", "error")
                host.notify("Cannot plan", str(exc), error=True)
                return
            except Exception as exc:
                log.exception("plan failed")
                self.ui.set_status(f"error: {exc}", "error")
                return
            self.compare_view.hide()
            self.boat.hide()
            self.stale = False
            self.player.set_stale(False, redraw=False)
            self.player.load(result.trace.events, scale=max(host.extent),
                             autoplay=changed_at is None,
                             path=result.path if result.ok else None)  # fmt: skip
            text = summary(result) + self.annotate(result)
            if changed_at is not None:
                text += self._live_latency(result, changed_at, done_at)
            self.ui.set_status(text, "ok" if result.ok else "error")
            radius = self.form.robot_radius if params is None else params.robot_radius
            self.ui.show_result(result, f"robot radius {radius:g} m (the Plan form's)")
            self.result_params = params
            self.result = result  # last: whoever sees it sees the panels already updated

    def _live_latency(self, result: PlanResult, changed_at: float, done_at: float) -> str:
        """Time a live re-plan's latency (the change to its result drawn) and its parts;
        what the status line adds."""
        now = time.monotonic()
        self.live_latency_ms = 1000.0 * (now - changed_at)
        self.live_timing = {
            "submit_ms": 1000 * (self._submitted_at - changed_at),
            "pool_ms": 1000 * (done_at - self._submitted_at),
            "plan_ms": float(result.metrics.get("total_ms", float("nan"))),
            "draw_ms": 1000 * (now - done_at), "total_ms": self.live_latency_ms,
            "trace_events": len(result.trace.events),
        }
        # the wall clock of the change and of the drawn result: a browser on the same
        # machine (tests/test_browser.py) splits its latency with them
        log.info("live re-plan: %.0f ms after the change: %.0f to submit, %.0f in the "
                 "pool (plan %.0f), %.0f to draw [wall %.3f -> %.3f]",
                 self.live_latency_ms, 1000 * (self._submitted_at - changed_at),
                 1000 * (done_at - self._submitted_at),
                 result.metrics.get("total_ms", float("nan")), 1000 * (now - done_at),
                 time.time() - (now - changed_at), time.time())
        return f" (re-planned {self.live_latency_ms:.0f} ms after the change)"
