"""``GET /api/planners``: planners and every parameter's type, default and range."""

from __future__ import annotations

from fastapi import APIRouter, Request

from ..schemas import PlannersResponse, planners_response

router = APIRouter(tags=["planners"])


@router.get("/planners", response_model=PlannersResponse, summary="Planners and parameters")
async def planners(request: Request) -> PlannersResponse:
    """Generated from the request models, so the ranges are exactly what is validated."""
    return planners_response(request.app.state.settings.max_time_limit_s)
