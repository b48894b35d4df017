"""A bounded worker pool for CPU-bound planning, shared by the REST routes and the scene.

Jobs run in worker processes, so a long plan never blocks the event loop or the GIL of the
server, and a crash in native code (gtsam, OMPL) takes down one worker, not the server.

- The queue is bounded: a full pool raises ``QueueFull`` at once (the API answers 503).
- A job may carry a hard ``timeout`` (seconds from the moment a worker takes it): a worker
  that overruns it is killed and replaced, and the job's future raises ``JobTimeoutError``.
- A worker that dies mid-job (segfault, ``os._exit``, OOM kill) is replaced and the future
  raises ``WorkerCrashError``; the other workers and queued jobs are not affected.
- ``abandon(future)`` drops a job nobody waits for any more (its client went away): a queued
  one is cancelled, a running one's worker is killed and replaced within ``POLL_S``.
- Exceptions raised by the job come back as themselves when they pickle (``PlanError`` is
  rebuilt by hand, its constructor takes two arguments), else as ``WorkerError``.

Each worker slot is a thread in the server that owns one process and a pipe to it; the
process imports the engine once at start-up, so requests never pay for gtsam's import.
"""

from __future__ import annotations

import contextlib
import logging
import math
import multiprocessing
import os
import pickle
import queue
import signal
import threading
import time
import traceback
from collections.abc import Callable
from concurrent.futures import Future
from dataclasses import dataclass, field
from multiprocessing.connection import Connection
from pathlib import Path
from typing import TYPE_CHECKING, Any

from planner.usv.run import SimJob, run_simulation

if TYPE_CHECKING:
    import numpy as np

    from planner.charts_mission import ChartPlan
    from planner.core.params import PlanParams
    from planner.core.result import PlanResult
    from planner.world.charts import ChartVessel, ChartWorld
    from planner.world.maze import Maze

log = logging.getLogger(__name__)

_STOP = object()
STARTUP_TIMEOUT_S = 120.0  # a worker's engine import (gtsam, OMPL) on a busy machine
DEFAULT_MAX_MEMORY_MB = 4096  # a worker's address space (its engine alone maps ~0.5 GB)
POLL_S = 0.25  # how often a slot waiting on its worker looks for an abandoned job


class QueueFull(RuntimeError):  # noqa: N818  (public name)
    """All workers are busy and the waiting queue is full."""


class JobTimeoutError(TimeoutError):
    """The job ran past its hard timeout; its worker was killed and replaced."""


class JobAbandonedError(RuntimeError):
    """The job was abandoned while it ran; its worker was killed and replaced."""


class WorkerCrashError(RuntimeError):
    """The worker process died while running the job (it has been replaced)."""


class WorkerError(RuntimeError):
    """The job raised an exception that could not be sent back as itself."""

    def __init__(self, type_name: str, message: str, tb: str = "") -> None:
        super().__init__(f"{type_name}: {message}")
        self.type_name = type_name
        self.message = message
        self.traceback = tb


@dataclass(frozen=True)
class PlanJob:
    """One planning problem, picklable for a worker."""

    maze: Maze
    start: tuple[float, float]
    goal: tuple[float, float]
    params: PlanParams
    # the content key of the maze this one was edited from, and the painted rectangles
    # since (``planner.world.world.world_for``): a worker that has its World updates it
    edits: tuple | None = None
    # re-planning under way: an earlier path towards the goal (``plan(..., warm_path=)``)
    warm_path: tuple[tuple[float, float], ...] | None = None


# ----------------------------------------------------------------------------- job bodies
ENGINE_FAILURE = "internal planner error (logged on the server)"
SIM_FAILURE = "internal simulator error (logged on the server)"


def _engine_failure(job: PlanJob, t0: float) -> PlanResult:
    """The ``failure`` answer for an engine exception: logged with its traceback here, and
    answered with a generic reason (an internal message does not belong in a response)."""
    import numpy as np

    from planner.core.result import PlanResult
    from planner.core.trace import Trace

    log.exception(
        "the engine raised on a plan: %s maze %r (%d x %d, %g m), start %s, goal %s, %r",
        job.params.planner, job.maze.name, job.maze.width, job.maze.height,
        job.maze.resolution, job.start, job.goal, job.params,
    )
    metrics = {"planner": job.params.planner, "success": False, "engine_error": True,
               "total_ms": (time.perf_counter() - t0) * 1e3}
    return PlanResult("failure", ENGINE_FAILURE, np.zeros((0, 2)), metrics, Trace(enabled=False))


def out_of_memory(field: str = "maze") -> Exception:
    """The ``BudgetError`` for a job that ran out of its worker's memory."""
    from planner.core.errors import BudgetError

    return BudgetError(field, "the problem needs more memory than a planner worker may use: "
                       "use a smaller map, a coarser resolution or a smaller robot radius")


def run_plan(job: PlanJob) -> PlanResult:
    """Plan in this process (what a worker runs for ``submit_plan``).

    A ``PlanError`` (bad input the engine found) goes back to the caller; any other
    exception is an engine defect: logged, and a ``failure`` with ``ENGINE_FAILURE``.
    """
    import numpy as np

    from planner.core.errors import PlanError
    from planner.pipeline import plan

    t0 = time.perf_counter()
    try:
        warm = None if job.warm_path is None else np.asarray(job.warm_path, dtype=float)
        return plan(job.maze, np.asarray(job.start), np.asarray(job.goal), job.params,
                    warm_path=warm, since=job.edits)
    except PlanError:
        raise
    except MemoryError as exc:
        raise out_of_memory() from exc
    except Exception:  # noqa: BLE001  (a defect must not reach the client as a 500)
        return _engine_failure(job, t0)


def simulate_to_dict(job: SimJob, plan_fn: Callable[[Any], PlanResult] | None = None) -> dict:
    """``planner.usv.run.run_simulation`` as plain JSON data (built in the worker, not in the
    server), planning with ``plan_fn`` (default :func:`run_plan`).

    As in ``run_plan``, an exception other than ``PlanError`` is logged and answered as a
    ``failure`` with the generic ``SIM_FAILURE``."""
    from planner.core.errors import PlanError

    try:
        return run_simulation(job, plan_fn or run_plan).to_dict()
    except PlanError:
        raise
    except Exception:  # noqa: BLE001
        log.exception("the simulator raised: %r", job.settings)
        return {"status": "failure", "reason": SIM_FAILURE, "path": [], "plan": None,
                "mission": None}


def export_file(fmt_name: str, maze: Maze, path: Any, robot_radius: float, origin: Any,
                sailed: Any, sailed_times: Any, name: str | None) -> tuple[bytes | str, str]:
    """``POST /api/export``'s heavy half: check the path free for ``robot_radius`` (raises
    ``ValueError`` if it is not), thin it and render the file; ``(content, mission name)``."""
    from planner import export

    try:
        data = export.mission_data(maze, path, robot_radius, origin=origin, sailed=sailed,
                                   sailed_times=sailed_times, name=name)
        return export.render(export.format_named(fmt_name), data), data.name
    except MemoryError as exc:
        raise out_of_memory() from exc


# ----------------------------------------------------------------------------- charts
@dataclass(frozen=True)
class ChartJob:
    """A chart window for a worker: the chart's file, the window (``bbox`` ``(lon_min,
    lat_min, lon_max, lat_max)``, ``None``: the whole chart; ``resolution`` m per cell) and
    the vessel whose hazards it keeps."""

    path: str
    bbox: tuple[float, float, float, float] | None
    resolution: float
    preset: str  # the boat preset (planner.usv.VESSELS) whose draft, air draft, radius...
    vessel: tuple[tuple[str, Any], ...] = ()  # ...the request replaces (chart_vessel's kwargs)

    def chart_vessel(self) -> ChartVessel:
        from planner.charts_mission import chart_vessel

        return chart_vessel(self.preset, **dict(self.vessel))


@dataclass(frozen=True)
class ChartPlanJob:
    """A plan on a chart: ``start`` and ``goal`` as ``[lat, lon]`` (``frame`` ``geo``) or in
    metres of the window's frame (``local``: a nav2 map's only frame)."""

    chart: ChartJob
    start: tuple[float, float]
    goal: tuple[float, float]
    params: PlanParams
    frame: str = "geo"


def size_window(chart: ChartJob, radius: float) -> None:
    """Before the chart is read: a ``PlanError`` at ``bbox`` for a malformed window, at
    ``robot_radius`` when the radius does not fit it or reaches over the budget's cells (the
    window's own cells are not capped: its corridor's are, ``budget.check_chart_window``)."""
    from planner.core.errors import PlanError
    from planner.world import budget
    from planner.world.charts import ChartError
    from planner.world.charts.frame import Window

    if chart.bbox is None:  # the whole chart: sized by load_chart once its bounds are read
        return
    try:
        window = Window.of(chart.bbox, chart.resolution)
    except ChartError as exc:
        raise PlanError("bbox", str(exc)) from None
    budget.check_chart_window(window.width, window.height, chart.resolution, radius)


def chart_world(chart: ChartJob) -> ChartWorld:
    """The window, sized (:func:`size_window`), then loaded or from this worker's cache
    (``planner.chart_worlds``). A stored chart was proven readable when it was stored, so
    what fails here is the window (outside the chart, too large at the resolution, no area):
    a ``PlanError`` at ``bbox``; a bad vessel field at that field."""
    from planner.chart_worlds import chart_world as cached
    from planner.core.errors import PlanError
    from planner.world.charts import ChartError

    try:
        vessel = chart.chart_vessel()
    except ChartError as exc:  # the schema's ranges make this unreachable; kept for safety
        raise PlanError("draft", str(exc)) from None
    size_window(chart, vessel.radius)
    try:
        return cached(chart.path, vessel=vessel, bbox=chart.bbox, resolution=chart.resolution)
    except ChartError as exc:
        raise PlanError("bbox", str(exc)) from None
    except MemoryError as exc:
        raise out_of_memory("bbox") from exc


def chart_points(world: ChartWorld, points: Any, frame: str, field: str) -> np.ndarray:
    """``(N, 2)`` points (``[lat, lon]`` for ``geo``) in the window's metres; a
    ``PlanError`` at ``field`` when the chart has no geo-reference (a nav2 map)."""
    import numpy as np

    from planner.core.errors import PlanError
    from planner.world.charts import ChartError

    p = np.asarray(points, dtype=float).reshape(-1, 2)
    if frame != "geo":
        return p
    try:
        return world.to_local(p)
    except ChartError as exc:
        raise PlanError(field, str(exc)) from None


def chart_endpoints(world: ChartWorld, job: ChartPlanJob) -> tuple[tuple, tuple]:
    """Start and goal in the window's metres, each where the vessel can be: else a
    ``PlanError`` at ``start_geo`` / ``goal_geo`` (``start`` / ``goal`` for local points)
    with the library's message (which says how far the nearest navigable water is)."""
    from planner.core.errors import PlanError
    from planner.world.charts import ChartError

    out = []
    for name, point in (("start", job.start), ("goal", job.goal)):
        field = f"{name}_geo" if job.frame == "geo" else name
        local = chart_points(world, point, job.frame, field)[0]
        try:
            world.check_endpoint(local, name)
        except ChartError as exc:
            raise PlanError(field, str(exc)) from None
        out.append((float(local[0]), float(local[1])))
    return out[0], out[1]


def geo_path(world: ChartWorld, path: Any) -> list:
    """``path`` (the window's metres) as ``[lat, lon]`` pairs; empty without a point or a
    geo-reference (a nav2 map)."""
    import numpy as np

    p = np.asarray(path, dtype=float).reshape(-1, 2)
    return world.to_lat_lon(p).round(7).tolist() if world.window is not None and len(p) else []


def chart_answer(world: ChartWorld, path: Any) -> dict:
    """What a chart adds to an answer: ``path_geo`` (:func:`geo_path`), the chart's
    ``provenance`` and the ``notice``."""
    from planner.world.charts import NOT_FOR_NAVIGATION

    return {"path_geo": geo_path(world, path), "provenance": world.provenance,
            "notice": NOT_FOR_NAVIGATION}


def _plan_on(world: ChartWorld, start: tuple, goal: tuple, params: PlanParams) -> ChartPlan:
    from planner.charts_mission import plan_on_chart

    return plan_on_chart(world, start, goal, params=params, frame="local")


def run_chart_plan(job: ChartPlanJob) -> dict:
    """``POST /api/plan`` on a chart, in a worker: the window (cached), the endpoints
    checked, ``plan_on_chart`` (the raster plan, then the check against the vectors); the
    plan's JSON with :func:`chart_answer`'s fields. Errors as in :func:`run_plan`."""
    from planner.core.errors import PlanError

    t0 = time.perf_counter()
    world = chart_world(job.chart)
    start, goal = chart_endpoints(world, job)
    try:
        result = _plan_on(world, start, goal, job.params).result
    except PlanError:
        raise
    except MemoryError as exc:
        raise out_of_memory() from exc
    except Exception:  # noqa: BLE001  (a defect must not reach the client as a 500)
        result = _engine_failure(PlanJob(world.maze, start, goal, job.params), t0)
    return {**result.to_dict(include_trace=job.params.trace), **chart_answer(world, result.path)}


def simulate_chart(job: SimJob, chart: ChartPlanJob) -> dict:
    """``POST /api/simulate`` of a plan on a chart, in a worker: plan as
    :func:`run_chart_plan` does, sail it on the window's raster; the answer adds
    :func:`chart_answer`'s fields for the path and ``sailed_geo``, the boat's track."""
    from dataclasses import replace

    world = chart_world(chart.chart)
    start, goal = chart_endpoints(world, chart)
    params = replace(chart.params, robot_radius=world.radius)

    def plan_fn(problem: PlanJob) -> PlanResult:
        return _plan_on(world, problem.start, problem.goal, problem.params).result

    out = simulate_to_dict(replace(job, plan=PlanJob(world.maze, start, goal, params)), plan_fn)
    sailed = (out.get("mission") or {}).get("real_path") or []
    return {**out, **chart_answer(world, out.get("path") or []),
            "sailed_geo": geo_path(world, sailed)}


UNREADABLE = "chart"  # the PlanError field of a chart file that does not read


def describe_chart_file(path: str, vessel: tuple = ()) -> dict:
    """``planner.chart_worlds.describe_chart`` in a worker (``vessel``: ``chart_vessel``'s
    keywords, for a cell's hazard counts). A ``ChartError`` comes back as a ``PlanError`` at
    :data:`UNREADABLE`: the server never unpickles the chart library's exceptions (which
    would load GDAL into it)."""
    from planner.chart_worlds import describe_chart
    from planner.charts_mission import chart_vessel
    from planner.core.errors import PlanError
    from planner.world.charts import ChartError

    try:
        return describe_chart(path, chart_vessel(**dict(vessel)))
    except ChartError as exc:
        raise PlanError(UNREADABLE, str(exc)) from None
    except MemoryError as exc:
        raise out_of_memory() from exc
    except Exception:  # noqa: BLE001  (a reader's defect on odd bytes: not a 500)
        log.exception("the chart library raised on %s", path)
        raise PlanError(UNREADABLE, f"{Path(path).name} cannot be read (the error is logged "
                        "on the server)") from None


def export_chart_file(fmt_name: str, chart: ChartJob, path: Any, frame: str, sailed: Any,
                      sailed_times: Any, name: str | None) -> tuple[bytes | str, str]:
    """``POST /api/export`` on a chart, in a worker: ``path`` (``[lat, lon]`` for ``geo``,
    else the window's metres) checked and rendered by :func:`export_file` on the window,
    geo-referenced by the chart."""
    world = chart_world(chart)
    local = chart_points(world, path, frame, "path_geo")
    return export_file(fmt_name, world.maze, local, world.radius, world.maze.origin, sailed,
                       sailed_times, name or world.maze.name)


# ----------------------------------------------------------------------------- worker side
def _rss_mb() -> float:
    try:
        with open("/proc/self/statm", encoding="ascii") as f:
            pages = int(f.read().split()[1])
        return pages * os.sysconf("SC_PAGE_SIZE") / 2**20
    except (OSError, ValueError, IndexError):
        return 0.0


def _encode_error(exc: BaseException) -> tuple:
    from planner.core.errors import PlanError

    if isinstance(exc, PlanError):
        return ("plan_error", exc.field, exc.message)
    tb = traceback.format_exc()
    try:
        blob = pickle.dumps(exc)
        pickle.loads(blob)  # some exceptions pickle but cannot be rebuilt
    except Exception:
        blob = None
    return ("error", type(exc).__name__, str(exc), tb, blob)


def limit_memory(max_memory_mb: float | None) -> None:
    """Cap this process's address space (``RLIMIT_AS``) at ``max_memory_mb``: an allocation
    past it raises ``MemoryError`` in the job instead of growing the machine into its OOM
    killer. Never raises the hard limit a parent set."""
    if not max_memory_mb:
        return
    try:
        import resource
    except ImportError:  # not POSIX
        return
    want = int(max_memory_mb * 2**20)
    _, hard = resource.getrlimit(resource.RLIMIT_AS)
    if hard != resource.RLIM_INFINITY:
        want = min(want, hard)
    with contextlib.suppress(ValueError, OSError):
        resource.setrlimit(resource.RLIMIT_AS, (want, hard))


def _out_of_memory(exc: BaseException) -> bool:
    return isinstance(exc, MemoryError) or isinstance(exc.__cause__, MemoryError)


def _worker_main(conn: Connection, max_rss_mb: float, max_memory_mb: float | None = None
                 ) -> None:
    """A worker's loop: receive ``(fn, args)``, send back ``("ok", result)`` or an error.

    The process's memory is capped at ``max_memory_mb`` (``limit_memory``); a job that ran
    out of it retires the worker after answering, as one over ``max_rss_mb`` does."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the server's to handle
    if not logging.getLogger().handlers:  # engine defects are logged here, to the server's stderr
        logging.basicConfig(level=logging.WARNING,
                            format="%(levelname)s %(name)s [worker %(process)d]: %(message)s")
    import planner.pipeline  # noqa: F401  (the heavy imports; preloaded by the fork server)

    with contextlib.suppress(Exception):  # if it fails, simulation jobs will report it
        import planner.usv  # noqa: F401
    with contextlib.suppress(Exception):  # if it fails, the first plan compiles it and says why
        from planner.optimise import kernels

        kernels.preload()  # GPMP2's compiled kernel, before the first plan needs it

    limit_memory(max_memory_mb)
    conn.send(("ready",))
    while True:
        try:
            message = conn.recv()
        except (EOFError, OSError):
            return
        if message is None:
            return
        fn, args = message
        oom = False
        try:
            reply: tuple = ("ok", fn(*args))
        except BaseException as exc:  # noqa: BLE001  (everything goes back to the caller)
            oom = _out_of_memory(exc)
            reply = _encode_error(exc)
        retire = oom or _rss_mb() > max_rss_mb
        try:
            conn.send((*reply, retire) if reply[0] != "ok" else ("ok", reply[1], retire))
        except Exception as exc:  # the result did not pickle
            conn.send(("error", type(exc).__name__, f"unpicklable result: {exc}", "", None, retire))
        if retire:
            return


def _decode(reply: tuple) -> tuple[bool, Any]:
    """``(ok, value_or_exception)`` from a worker's reply (the trailing retire flag removed)."""
    kind = reply[0]
    if kind == "ok":
        return True, reply[1]
    if kind == "plan_error":
        from planner.core.errors import PlanError

        return False, PlanError(reply[1], reply[2])
    _, type_name, message, tb, blob, *_ = reply
    if blob is not None:
        try:
            exc = pickle.loads(blob)
        except Exception:  # its class cannot be imported here
            return False, WorkerError(type_name, message, tb)
        with contextlib.suppress(AttributeError, TypeError):
            exc.__notes__ = [f"raised in a planner worker:\n{tb}"]
        return False, exc
    return False, WorkerError(type_name, message, tb)


# ----------------------------------------------------------------------------- server side
def _context() -> Any:
    """The forkserver context, preloading the engine so a new worker starts in milliseconds.

    The fork server imports gtsam, OMPL and numpy once; workers are forked from it, never
    from the (threaded) server. The preload list only applies if the fork server is not
    already running.
    """
    ctx = multiprocessing.get_context("forkserver")
    ctx.set_forkserver_preload(["__main__", "planner.pipeline", "planner.usv"])
    return ctx


class _Worker:
    """One worker process and the server's end of its pipe."""

    def __init__(self, ctx: Any, max_rss_mb: float, max_memory_mb: float | None = None) -> None:
        self.conn, child = ctx.Pipe(duplex=True)
        self.proc = ctx.Process(
            target=_worker_main, args=(child, max_rss_mb, max_memory_mb), daemon=True,
            name="rrt-gpmp2-worker",
        )
        self.proc.start()
        child.close()
        self.ready = False

    def wait_ready(self, timeout: float) -> None:
        """Block until the process has imported the engine; raises ``WorkerCrashError``."""
        if self.ready:
            return
        try:
            if self.conn.poll(timeout) and self.conn.recv() == ("ready",):
                self.ready = True
                return
        except (EOFError, OSError):
            pass
        self.proc.join(timeout=1)
        raise WorkerCrashError(f"the planner worker did not start (exit code {self.proc.exitcode})")

    def kill(self) -> None:
        try:
            self.proc.kill()
            self.proc.join(timeout=5)
        except (OSError, ValueError, AssertionError):
            pass
        self.conn.close()

    def stop(self) -> None:
        with contextlib.suppress(OSError, ValueError):
            self.conn.send(None)
        self.proc.join(timeout=2)
        if self.proc.is_alive():
            self.kill()
        else:
            self.conn.close()


@dataclass
class _Item:
    future: Future
    fn: Any
    args: tuple
    timeout: float | None
    abandoned: threading.Event = field(default_factory=threading.Event)


class JobPool:
    """``workers`` processes plus at most ``queue_size`` waiting jobs."""

    def __init__(self, workers: int = 2, queue_size: int = 8, *, max_rss_mb: float = 2048,
                 max_memory_mb: float | None = DEFAULT_MAX_MEMORY_MB) -> None:
        self.workers = max(int(workers), 1)
        self.queue_size = max(int(queue_size), 0)
        self.max_rss_mb = float(max_rss_mb)
        self.max_memory_mb = max_memory_mb  # each worker's address space (``limit_memory``)
        self._ctx = _context()
        self._lock = threading.Lock()
        self._in_flight = 0
        self._running = 0
        self._closed = False
        self._queue: queue.SimpleQueue = queue.SimpleQueue()
        self._procs: list[_Worker | None] = [None] * self.workers
        self.stats = {"done": 0, "timeouts": 0, "crashes": 0, "restarts": 0, "abandoned": 0}
        self._items: dict[Future, _Item] = {}
        self._threads = [
            threading.Thread(target=self._slot, args=(i,), daemon=True, name=f"job-slot-{i}")
            for i in range(self.workers)
        ]
        for t in self._threads:
            t.start()

    # ------------------------------------------------------------------ public API
    @property
    def in_flight(self) -> int:
        """Jobs submitted and not finished (running plus queued)."""
        return self._in_flight

    @property
    def running(self) -> int:
        return self._running

    @property
    def capacity(self) -> int:
        return self.workers + self.queue_size

    def submit(self, fn: Any, *args: Any, timeout: float | None = None) -> Future:
        """Run ``fn(*args)`` (picklable, module level) in a worker; raises ``QueueFull``.

        ``timeout``: seconds the job may run once a worker has taken it (``None``: no limit).
        """
        if timeout is not None and not (math.isfinite(timeout) and timeout > 0):
            raise ValueError(f"timeout must be a positive number, got {timeout!r}")
        future: Future = Future()
        with self._lock:
            if self._closed:
                raise RuntimeError("the job pool is shut down")
            if self._in_flight >= self.capacity:
                raise QueueFull(f"{self._in_flight} jobs in flight, capacity {self.capacity}")
            self._in_flight += 1
            item = _Item(future, fn, args, timeout)
            self._items[future] = item
        future.add_done_callback(self._done)
        self._queue.put(item)
        return future

    def abandon(self, future: Future) -> None:
        """Nobody waits for ``future`` any more: cancel it if queued, else stop its worker."""
        if future.cancel():
            return
        with self._lock:
            item = self._items.get(future)
        if item is not None and not future.done():
            item.abandoned.set()

    def submit_plan(self, job: PlanJob, timeout: float | None = None) -> Future:
        """Plan in a worker; the future's result is a ``PlanResult`` (or raises PlanError)."""
        return self.submit(run_plan, job, timeout=timeout)

    def submit_simulation(self, job: SimJob, timeout: float | None = None) -> Future:
        """Simulate in a worker; the future's result is ``SimOutcome.to_dict()``."""
        return self.submit(simulate_to_dict, job, timeout=timeout)

    def shutdown(self, wait: bool = False) -> None:
        """Cancel queued jobs, stop the workers (killing busy ones) and the slot threads."""
        with self._lock:
            if self._closed:
                return
            self._closed = True
        pending: list[_Item] = []
        while True:
            try:
                item = self._queue.get_nowait()
            except queue.Empty:
                break
            if isinstance(item, _Item):
                pending.append(item)
        for item in pending:
            item.future.cancel()
        for _ in self._threads:
            self._queue.put(_STOP)
        for w in list(self._procs):
            if w is not None and w.proc.is_alive():
                w.proc.kill()  # a busy slot sees EOF and exits; an idle one reads _STOP
        if wait:
            for t in self._threads:
                t.join(timeout=5)

    # ------------------------------------------------------------------ internals
    def _done(self, future: Future) -> None:
        with self._lock:
            self._in_flight -= 1
            self._items.pop(future, None)

    def _count(self, *keys: str) -> None:
        with self._lock:
            for key in keys:
                self.stats[key] += 1

    def _spawn(self, index: int) -> _Worker:
        worker = _Worker(self._ctx, self.max_rss_mb, self.max_memory_mb)
        self._procs[index] = worker
        if self._closed:  # shutdown ran while this one started: it missed the kill
            worker.kill()
            raise WorkerCrashError("the job pool is shut down")
        return worker

    def _slot(self, index: int) -> None:
        """One worker slot: take jobs from the queue and run them in this slot's process."""
        worker: _Worker | None = None
        try:
            worker = self._spawn(index)
        except Exception:
            if not self._closed:  # a pool shut down while it started says nothing
                log.exception("could not start planner worker %d", index)
        while True:
            item = self._queue.get()
            if item is _STOP:
                break
            if not item.future.set_running_or_notify_cancel():
                continue  # cancelled while it waited
            with self._lock:
                self._running += 1
            try:
                worker = self._run(index, worker, item)
            except Exception as exc:  # a bug here must not kill the slot
                log.exception("planner slot %d failed on a job", index)
                if not item.future.done():
                    item.future.set_exception(WorkerError(type(exc).__name__, str(exc)))
                if worker is not None:
                    worker.kill()
                worker = None
            finally:
                with self._lock:
                    self._running -= 1
                self._count("done")
        if worker is not None:
            worker.stop()
        self._procs[index] = None

    @staticmethod
    def _wait(worker: _Worker, item: _Item, t0: float) -> bool:
        """Wait for the worker's reply until the job's timeout or until it is abandoned."""
        while not item.abandoned.is_set():
            left = None if item.timeout is None else item.timeout - (time.monotonic() - t0)
            if left is not None and left <= 0:
                return False
            if worker.conn.poll(POLL_S if left is None else min(POLL_S, left)):
                return True
        return False

    def _run(self, index: int, worker: _Worker | None, item: _Item) -> _Worker | None:
        """Run one job; returns the slot's (possibly new) worker."""
        if self._closed:
            item.future.set_exception(RuntimeError("the job pool is shut down"))
            return worker
        try:
            if worker is None or not worker.proc.is_alive():
                if worker is not None:
                    worker.kill()
                worker = self._spawn(index)
            try:
                worker.wait_ready(STARTUP_TIMEOUT_S)
                worker.conn.send((item.fn, item.args))
            except (BrokenPipeError, ConnectionResetError, EOFError, WorkerCrashError):
                worker.kill()
                if self._closed:  # killed by shutdown while it started: no fresh try
                    item.future.set_exception(RuntimeError("the job pool is shut down"))
                    return None
                worker = self._spawn(index)  # died while idle: one fresh try
                worker.wait_ready(STARTUP_TIMEOUT_S)
                worker.conn.send((item.fn, item.args))
        except (pickle.PicklingError, TypeError, AttributeError) as exc:
            item.future.set_exception(exc)  # the job itself does not pickle
            return worker
        except Exception as exc:  # noqa: BLE001  (could not start a worker)
            log.exception("planner worker %d could not take a job", index)
            if worker is not None:
                worker.kill()
            item.future.set_exception(
                exc if isinstance(exc, WorkerCrashError) else WorkerCrashError(str(exc))
            )
            return None

        t0 = time.monotonic()
        try:
            ready = self._wait(worker, item, t0)
            if item.abandoned.is_set() and not ready:
                self._count("abandoned", "restarts")
                log.info("job abandoned after %.1f s; killing worker %d", time.monotonic() - t0,
                         index)
                worker.kill()
                item.future.set_exception(JobAbandonedError("the job was abandoned"))
                return None if self._closed else self._spawn(index)
            reply = worker.conn.recv() if ready else None
        except (EOFError, OSError):
            reply = "crash"
        except Exception as exc:  # the reply was read but does not unpickle here
            item.future.set_exception(WorkerError(type(exc).__name__, f"unreadable result: {exc}"))
            return worker
        if reply is None:  # overran its hard timeout
            self._count("timeouts", "restarts")
            log.warning("job ran %.1f s, past its %.1f s timeout; killing worker %d",
                        time.monotonic() - t0, item.timeout, index)
            worker.kill()
            limit = f"{item.timeout:g}"
            item.future.set_exception(JobTimeoutError(f"the job ran past its {limit} s limit"))
            return None if self._closed else self._spawn(index)
        if reply == "crash":
            worker.kill()
            if self._closed:
                item.future.set_exception(RuntimeError("the job pool is shut down"))
                return None
            self._count("crashes", "restarts")
            code = worker.proc.exitcode
            log.error("planner worker %d died (exit code %s) during a job; restarting it",
                      index, code)
            crash = WorkerCrashError(f"the planner worker died (exit code {code})")
            item.future.set_exception(crash)
            return self._spawn(index)
        retire = bool(reply[-1])
        ok, value = _decode(reply[:-1])
        if ok:
            item.future.set_result(value)
        else:
            item.future.set_exception(value)
        if retire:
            log.info("planner worker %d is over %d MB; replacing it", index, self.max_rss_mb)
            worker.stop()
            self._count("restarts")
            return None if self._closed else self._spawn(index)
        return worker
