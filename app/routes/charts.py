"""``/api/charts``: the chart library. Bundled cells are read-only; uploads are stored.

An upload is the chart's bytes as the request body (no form): a zip of an S-57 cell (its
``.000`` with the updates ``.001``...) or of a nav2 map (its ``.yaml`` with the image), a
GeoJSON, or a GeoPackage, told apart by their first bytes. It is extracted into a temp folder
(``app.chart_store``), opened once with the chart library in a planner worker, and only then
renamed into place. NOT FOR NAVIGATION.
"""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Path, Query, Request, Response
from fastapi.concurrency import run_in_threadpool

from planner.core.errors import PlanError

from ..chart_store import ChartEntry, ChartStore, ChartUploadError, ZipLimits
from ..jobs import UNREADABLE, describe_chart_file
from ..schemas import FieldError, Loc, MessageOut, ValidationErrorOut
from ..schemas.chart import (
    AIR_DRAFT_MAX,
    DRAFT_MAX,
    UKC_MAX,
    ChartEntryOut,
    ChartFieldsIn,
    ChartInfoOut,
    ChartList,
    ChartSaved,
    vessel_fields,
)
from ..settings import Settings
from ..store import NAME_PATTERN, StoreError
from .common import ClientGone, in_worker, settings_of, worker_refusal

router = APIRouter(tags=["charts"])

ChartIdPath = Annotated[str, Path(pattern=NAME_PATTERN, description="letters, digits, '_' "
                                  "and '-'; at most 64 characters (a bundled cell: its name)")]
_ERRORS: dict = {
    404: {"model": MessageOut, "description": "no such chart"},
    422: {"model": ValidationErrorOut, "description": "invalid id, or the chart cannot be read"},
}
_WRITE_ERRORS: dict = {
    **_ERRORS,
    403: {"model": MessageOut, "description": "bundled charts are read-only"},
    413: {"model": ValidationErrorOut, "description": "upload over max_chart_bytes"},
    507: {"model": MessageOut, "description": "the store is full or the disk failed"},
}
_UPLOAD_BODY = {
    "description": "the chart's bytes: a zip of an S-57 cell (.000 with its updates .001...) "
    "or of a nav2 map (.yaml with its PGM/PNG image), a GeoJSON, or a GeoPackage",
    "required": True,
    "content": {t: {"schema": {"type": "string", "format": "binary"}} for t in (
        "application/zip", "application/geo+json", "application/geopackage+sqlite3",
        "application/octet-stream")},
}


def charts_of(request: Request) -> ChartStore:
    return request.app.state.charts


def chart_entry(request: Request, chart_id: str, loc: Loc) -> ChartEntry:
    """The library's chart ``chart_id`` for a request body's field at ``loc``: an unknown id
    is a 422 there (the schema cannot know the library's contents)."""
    try:
        return charts_of(request).entry(chart_id)
    except StoreError as exc:
        raise FieldError(loc, exc.message) from None


def zip_limits(settings: Settings) -> ZipLimits:
    return ZipLimits(settings.max_chart_members, settings.max_chart_member_bytes,
                     settings.max_chart_unzipped_bytes, settings.max_chart_ratio)


def _too_large(size: int, cap: int) -> FieldError:
    return FieldError(("body",), f"chart upload of {size} bytes is over the limit of {cap} "
                      "bytes", status=413, type="too_large")


async def read_upload(request: Request, cap: int) -> bytes:
    """The request body, refused (413) as soon as it passes ``cap`` bytes."""
    declared = request.headers.get("content-length", "")
    if declared.isdigit() and int(declared) > cap:
        raise _too_large(int(declared), cap)
    chunks, size = [], 0
    async for chunk in request.stream():
        size += len(chunk)
        if size > cap:
            raise _too_large(size, cap)
        chunks.append(chunk)
    return b"".join(chunks)


async def describe(request: Request, path: str, loc: Loc, vessel: tuple = ()) -> dict:
    """``planner.chart_worlds.describe_chart`` of ``path`` in a planner worker (reading a
    chart is the chart library's work, in a memory-capped process): a chart that does not
    read is a 422 at ``loc`` with the library's message, out of memory a 413."""
    try:
        return await in_worker(request, describe_chart_file, path, vessel)
    except PlanError as exc:
        if exc.field == UNREADABLE:
            raise FieldError(loc, exc.message) from None
        raise worker_refusal(exc) from None


@router.get("/charts", response_model=ChartList, summary="List charts")
def list_charts(request: Request) -> ChartList:
    """Every bundled chart, then every stored one (id, name, kind, source). Not for
    navigation."""
    return ChartList(charts=[ChartEntryOut(**e.to_dict())
                             for e in charts_of(request).list_charts()])


@router.get("/charts/{chart_id}", response_model=ChartInfoOut, responses=_ERRORS,
            summary="Describe a chart")
async def get_chart(
    chart_id: ChartIdPath, request: Request,
    draft: Annotated[float | None, Query(ge=0, le=DRAFT_MAX, allow_inf_nan=False,
                                         description="S-57: count the hazards for this "
                                         "draft, m (default: the WAM-V 20's)")] = None,
    ukc: Annotated[float | None, Query(ge=0, le=UKC_MAX, allow_inf_nan=False,
                                       description="S-57: under-keel clearance, m "
                                       "(default 0.5)")] = None,
    air_draft: Annotated[float | None, Query(gt=0, le=AIR_DRAFT_MAX, allow_inf_nan=False,
                                             description="S-57: air draft, m (default: the "
                                             "WAM-V 20's)")] = None,
) -> ChartInfoOut | Response:
    """The chart's name, scale, edition and update, bounds, and hazard counts per class
    (on a cell, for the vessel's draft), with its provenance and NOT FOR NAVIGATION. Read
    in a planner worker (a cell takes about a second the first time)."""
    entry = charts_of(request).entry(chart_id)
    given = {k: v for k, v in (("draft", draft), ("ukc", ukc), ("air_draft", air_draft))
             if v is not None}
    vessel = vessel_fields(ChartFieldsIn(**given))
    try:
        info = await describe(request, str(entry.path), ("path", "chart_id"), vessel)
    except ClientGone:
        return Response(status_code=499)
    return ChartInfoOut(id=chart_id, **info)


@router.put(
    "/charts/{chart_id}", response_model=ChartSaved,
    responses={201: {"model": ChartSaved}, **_WRITE_ERRORS},
    openapi_extra={"requestBody": _UPLOAD_BODY}, summary="Store a chart",
)
async def put_chart(chart_id: ChartIdPath, request: Request, response: Response
                    ) -> ChartSaved | Response:
    """Create (201) or replace (200) a stored chart. The body is checked before anything is
    kept: its size (``max_chart_bytes``, 413); a zip's members (count, sizes, compression
    ratio, names that would leave the folder, links: 422) before they are extracted; then
    the chart is opened once with the chart library in a worker (a broken file, a ``.000``
    that is not an ENC, a nav2 YAML pointing outside its folder: 422 naming the problem).
    Only a chart that reads is renamed into place; a failed upload leaves nothing."""
    settings = settings_of(request)
    store = charts_of(request)
    if store.is_bundled(chart_id):
        raise StoreError(403, f"chart {chart_id!r} is bundled and read-only")
    data = await read_upload(request, settings.max_chart_bytes)
    try:
        staged = await run_in_threadpool(store.stage, chart_id, data, zip_limits(settings))
    except ChartUploadError as exc:
        raise FieldError(("body",), str(exc)) from None
    try:
        info = await describe(request, str(staged.main), ("body",))
        entry, created = await run_in_threadpool(store.commit, staged)
    except ClientGone:
        return Response(status_code=499)  # nothing stored, nobody to tell
    finally:
        store.discard(staged)  # gone already when it was committed
    response.status_code = 201 if created else 200
    return ChartSaved(created=created, chart=ChartEntryOut(**entry.to_dict()),
                      info=ChartInfoOut(id=chart_id, **info))


@router.delete("/charts/{chart_id}", status_code=204,
               responses={**_ERRORS, 403: _WRITE_ERRORS[403]}, summary="Delete a stored chart")
def delete_chart(chart_id: ChartIdPath, request: Request) -> Response:
    charts_of(request).delete(chart_id)
    return Response(status_code=204)
