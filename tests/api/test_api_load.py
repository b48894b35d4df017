"""The server under load: bounded queue (503 + Retry-After), hard timeouts, crashed workers,
and a health check that answers while every worker is busy."""

from __future__ import annotations

import contextlib
import os
import threading
import time

import pytest
from api_helpers import make_settings, small_problem
from fastapi.testclient import TestClient

from app.jobs import ENGINE_FAILURE
from app.main import create_app


@pytest.fixture(scope="module")
def tight(tmp_path_factory):
    """An app with one worker and no queue, and a short grace."""
    settings = make_settings(
        tmp_path_factory.mktemp("tight"), workers=1, queue_size=0, plan_grace_s=0.5,
        retry_after_s=2,
    )
    app = create_app(settings)
    with TestClient(app) as client:
        client.app_ = app
        yield client


def _release(client, future) -> None:
    """End a ``_busy`` job now (its worker is replaced) rather than sleeping it out."""
    client.app_.state.pool.abandon(future)
    with contextlib.suppress(Exception):
        future.result(60)


def _busy(client, seconds: float):
    """Occupy the only worker for ``seconds``; returns the future."""
    pool = client.app_.state.pool
    future = pool.submit(time.sleep, seconds)
    deadline = time.monotonic() + 10
    while pool.running == 0 and time.monotonic() < deadline:
        time.sleep(0.01)
    return future


def test_full_queue_is_503_with_retry_after(tight):
    future = _busy(tight, 1.5)
    r = tight.post("/api/plan", json=small_problem())
    assert r.status_code == 503
    assert r.headers["retry-after"] == "2"
    assert "busy" in r.json()["detail"]
    r = tight.post("/api/simulate", json={"path": [[0, 0], [10, 0]]})
    assert r.status_code == 503
    future.result(10)
    r = tight.post("/api/plan", json=small_problem())  # the pool is free again
    assert r.status_code == 200 and r.json()["status"] == "success"


def test_health_answers_while_the_worker_is_busy(tight):
    future = _busy(tight, 60.0)
    for _ in range(5):
        r = tight.get("/api/health")
        assert r.status_code == 200
        assert r.json()["in_flight"] == 1
    assert not future.done()  # all answered while the worker was still busy
    _release(tight, future)


def test_health_answers_while_a_plan_request_waits(tight):
    """A request awaiting its plan must not block the event loop."""
    future = _busy(tight, 60.0)
    pool = tight.app_.state.pool
    pool.queue_size = 1  # room for exactly one plan request behind the sleeper
    try:
        result: dict = {}
        worker = threading.Thread(
            target=lambda: result.update(r=tight.post("/api/plan", json=small_problem()))
        )
        worker.start()
        time.sleep(0.2)
        assert tight.get("/api/health").status_code == 200
        assert worker.is_alive()  # answered while the plan request still waits
        _release(tight, future)  # the plan request then gets the worker
        worker.join(60)
        assert result["r"].status_code == 200
    finally:
        pool.queue_size = 0
        _release(tight, future)


def test_overrunning_plan_is_a_time_limit_failure(tight, monkeypatch):
    pool = tight.app_.state.pool
    # a "plan" that never ends: the pool must kill it at time_limit_s + grace
    monkeypatch.setattr(pool, "submit_plan",
                        lambda job, timeout=None: pool.submit(time.sleep, 60, timeout=timeout))
    t0 = time.perf_counter()
    r = tight.post("/api/plan", json=small_problem(time_limit_s=0.5))
    elapsed = time.perf_counter() - t0
    assert r.status_code == 200
    data = r.json()
    assert data["status"] == "failure" and data["reason"] == "time limit reached"
    assert data["path"] == [] and data["metrics"]["timed_out"] is True
    assert 0.9 <= elapsed < 30.0  # killed at limit + grace, not after the sleeper's 60 s
    monkeypatch.undo()
    assert tight.post("/api/plan", json=small_problem()).json()["status"] == "success"


def test_crashed_worker_gives_a_failure_and_the_pool_recovers(tight, monkeypatch):
    pool = tight.app_.state.pool
    crashes = pool.stats["crashes"]
    monkeypatch.setattr(pool, "submit_plan",
                        lambda job, timeout=None: pool.submit(os._exit, 7, timeout=timeout))
    r = tight.post("/api/plan", json=small_problem())
    assert r.status_code == 200
    data = r.json()
    assert data["status"] == "failure" and "crashed" in data["reason"]
    assert pool.stats["crashes"] == crashes + 1
    monkeypatch.undo()
    assert tight.get("/api/health").status_code == 200
    assert tight.post("/api/plan", json=small_problem()).json()["status"] == "success"


def test_engine_exception_is_not_a_500(tight, monkeypatch):
    pool = tight.app_.state.pool
    monkeypatch.setattr(pool, "submit_plan",
                        lambda job, timeout=None: pool.submit(divmod, 1, 0, timeout=timeout))
    r = tight.post("/api/plan", json=small_problem())
    assert r.status_code == 200
    assert r.json()["status"] == "failure" and r.json()["metrics"]["engine_error"] is True
    assert r.json()["reason"] == ENGINE_FAILURE  # logged; the internal message is not sent


def test_concurrent_requests_all_answer(client):
    """More clients than workers + queue can hold: every answer is a plan or a 503."""
    results: list[int] = []
    lock = threading.Lock()

    def one():
        r = client.post("/api/plan", json=small_problem(planner="rrt"))
        with lock:
            results.append(r.status_code)

    threads = [threading.Thread(target=one) for _ in range(12)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(60)
    assert len(results) == 12
    assert set(results) <= {200, 503}
    assert results.count(200) >= 2


def test_no_pool_before_the_lifespan(tmp_path):
    """Importing or creating the app starts nothing and touches no disk."""
    settings = make_settings(tmp_path, data_dir=tmp_path / "never")
    app = create_app(settings)
    assert app.state.pool is None
    assert not (tmp_path / "never").exists()
    client = TestClient(app)  # not entered: no lifespan
    assert client.get("/api/health").json()["in_flight"] == 0
    r = client.post("/api/plan", json=small_problem())
    assert r.status_code == 503


def test_a_job_left_waiting_too_long_is_a_503(tight, monkeypatch):
    pool = tight.app_.state.pool
    monkeypatch.setattr(tight.app_.state.settings, "queue_wait_s", 0.1)
    monkeypatch.setattr(pool, "queue_size", 1)
    future = _busy(tight, 60.0)
    r = tight.post("/api/plan", json=small_problem(time_limit_s=0.5))
    assert r.status_code == 503 and "retry-after" in r.headers
    assert not future.done()  # given up before the busy job ended, not after it
    assert pool.in_flight == 1  # the waiting job was dropped, not left queued
    _release(tight, future)
