"""Trusted hosts: the API answers only loopback names (and configured ones), against DNS
rebinding; the helpers of ``app.hosts`` that the scene's Origin check shares."""

from __future__ import annotations

import pytest
from api_helpers import make_settings
from fastapi.testclient import TestClient

from app.hosts import host_allowed, host_of, origin_allowed, trusted_names
from app.main import create_app

USER_MAZE = {"resolution": 1.0, "rows": ["...", "..."]}


@pytest.mark.parametrize("host", ["attacker.example", "attacker.example:8000", "127.0.0.1.nip.io",
                                  "localhost.attacker.example", "[::2]:8000", "10.0.0.1"])
@pytest.mark.parametrize("method", ["GET", "PUT", "DELETE"])
def test_a_foreign_host_is_refused_before_anything_runs(client, data_dir, host, method):
    r = client.request(method, "/api/mazes/rebound", headers={"host": host},
                       json=USER_MAZE if method == "PUT" else None)
    assert r.status_code == 400 and "host" in r.text.lower(), (r.status_code, r.text)
    assert not (data_dir / "rebound.json").exists()


@pytest.mark.parametrize("host", ["127.0.0.1:8000", "localhost", "LOCALHOST:1", "[::1]:8000",
                                  "[::1]", "testserver"])
def test_loopback_names_are_answered(client, host):
    assert client.get("/api/health", headers={"host": host}).status_code == 200


def test_trusted_hosts_are_configurable(tmp_path):
    settings = make_settings(tmp_path, trusted_hosts=["planner.lan"], host="192.168.7.2")
    with TestClient(create_app(settings), base_url="http://planner.lan") as c:
        assert c.get("/api/mazes").status_code == 200
        assert c.get("/api/mazes", headers={"host": "192.168.7.2:8000"}).status_code == 200
        assert c.get("/api/mazes", headers={"host": "localhost"}).status_code == 200  # always
        assert c.get("/api/mazes", headers={"host": "testserver"}).status_code == 400
    any_host = make_settings(tmp_path, trusted_hosts=["*"])
    with TestClient(create_app(any_host), base_url="http://attacker.example") as c:
        assert c.get("/api/mazes").status_code == 200


def test_trusted_names_forms():
    names = trusted_names(["127.0.0.1", "LocalHost", "::1"], "0.0.0.0")
    assert names == ["127.0.0.1", "localhost", "::1", "[::1]"]
    assert "10.1.2.3" in trusted_names([], "10.1.2.3")
    assert trusted_names(["[fe80::1]"]) == ["fe80::1", "[fe80::1]"]


def test_host_and_origin_parsing():
    trusted = trusted_names(["127.0.0.1", "localhost", "::1"])
    assert host_of("[::1]:8080") == "[::1]" and host_of("LocalHost:80") == "localhost"
    assert host_of("::1") == "::1" and host_of(None) is None
    assert host_allowed("127.0.0.1:8080", trusted) and host_allowed("[::1]", trusted)
    assert not host_allowed("attacker.example", trusted) and not host_allowed("", trusted)
    assert origin_allowed(None, trusted)  # not a browser
    for ok in ("http://127.0.0.1:8000", "http://localhost:8080", "http://[::1]:8000",
               "https://localhost"):
        assert origin_allowed(ok, trusted), ok
    for bad in ("http://attacker.example", "null", "http://127.0.0.1.attacker.example:8080",
                "file://", "http://[::1", "javascript:alert(1)", ""):
        assert not origin_allowed(bad, trusted), bad


def test_configured_hosts_add_to_the_loopback_names(tmp_path, monkeypatch):
    from app.settings import Settings

    monkeypatch.setenv("RRT_GPMP2_TRUSTED_HOSTS", '["planner.lan"]')
    names = Settings(data_dir=tmp_path).trusted_names
    assert {"planner.lan", "127.0.0.1", "localhost", "::1", "[::1]"} <= set(names)
    assert "testserver" not in names  # replaced: only the defaults have it
