"""The scene's websocket and page, behind ``app.hosts.guarded_viser``, over real sockets:
a foreign ``Origin`` or ``Host`` is refused with 403, a loopback one connects."""

from __future__ import annotations

from collections.abc import Iterator

import httpx
import pytest
import viser
from websockets.exceptions import InvalidStatus
from websockets.sync.client import connect

from app.hosts import guarded_viser, trusted_names

PROTOCOL = f"viser-v{viser.__version__}"


@pytest.fixture
def guarded() -> Iterator[int]:
    with guarded_viser(trusted_names(["127.0.0.1", "localhost", "::1"])):
        srv = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    yield srv.get_port()
    srv.stop()


def _open(port: int, **kwargs):
    return connect(f"ws://127.0.0.1:{port}", subprotocols=[PROTOCOL], open_timeout=10,
                   **kwargs)  # type: ignore[list-item]


@pytest.mark.parametrize("origin", ["http://attacker.example:8080", "null",
                                    "http://127.0.0.1.attacker.example"])
def test_a_foreign_origin_is_refused(guarded, origin):
    with pytest.raises(InvalidStatus) as info:
        _open(guarded, origin=origin)
    assert info.value.response.status_code == 403


@pytest.mark.parametrize("origin", [None, "http://127.0.0.1:8000", "http://localhost:8080"])
def test_a_loopback_or_no_origin_connects(guarded, origin):
    with _open(guarded, origin=origin) as ws:
        assert ws.subprotocol == PROTOCOL


def test_the_page_checks_the_host_too(guarded):
    base = f"http://127.0.0.1:{guarded}/"
    assert httpx.get(base, timeout=10).status_code == 200
    r = httpx.get(base, headers={"host": f"attacker.example:{guarded}"}, timeout=10)
    assert r.status_code == 403


def test_the_guard_is_only_in_place_while_building():
    """Outside the block viser's server is as it was: a foreign origin connects."""
    import websockets.asyncio.server as ws_server

    before = ws_server.serve
    with guarded_viser(["127.0.0.1"]):
        assert ws_server.serve is not before
    assert ws_server.serve is before
    srv = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        with _open(srv.get_port(), origin="http://attacker.example") as ws:
            assert ws.subprotocol == PROTOCOL
    finally:
        srv.stop()
