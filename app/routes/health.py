"""``GET /api/health``: answers at once, whatever the workers are doing."""

from __future__ import annotations

from fastapi import APIRouter, Request

from planner import __version__

from ..schemas import Health

router = APIRouter(tags=["health"])


@router.get("/health", response_model=Health, summary="Liveness and pool occupancy")
async def health(request: Request) -> Health:
    """Never waits on the pool: it only reads two counters."""
    pool = getattr(request.app.state, "pool", None)
    settings = request.app.state.settings
    return Health(
        status="ok",
        version=__version__,
        workers=settings.workers,
        in_flight=0 if pool is None else pool.in_flight,
        capacity=settings.workers + settings.queue_size if pool is None else pool.capacity,
    )
