"""``POST /api/simulate``: sail the simulated WAM-V 20 along a path (or a fresh plan)."""

from __future__ import annotations

import logging
import time
from dataclasses import replace

from fastapi import APIRouter, Request
from fastapi.concurrency import run_in_threadpool
from fastapi.responses import Response

from planner.core.errors import PlanError

from ..jobs import SIM_FAILURE, JobTimeoutError, PlanJob, SimJob, WorkerCrashError, simulate_chart
from ..schemas import SimulateRequest, SimulateResponse, plan_error, to_sim_job
from ..schemas.simulate import to_chart_sim_job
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
from .plan import ERROR_RESPONSES

log = logging.getLogger(__name__)
router = APIRouter(tags=["simulate"])


def _failure(reason: str, path: list | None = None) -> dict:
    return {"status": "failure", "reason": reason, "path": path or [], "plan": None,
            "mission": None}


def for_the_hull(job: SimJob, plan: PlanJob) -> SimJob:
    """``job`` (whose plan is ``plan``) planning with the vessel's mission radius
    (``planner.usv.mission_radius``: the hull's reach + the tracking margin, or the maze's
    radius if larger) instead of the maze's default robot radius: a plan request that names
    no radius plans for the hull."""
    from planner.usv import mission_radius, vessel

    radius = mission_radius(vessel(job.vessel).params, plan.maze.robot_radius)
    return replace(job, plan=replace(plan, params=replace(plan.params, robot_radius=radius)))


@router.post(
    "/simulate", response_model=SimulateResponse, responses=ERROR_RESPONSES,
    summary="Simulate a USV mission",
)
async def post_simulate(body: SimulateRequest, request: Request) -> Response:
    """Plan (if given a ``plan`` request), then run LOS guidance + autopilot + 3-DOF dynamics.

    ``mission`` is ``MissionResult.to_dict()``: times, states, thrusts, real path, cross-track
    error, reached goal, hull collision and the wayfinding score. ``status: failure`` means
    no mission was sailed (the plan failed, or the run overran its time budget). A ``plan``
    that names no ``robot_radius`` plans with the vessel's (``for_the_hull``). A ``plan`` on a
    chart (``chart_id``) is made on the chart in the worker, and the answer adds
    ``path_geo``, ``sailed_geo``, ``provenance`` and the NOT FOR NAVIGATION ``notice``.
    """
    settings = settings_of(request)
    t0 = time.perf_counter()
    hard = settings.sim_time_limit_s + settings.plan_grace_s
    if body.plan is not None and body.plan.chart_id is not None:
        entry = chart_entry(request, body.plan.chart_id, ("body", "plan", "chart_id"))
        job, chart = to_chart_sim_job(body, entry, max_time_limit_s=settings.max_time_limit_s)
        hard += chart.params.time_limit_s + settings.chart_load_s
        future = pool_of(request).submit(simulate_chart, job, chart, timeout=hard)
    else:
        job = await run_in_threadpool(
            to_sim_job, body, resolver(store_of(request)), cap=settings.cell_cap,
            max_time_limit_s=settings.max_time_limit_s,
        )
        if job.plan is not None and body.plan is not None and body.plan.robot_radius is None:
            job = for_the_hull(job, job.plan)
        if job.plan is not None:
            hard += job.plan.params.time_limit_s
        future = pool_of(request).submit_simulation(job, timeout=hard)
    pool = pool_of(request)
    try:
        data = await await_job(future, settings, hard, request, pool)
    except ClientGone:
        log.info("simulation dropped: the client went away")
        return Response(status_code=499)
    except PlanError as exc:
        raise plan_error(exc, ("body", "plan")) from None
    except JobTimeoutError:
        data = _failure("time limit reached")
    except WorkerCrashError as exc:
        log.error("simulation crashed its worker: %s", exc)
        data = _failure(f"the simulator crashed ({exc}); the worker was restarted")
    except OverloadedError:
        raise
    except Exception:  # the job runner answers engine defects itself; this is the last net
        log.exception("the engine raised on a simulate request")
        data = _failure(SIM_FAILURE)
    ms = (time.perf_counter() - t0) * 1e3
    payload = await run_in_threadpool(render, data)
    return json_response(payload, headers={"Server-Timing": f"total;dur={ms:.1f}"})
