"""``rrt-gpmp2 serve``: the REST API (FastAPI on uvicorn) and the viser scene in one process.

Both share one planner ``JobPool`` and one maze store. The page at ``/`` shows the scene in a
full-size frame; it learns the scene's port from ``GET /scene-info``. Blocks until Ctrl-C or
SIGTERM, then shuts everything down.
"""

from __future__ import annotations

import asyncio
import logging
import math
import os
import signal
import socket
import sys
import webbrowser
from pathlib import Path
from types import FrameType
from typing import Any

import uvicorn

log = logging.getLogger(__name__)

DEFAULT_MAZE = "paper-1"


def _settings(host: str | None, port: int | None, viser_port: int | None,
              trusted_hosts: list[str] | None = None) -> Any:
    """``app.settings.Settings`` (env ``RRT_GPMP2_*``) with the command line's overrides;
    ``trusted_hosts`` are added to the configured ones."""
    changes = {k: v for k, v in (("host", host), ("port", port), ("viser_port", viser_port))
               if v is not None}  # fmt: skip
    try:
        from app.settings import Settings
    except ImportError:  # a bare install without the API's settings
        from types import SimpleNamespace

        env = os.environ.get
        base = SimpleNamespace(
            host=env("RRT_GPMP2_HOST", "127.0.0.1"), port=int(env("RRT_GPMP2_PORT", "8000")),
            viser_port=int(env("RRT_GPMP2_VISER_PORT", "8080")), workers=2, queue_size=8,
            worker_max_rss_mb=2048, trusted_names=["*"], keep_alive_s=5, max_connections=256,
            body_timeout_s=10.0, request_deadline_s=30.0,
        )
        base.__dict__.update(changes)
        return base
    settings = Settings()
    if trusted_hosts:
        changes["trusted_hosts"] = [*settings.trusted_hosts, *trusted_hosts]
    return settings.model_copy(update=changes)


def _load_first_maze(maze: str | None):
    from planner.world.maze import load_maze_arg

    return load_maze_arg(maze or DEFAULT_MAZE)


def _bind(host: str, port: int) -> socket.socket:
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    sock = socket.socket(family, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    sock.bind((host, port))
    sock.listen(128)
    sock.set_inheritable(True)
    return sock


def _url(host: str, port: int, path: str = "/") -> str:
    shown = "127.0.0.1" if host in ("0.0.0.0", "") else host
    if ":" in shown:
        shown = f"[{shown}]"
    return f"http://{shown}:{port}{path}"


class _Server(uvicorn.Server):
    """uvicorn's server, minus re-raising SIGTERM/SIGINT after its own shutdown: ``serve``
    still has the scene and the worker pool to stop, and then exits with 0."""

    def handle_exit(self, sig: int, frame: FrameType | None) -> None:
        if self.should_exit and sig == signal.SIGINT:
            self.force_exit = True  # a second Ctrl-C
        else:
            self.should_exit = True


HEALTH_PATH = "/api/health"
HEALTH_RESERVE = 8
"""``GET /api/health`` requests that may be served beyond ``limit_concurrency``."""
ANSWER_GRACE_S = 1.0
"""How long past the request deadline an app still reading the body has to send its 408."""


def header_timeout_protocol(seconds: float, request_deadline_s: float | None = None) -> type:
    """uvicorn's h11 protocol, bounding how long a request may take to arrive, and
    counting only requests being served against ``limit_concurrency``.

    - A connection whose request headers do not arrive within ``seconds`` of their first
      byte (or of the connection) is closed: uvicorn has no such limit, so a client could
      hold a connection forever by sending half a header line.
    - A connection whose whole request, headers and body, does not arrive within
      ``request_deadline_s`` of its first byte is closed too, whether or not the app reads
      the body (a 404 does not read it; uvicorn then keeps reading it for as long as the
      client trickles it). The app learns the deadline from the scope extension
      ``REQUEST_DEADLINE``, so an app reading the body answers 408 at it (``app.main.
      BodyTimeout``); it is given ``ANSWER_GRACE_S`` more to do so. The handling is not
      bounded here: a plan has its own time limit.
    - uvicorn answers 503 once its *connections* reach ``limit_concurrency``, half-sent and
      idle ones included, so a flood of half-sent headers made even ``/api/health`` a 503
      until the header timeout closed them. Here the limit counts requests being served
      (their headers complete); the stages before and after are bounded by the timeouts
      above and by keep-alive's. ``GET /api/health`` has ``HEALTH_RESERVE`` places beyond it.
    - uvicorn forgets its keep-alive timeout on a connection whose response was sent
      before its request's body was (the 404 above): such a connection, once the body is
      in, is idle with no timeout at all. It gets the keep-alive timeout here.
    """
    import h11
    from uvicorn.protocols.http.flow_control import service_unavailable
    from uvicorn.protocols.http.h11_impl import H11Protocol

    from app.main import REQUEST_DEADLINE  # the app reads it (app.main.BodyTimeout)

    whole = math.inf if request_deadline_s is None else float(request_deadline_s)

    class HeaderTimeoutProtocol(H11Protocol):
        serving = 0  # requests inside the app, on all the connections of this class
        _started: float | None = None  # loop time of this request's first byte
        _graced = False
        _timer: asyncio.TimerHandle | None = None

        def __init__(self, *args: Any, **kwargs: Any) -> None:
            super().__init__(*args, **kwargs)
            self._max_requests = self.limit_concurrency
            self.limit_concurrency = None  # uvicorn's check counts every connection
            self._app = self.app
            self.app = self._guarded

        async def _guarded(self, scope: Any, receive: Any, send: Any) -> None:
            """The app, behind the concurrency limit: requests inside the app are counted
            (not ``tasks``, which also holds the requests not yet started: a burst of
            connections makes them all before any starts)."""
            cls = type(self)
            limit = self._max_requests
            if limit is not None:
                health = scope.get("path") == HEALTH_PATH and scope.get("method") == "GET"
                if cls.serving >= limit + (HEALTH_RESERVE if health else 0):
                    self.logger.warning("Exceeded concurrency limit.")
                    await service_unavailable(scope, receive, send)
                    return
            if self._started is not None and whole < math.inf:  # its body is still coming
                scope.setdefault("extensions", {})[REQUEST_DEADLINE] = {
                    "at": self._started + whole, "seconds": whole}
            cls.serving += 1
            try:
                await self._app(scope, receive, send)
            finally:
                cls.serving -= 1

        def connection_made(self, transport: Any) -> None:  # type: ignore[override]
            super().connection_made(transport)
            self._begin()

        def data_received(self, data: bytes) -> None:
            if self._started is None and self.conn.their_state is h11.IDLE:
                self._begin()  # a request's first byte
            super().data_received(data)
            self._follow()

        def on_response_complete(self) -> None:
            super().on_response_complete()
            self._follow()  # it may have started a pipelined request

        def connection_lost(self, exc: Exception | None) -> None:
            self._end()
            super().connection_lost(exc)

        def _receiving(self) -> bool:
            state = self.conn.their_state
            if state is h11.SEND_BODY:
                return True
            return state is h11.IDLE and bool(self.conn.trailing_data[0])  # half its headers

        def _follow(self) -> None:
            """After h11 has read what it could: time the request being received, if any."""
            if self._receiving():
                if self._started is None:
                    self._begin()
                return
            self._end()  # received in full (or failed), or between requests
            if (self.conn.their_state is h11.IDLE and self.timeout_keep_alive_task is None
                    and self.cycle is not None and self.cycle.response_complete
                    and not self.transport.is_closing()):  # fmt: skip
                self.timeout_keep_alive_task = self.loop.call_later(
                    self.timeout_keep_alive, self.timeout_keep_alive_handler)

        def _due(self) -> float:
            assert self._started is not None
            due = self._started + whole + (ANSWER_GRACE_S if self._graced else 0.0)
            if self.conn.their_state is h11.IDLE:  # its headers are still coming
                due = min(due, self._started + seconds)
            return due

        def _begin(self) -> None:
            self._end()
            self._started = self.loop.time()
            self._schedule()

        def _schedule(self) -> None:
            due = self._due()
            if due < math.inf:
                self._timer = self.loop.call_at(due, self._expire)

        def _end(self) -> None:
            if self._timer is not None:
                self._timer.cancel()
                self._timer = None
            self._started = None
            self._graced = False

        def _expire(self) -> None:
            self._timer = None
            if self._started is None or self.transport.is_closing():
                return
            if self.transport.get_protocol() is not self or not (
                    self._receiving() or self.conn.their_state is h11.IDLE):  # fmt: skip
                self._end()  # upgraded, or received in full
                return
            if self.loop.time() < self._due():  # its headers are in: the whole request's turn
                self._schedule()
                return
            idle = self.conn.their_state is h11.IDLE
            if not idle and not self._graced and self.cycle is not None \
                    and not self.cycle.response_started:
                self._graced = True  # the app may be reading the body: its 408 is due now
                self._schedule()
                return
            if idle and seconds <= whole:
                log.info("closing a connection whose request headers stalled for %g s", seconds)
            else:
                log.info("closing a connection whose request did not arrive within %g s", whole)
            self.transport.close()

    return HeaderTimeoutProtocol


def build_app(settings: Any, pool: Any, viser_port: int):
    """The FastAPI app (``app.main.create_app`` when present) plus ``GET /scene-info``."""
    from fastapi import FastAPI

    try:
        from app.main import create_app
    except ImportError:
        app = FastAPI(title="RRT-GPMP2")
        app.state.store = None
    else:
        app = create_app(settings, pool=pool)

    @app.get("/scene-info", include_in_schema=False)
    async def scene_info() -> dict:
        """Where the viser scene listens (the page frames it on the same host)."""
        return {"viser_port": viser_port}

    return app


def serve(
    host: str | None = None,
    port: int | None = None,
    viser_port: int | None = None,
    maze: str | None = None,
    open_browser: bool = False,
    trusted_hosts: list[str] | None = None,
) -> int:
    """Run the API on ``host:port`` and the scene on ``host:viser_port`` until stopped.

    Both answer only the trusted host names (``--trusted-host`` adds to them)."""
    import viser

    from app.hosts import guarded_viser
    from app.jobs import JobPool
    from app.scene import SceneApp
    from app.scene.charts import list_charts, store_charts
    from app.scene.drafts import DraftStore
    from app.scene.library import BundledLibrary, StoreLibrary

    settings = _settings(host, port, viser_port, trusted_hosts)
    first = _load_first_maze(maze)
    try:
        sock = _bind(settings.host, int(settings.port))
    except OSError as exc:
        print(f"rrt-gpmp2: error: cannot listen on {settings.host}:{settings.port}: {exc}",
              file=sys.stderr)  # fmt: skip
        return 2
    api_port = sock.getsockname()[1]
    pool = JobPool(settings.workers, settings.queue_size, max_rss_mb=settings.worker_max_rss_mb,
                   max_memory_mb=getattr(settings, "worker_max_memory_mb", None))
    with guarded_viser(settings.trusted_names):  # its websocket checks Host and Origin
        scene_server = viser.ViserServer(host=settings.host, port=int(settings.viser_port),
                                         label="RRT-GPMP2", verbose=False)  # fmt: skip
    scene_port = scene_server.get_port()
    if settings.viser_port and scene_port != settings.viser_port:
        log.warning("viser port %s was taken; the scene is on %s", settings.viser_port, scene_port)
    app = build_app(settings, pool, scene_port)
    store = getattr(app.state, "store", None)
    library = StoreLibrary(store) if store is not None else BundledLibrary()
    drafts = DraftStore(Path(settings.data_dir) / "drafts")  # the store lists only *.json
    chart_store = getattr(app.state, "charts", None)  # uploaded charts open in the scene too
    charts = store_charts(chart_store) if chart_store is not None else list_charts
    scene = SceneApp(scene_server, pool, maze=first, library=library, drafts=drafts,
                     charts=charts)
    server = _Server(uvicorn.Config(
        app, log_level="info", lifespan="on", timeout_keep_alive=settings.keep_alive_s,
        limit_concurrency=settings.max_connections,
        http=header_timeout_protocol(settings.body_timeout_s,
                                     request_deadline_s=settings.request_deadline_s),
    ))

    page = _url(settings.host, api_port)
    print(f"rrt-gpmp2: page and API  {page}  (docs {_url(settings.host, api_port, '/docs')})",
          flush=True)  # fmt: skip
    print(f"rrt-gpmp2: viser scene   {_url(settings.host, scene_port)}", flush=True)
    if open_browser:
        webbrowser.open(page)
    try:
        server.run(sockets=[sock])  # handles SIGINT and SIGTERM
    finally:
        log.info("shutting down")
        scene.close()
        scene_server.stop()
        pool.shutdown()
        sock.close()
    return 0
