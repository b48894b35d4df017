"""Which hosts and origins the service answers: a defence against DNS rebinding.

A page on ``attacker.example`` whose name the attacker re-points at 127.0.0.1 could otherwise
read and overwrite the maze store and drive the scene. The REST API answers only requests
whose ``Host`` is a trusted name (``TrustedHostMiddleware``); the viser scene accepts a
websocket or page request only with a trusted ``Host`` and, when the browser sends one, a
trusted ``Origin``. Clients that are not browsers send no ``Origin`` and are let through.
"""

from __future__ import annotations

import contextlib
import http
import logging
from collections.abc import Callable, Iterable, Iterator
from typing import Any
from urllib.parse import urlsplit

log = logging.getLogger(__name__)

LOOPBACK_HOSTS = ("127.0.0.1", "localhost", "::1")
TEST_HOST = "testserver"  # the name Starlette's TestClient (and schemathesis) sends


def trusted_names(names: Iterable[str], bind_host: str | None = None) -> list[str]:
    """Host names to accept, lower case, IPv6 addresses both bare and in brackets; the bind
    address itself is added when it names one interface (not ``0.0.0.0`` / ``::``)."""
    out: list[str] = []
    extra = [bind_host] if bind_host and bind_host not in ("0.0.0.0", "::", "") else []
    for name in [*names, *extra]:
        name = name.strip().lower()
        bare = name[1:-1] if name.startswith("[") and name.endswith("]") else name
        for form in ((bare, f"[{bare}]") if ":" in bare else (bare,)):
            if form and form not in out:
                out.append(form)
    return out


def host_of(value: str | None) -> str | None:
    """The host name of a ``Host`` header (``[::1]:8080`` -> ``[::1]``), lower case."""
    if not value:
        return None
    value = value.strip().lower()
    if value.startswith("["):
        end = value.find("]")
        return value[: end + 1] if end > 0 else None
    return value.rsplit(":", 1)[0] if value.count(":") == 1 else value


def host_allowed(host: str | None, trusted: list[str]) -> bool:
    name = host_of(host)
    return "*" in trusted or (name is not None and name in trusted)


def origin_allowed(origin: str | None, trusted: list[str]) -> bool:
    """No ``Origin`` (not a browser) is allowed; else its host must be trusted."""
    if origin is None:
        return True
    if "*" in trusted:
        return True
    try:
        parts = urlsplit(origin.strip())
        name = parts.hostname
    except ValueError:
        return False
    if parts.scheme not in ("http", "https") or not name:
        return False
    return name in trusted or f"[{name}]" in trusted


def _guard(trusted: list[str], inner: Callable | None) -> Callable:
    """A websockets ``process_request`` that refuses untrusted hosts and origins (403),
    then runs viser's own (its static page server) if it has one."""
    from websockets.datastructures import Headers
    from websockets.http11 import Response

    def process_request(connection: Any, request: Any) -> Any:
        host = request.headers.get("Host")
        origin = request.headers.get("Origin")
        if not host_allowed(host, trusted) or not origin_allowed(origin, trusted):
            log.warning("scene: refused a request with Host %r, Origin %r", host, origin)
            body = b"untrusted Host or Origin\n"
            headers = Headers([("Content-Type", "text/plain"),
                               ("Content-Length", str(len(body))), ("Connection", "close")])
            return Response(http.HTTPStatus.FORBIDDEN, "Forbidden", headers, body)
        return inner(connection, request) if inner is not None else None

    return process_request


@contextlib.contextmanager
def guarded_viser(trusted: list[str]) -> Iterator[None]:
    """While a ``viser.ViserServer`` is built inside this block, its websocket server gets
    the Host/Origin check in front of its own request handler.

    viser (1.1) offers no hook for it: it calls ``websockets.asyncio.server.serve`` with its
    own ``process_request`` from its server thread, which the constructor waits for. The
    narrowest point is that one call: ``serve`` is wrapped for the block only, and only for
    calls from viser's infra module."""
    import websockets.asyncio.server as ws_server

    original = ws_server.serve

    def serve(*args: Any, **kwargs: Any) -> Any:
        import inspect

        caller = inspect.currentframe()
        module = caller.f_back.f_globals.get("__name__", "") if caller and caller.f_back else ""
        if module.startswith("viser."):
            kwargs["process_request"] = _guard(trusted, kwargs.get("process_request"))
        return original(*args, **kwargs)

    ws_server.serve = serve  # type: ignore[assignment]
    try:
        yield
    finally:
        ws_server.serve = original  # type: ignore[assignment]
