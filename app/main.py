"""The ASGI app: ``app.main:app`` (``uvicorn app.main:app``), or ``create_app(settings)``.

Importing this module builds the app object only: the worker pool starts in the lifespan,
nothing is read from or written to disk until a request needs it.
"""

from __future__ import annotations

import asyncio
import logging
import re
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager

from fastapi import FastAPI, Request
from fastapi.exception_handlers import http_exception_handler
from fastapi.exceptions import RequestValidationError
from fastapi.responses import FileResponse, HTMLResponse, Response
from fastapi.staticfiles import StaticFiles
from fastapi_offline import FastAPIOffline
from markdown_it import MarkdownIt
from starlette.exceptions import HTTPException
from starlette.middleware.trustedhost import TrustedHostMiddleware
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from planner import __version__
from planner.core.errors import PlanError
from planner.world.maze import MazeError

from .chart_store import ChartStore
from .jobs import JobPool, QueueFull
from .routes import ROUTERS
from .routes import charts as chart_routes
from .routes import export as export_routes
from .routes.common import OverloadedError, SafeJSONResponse
from .schemas import FieldError, plan_error
from .settings import Settings
from .store import MazeStore, StoreError

log = logging.getLogger(__name__)

REQUEST_DEADLINE = "rrt_gpmp2.request_deadline"
"""ASGI scope extension set by ``app.serve.header_timeout_protocol``: ``{"at": loop time,
"seconds": s}``, when the request must have arrived in full (``BodyTimeout`` answers 408 by
then)."""

DESCRIPTION = """\
RRT-GPMP2 motion planning as a service: GPMP2 global planning (gtsam) with RRT local
re-planning (OMPL) in occupancy-grid mazes, plus a simulated WAM-V 20 USV sailing the result.

World frame: metres, origin at the maze's south-west corner, x east, y north; maze text row 0
is the northmost. Every error names its field: `{"detail": [{"loc", "msg", "type"}]}`.
"""


class _BodyMiddleware:
    """An ASGI middleware that watches HTTP request bodies (``http``) with the server's
    settings, read per request; any other scope passes straight through."""

    def __init__(self, app: ASGIApp, settings: Settings) -> None:
        self.app = app
        self.settings = settings

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        await self.http(scope, receive, send)

    async def http(self, scope: Scope, receive: Receive, send: Send) -> None:
        raise NotImplementedError


class BodyLimit(_BodyMiddleware):
    """Reject request bodies over ``settings.max_request_bytes`` with 413 (read per request)."""

    async def http(self, scope: Scope, receive: Receive, send: Send) -> None:
        limit = self.settings.max_request_bytes
        for key, value in scope.get("headers", []):
            if key == b"content-length":
                try:
                    declared = int(value)
                except ValueError:
                    declared = 0
                if declared > limit:
                    await _too_large(declared, limit)(scope, receive, send)
                    return
        received = 0

        async def limited() -> Message:
            nonlocal received
            message = await receive()
            if message["type"] == "http.request":
                received += len(message.get("body", b""))
                if received > limit:
                    raise HTTPException(413, _too_large_detail(received, limit))
            return message

        await self.app(scope, limited, send)


class BodyTimeout(_BodyMiddleware):
    """Answer 408 (and close the connection) when the next part of a request body does not
    arrive within ``settings.body_timeout_s``, or the whole body within
    ``settings.body_deadline_s`` of the request's start (or by the request's deadline, when
    the server set one, as ``serve`` does): a slow, stalled or trickling client must not hold
    a connection and a request task forever. Only reads of the body wait with a limit; once
    it is complete, ``receive`` (which then only reports a disconnect) is passed through as
    it is. An app that never reads the body is not bounded here (``app.serve`` is)."""

    async def http(self, scope: Scope, receive: Receive, send: Send) -> None:
        stall = self.settings.body_timeout_s
        loop = asyncio.get_running_loop()
        within = self.settings.body_deadline_s
        deadline = loop.time() + within
        late = f"the request body did not arrive in full within {within:g} s"
        server = (scope.get("extensions") or {}).get(REQUEST_DEADLINE)
        if server and server["at"] < deadline:
            deadline = server["at"]
            late = f"the request did not arrive in full within {server['seconds']:g} s"
        complete = False

        async def timed() -> Message:
            nonlocal complete
            if complete:
                return await receive()
            left = deadline - loop.time()
            try:
                if left <= 0:
                    raise asyncio.TimeoutError
                message = await asyncio.wait_for(receive(), min(stall, left))
            except asyncio.TimeoutError:
                msg = (f"the request body stalled: nothing arrived for {stall:g} s"
                       if stall < left else late)  # fmt: skip
                log.info("408: %s", msg)
                raise HTTPException(408, [{"loc": ["body"], "type": "timeout", "msg": msg}],
                                    headers={"Connection": "close"}) from None
            if message["type"] != "http.request" or not message.get("more_body", False):
                complete = True
            return message

        await self.app(scope, timed, send)


def _too_large_detail(size: int, limit: int) -> list[dict]:
    return [{"loc": ["body"], "msg": f"request body of {size} bytes is over the limit of "
             f"{limit} bytes", "type": "too_large"}]


def _too_large(size: int, limit: int) -> Response:
    return SafeJSONResponse({"detail": _too_large_detail(size, limit)}, status_code=413)


def _validation_items(exc: RequestValidationError) -> list[dict]:
    """FastAPI's errors without ``input`` (may be huge, or NaN that JSON cannot carry)."""
    items = []
    for err in exc.errors():
        msg = str(err.get("msg", "invalid"))
        ctx = err.get("ctx") or {}
        if err.get("type") == "json_invalid" and "error" in ctx:
            msg = f"{msg}: {ctx['error']}"
        loc = [p if isinstance(p, (int, str)) else str(p) for p in err.get("loc", ())]
        items.append({"loc": loc, "msg": msg, "type": str(err.get("type", "value_error"))})
    return items


def _allowed(request: Request) -> str | None:
    """The documented methods of this request's path (``None`` if it is undocumented).

    Starlette answers 405 with the methods of the first route whose path matches, but
    ``/api/mazes/{name}`` has one route per method (GET, PUT, DELETE); the OpenAPI document
    knows them all."""
    path = request.url.path
    for template, operations in request.app.openapi().get("paths", {}).items():
        parts = re.split(r"(\{[^/}]+\})", template)
        pattern = "".join("[^/]+" if p.startswith("{") else re.escape(p) for p in parts)
        if re.fullmatch(pattern, path):
            methods = sorted(m.upper() for m in operations if m.upper() in _HTTP_METHODS)
            return ", ".join(methods)
    return None


_HTTP_METHODS = {"GET", "PUT", "POST", "DELETE", "PATCH", "HEAD", "OPTIONS", "TRACE"}


def _install_handlers(app: FastAPI, settings: Settings) -> None:
    retry = {"Retry-After": str(settings.retry_after_s)}

    @app.exception_handler(RequestValidationError)
    async def _invalid(_: Request, exc: RequestValidationError) -> Response:
        return SafeJSONResponse({"detail": _validation_items(exc)}, status_code=422)

    @app.exception_handler(HTTPException)
    async def _http(request: Request, exc: HTTPException) -> Response:
        """FastAPI answers a body it cannot decode (invalid UTF-8 in a string, nesting too
        deep for the JSON parser) with a bare 400; it is a 422 of the documented shape."""
        if exc.status_code == 400 and exc.detail == "There was an error parsing the body":
            cause = exc.__cause__
            why = ("it nests too deeply" if isinstance(cause, RecursionError)
                   else "it is not valid UTF-8" if isinstance(cause, UnicodeDecodeError)
                   else "it is not valid JSON")
            return SafeJSONResponse({"detail": [{
                "loc": ["body"], "msg": f"the body cannot be parsed as JSON: {why}",
                "type": "json_invalid"}]}, status_code=422)
        allowed = _allowed(request) if exc.status_code == 405 else None
        if allowed:  # Allow: every method of the path, not only the first route's
            exc = HTTPException(405, exc.detail, headers={"Allow": allowed})
        return await http_exception_handler(request, exc)

    @app.exception_handler(FieldError)
    async def _field(_: Request, exc: FieldError) -> Response:
        return SafeJSONResponse({"detail": exc.detail()}, status_code=exc.status)

    @app.exception_handler(PlanError)
    async def _plan(_: Request, exc: PlanError) -> Response:  # normally converted in routes
        return SafeJSONResponse({"detail": plan_error(exc).detail()}, status_code=422)

    @app.exception_handler(MazeError)
    async def _maze(_: Request, exc: MazeError) -> Response:  # normally converted in schemas
        return SafeJSONResponse(
            {"detail": [{"loc": ["body"], "msg": str(exc), "type": "value_error"}]}, 422
        )

    @app.exception_handler(StoreError)
    async def _store(_: Request, exc: StoreError) -> Response:
        if exc.status == 422:
            return SafeJSONResponse(
                {"detail": [{"loc": ["path", "name"], "msg": exc.message, "type": "value_error"}]},
                status_code=422,
            )
        return SafeJSONResponse({"detail": exc.message}, status_code=exc.status)

    @app.exception_handler(QueueFull)
    async def _full(_: Request, exc: QueueFull) -> Response:
        log.info("503: %s", exc)
        return SafeJSONResponse(
            {"detail": "all planner workers are busy and the queue is full; retry later"},
            status_code=503, headers=retry,
        )

    @app.exception_handler(OverloadedError)
    async def _overloaded(_: Request, exc: OverloadedError) -> Response:
        return SafeJSONResponse({"detail": f"{exc}; retry later"}, status_code=503, headers=retry)


def _install_pages(app: FastAPI, settings: Settings) -> None:
    """The scene's page at ``/`` and ``/static`` (if present), and ``/benchmarks``."""
    index = settings.static_dir / "index.html"
    if index.is_file():

        @app.get("/", include_in_schema=False)
        async def _index() -> Response:
            return FileResponse(index, media_type="text/html")

    if settings.static_dir.is_dir():
        app.mount("/static", StaticFiles(directory=settings.static_dir), name="static")

    @app.get("/benchmarks", include_in_schema=False)
    async def _benchmarks(request: Request) -> Response:
        path = settings.benchmarks_file
        if not path.is_file():
            return SafeJSONResponse({"detail": "no benchmarks have been written yet"}, 404)
        text = path.read_text(encoding="utf-8", errors="replace")
        if "text/html" in request.headers.get("accept", ""):
            return HTMLResponse(_benchmarks_html(text))
        return Response(text, media_type="text/markdown; charset=utf-8")

    @app.get("/benchmarks/{name}", include_in_schema=False)
    async def _benchmark_figure(name: str) -> Response:
        """The figures the page shows (PNGs beside ``benchmarks_file``; nothing else)."""
        path = settings.benchmarks_file.parent / name
        if not _FIGURE.fullmatch(name) or not path.is_file():
            return SafeJSONResponse({"detail": f"no figure {name!r}"}, 404)
        return FileResponse(path, media_type="image/png")


BENCHMARKS_CSS = (
    "body{font:15px/1.5 system-ui,sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;"
    "color:#222}table{border-collapse:collapse;margin:1em 0;font-size:14px}"
    "th,td{border:1px solid #ccc;padding:3px 8px;text-align:right}th{background:#f3f0f7}"
    "td:first-child,th:first-child{text-align:left}code{background:#f4f4f4;padding:0 3px}"
    "pre{background:#f4f4f4;padding:8px;overflow:auto}"
)


def _benchmarks_html(markdown: str) -> str:
    """``docs/benchmarks.md`` as a page (markdown-it, CommonMark with tables; raw HTML in
    the file is escaped, not passed through)."""
    body = MarkdownIt("commonmark", {"html": False}).enable("table").render(markdown)
    # the figures beside the file are served under /benchmarks/ (``_benchmark_figure``)
    body = re.sub(r'src="([A-Za-z0-9_-]+\.png)"', r'src="/benchmarks/\1"', body)
    return ("<!doctype html><meta charset=utf-8><title>RRT-GPMP2 benchmarks</title>"
            f"<style>{BENCHMARKS_CSS}</style>{body}")  # fmt: skip


_FIGURE = re.compile(r"[A-Za-z0-9_-]+\.png")


def create_app(settings: Settings | None = None, *, pool: JobPool | None = None) -> FastAPI:
    """The FastAPI app. ``pool``: share an existing pool (it is then not shut down here)."""
    settings = settings or Settings()

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        app.state.store.remove_stale_temp_files()  # a crash mid-write left them
        app.state.charts.remove_stale_temp_dirs()  # ... or mid-upload
        own = pool is None
        app.state.pool = pool or JobPool(
            settings.workers, settings.queue_size, max_rss_mb=settings.worker_max_rss_mb,
            max_memory_mb=settings.worker_max_memory_mb,
        )
        log.info("planner pool: %d workers, queue %d", settings.workers, settings.queue_size)
        try:
            yield
        finally:
            if own:
                app.state.pool.shutdown()
            app.state.pool = None

    app = FastAPIOffline(  # /docs with Swagger UI's assets served from here, not a CDN
        title="RRT-GPMP2",
        version=__version__,
        description=DESCRIPTION,
        lifespan=lifespan,
        default_response_class=SafeJSONResponse,
    )
    app.state.settings = settings
    app.state.store = MazeStore(settings.data_dir, max_user_mazes=settings.max_user_mazes)
    app.state.charts = ChartStore(settings.chart_dir, max_charts=settings.max_stored_charts)
    app.state.pool = None
    app.add_middleware(BodyTimeout, settings=settings)
    app.add_middleware(BodyLimit, settings=settings)
    app.add_middleware(TrustedHostMiddleware, allowed_hosts=settings.trusted_names)  # outermost
    _install_handlers(app, settings)
    for router in ROUTERS:
        app.include_router(router, prefix="/api")
    app.include_router(export_routes.router, prefix="/api")
    app.include_router(chart_routes.router, prefix="/api")
    _install_pages(app, settings)
    return app


app = create_app()
