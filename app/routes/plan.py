"""``POST /api/plan``: one planning problem in, the plan (or why there is none) out."""

from __future__ import annotations

import logging
import time

from fastapi import APIRouter, Request
from fastapi.concurrency import run_in_threadpool
from fastapi.responses import Response

from planner.core.errors import PlanError

from ..jobs import ENGINE_FAILURE, JobTimeoutError, WorkerCrashError, run_chart_plan
from ..schemas import (
    MessageOut,
    PlanRequest,
    PlanResponse,
    ValidationErrorOut,
    plan_error,
    to_plan_job,
)
from ..schemas.plan import to_chart_plan_job
from .charts import chart_entry
from .common import (
    ClientGone,
    OverloadedError,
    await_job,
    json_response,
    pool_of,
    render,
    resolver,
    settings_of,
    store_of,
)

log = logging.getLogger(__name__)
router = APIRouter(tags=["plan"])

ERROR_RESPONSES: dict = {
    413: {"model": ValidationErrorOut, "description": "maze or request body too large"},
    422: {"model": ValidationErrorOut, "description": "a field is invalid (loc names it)"},
    503: {"model": MessageOut, "description": "all workers busy; see Retry-After"},
}


def failure(planner: str, reason: str, elapsed_ms: float, **metrics: object) -> dict:
    """A ``failure`` answer made by the server (timeout, crashed worker), not by the engine."""
    return {
        "status": "failure",
        "reason": reason,
        "path": [],
        "metrics": {"planner": planner, "success": False, "total_ms": elapsed_ms, **metrics},
        "trace": None,
    }


@router.post(
    "/plan", response_model=PlanResponse, responses=ERROR_RESPONSES, summary="Plan a path"
)
async def post_plan(body: PlanRequest, request: Request) -> Response:
    """Plan from ``start`` to ``goal``; ``status: failure`` (with ``reason``) is a valid answer.

    Runs in a worker process: the time limit is capped by the server, and a plan that overruns
    it by more than the grace is stopped and answered as ``time limit reached``. On a chart
    (``chart_id``) the worker also reads the chart's window (cached per worker; its time is
    ``chart_load_s`` on top of the limit), and the answer adds ``path_geo``, ``provenance``
    and the NOT FOR NAVIGATION ``notice``.
    """
    settings = settings_of(request)
    t0 = time.perf_counter()
    if body.chart_id is not None:
        entry = chart_entry(request, body.chart_id, ("body", "chart_id"))
        job = to_chart_plan_job(body, entry, max_time_limit_s=settings.max_time_limit_s)
        hard = job.params.time_limit_s + settings.plan_grace_s + settings.chart_load_s
        future = pool_of(request).submit(run_chart_plan, job, timeout=hard)
    else:
        job = await run_in_threadpool(
            to_plan_job, body, resolver(store_of(request)), cap=settings.cell_cap,
            max_time_limit_s=settings.max_time_limit_s,
        )
        hard = job.params.time_limit_s + settings.plan_grace_s
        future = pool_of(request).submit_plan(job, timeout=hard)
    pool = pool_of(request)
    try:
        result = await await_job(future, settings, hard, request, pool)
    except ClientGone:
        log.info("plan dropped: the client went away")
        return Response(status_code=499)  # nobody reads it
    except PlanError as exc:
        raise plan_error(exc) from None
    except JobTimeoutError:
        data = failure(job.params.planner, "time limit reached", _ms(t0), timed_out=True)
    except WorkerCrashError as exc:
        log.error("plan crashed its worker: %s", exc)
        data = failure(job.params.planner, f"the planner crashed ({exc}); the worker was "
                       "restarted", _ms(t0), crashed=True)
    except OverloadedError:
        raise
    except Exception:  # the job runner answers engine defects itself; this is the last net
        log.exception("the engine raised on a plan request")
        data = failure(job.params.planner, ENGINE_FAILURE, _ms(t0), engine_error=True)
    else:
        if isinstance(result, dict):  # a chart plan's answer, made in the worker
            payload = await run_in_threadpool(render, result)
            metrics = result["metrics"]
        elif body.trace:
            payload = await run_in_threadpool(lambda: render(result.to_dict(include_trace=True)))
            metrics = result.metrics
        else:
            payload, metrics = render(result.to_dict(include_trace=False)), result.metrics
        return json_response(payload, headers=_timing(t0, metrics.get("total_ms")))
    return json_response(render(data), headers=_timing(t0, None))


def _ms(t0: float) -> float:
    return (time.perf_counter() - t0) * 1e3


def _timing(t0: float, engine_ms: object) -> dict:
    """``Server-Timing``: the whole request and, when known, the engine's own time."""
    parts = [f"total;dur={_ms(t0):.1f}"]
    if isinstance(engine_ms, (int, float)):
        parts.append(f"engine;dur={engine_ms:.1f}")
    return {"Server-Timing": ", ".join(parts)}
