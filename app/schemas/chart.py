"""Charts: the chart fields a plan or an export takes (``ChartFieldsIn``), the library's
answers, and ``to_chart_job`` (the window and vessel a worker loads). Not for navigation.

The chart readers (GDAL, rasterio) are imported only when a request needs them, never when
the API starts.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import AfterValidator, BaseModel, Field

from planner.usv.params import DEFAULT_VESSEL, mission_radius, vessel

from ..chart_store import ChartEntry
from ..jobs import ChartJob
from ..store import NAME_PATTERN
from .common import RESOLUTION_MAX, RESOLUTION_MIN, FieldError, Loc, StrictModel, unit_extra

NOT_FOR_NAVIGATION = "NOT FOR NAVIGATION"  # planner.world.charts.NOT_FOR_NAVIGATION's words
DEFAULT_CHART_RESOLUTION = 5.0  # m per cell: planner.world.charts.frame.DEFAULT_RESOLUTION
DRAFT_MAX = 30.0  # m: deeper than any ship afloat
UKC_MAX = 30.0  # m
AIR_DRAFT_MAX = 200.0  # m: higher than any mast
_BOAT = vessel(DEFAULT_VESSEL).params


def _latitude(point: list[float]) -> list[float]:
    if not -90 <= point[0] <= 90:
        raise ValueError(f"latitude {point[0]:g} is outside [-90, 90]: give [lat, lon]")
    return point


def _bbox(box: list[float]) -> list[float]:
    lon0, lat0, lon1, lat1 = box
    if not (lon0 < lon1 and lat0 < lat1 and lat0 > -90 and lat1 < 90):
        raise ValueError("bbox must be [lon_min, lat_min, lon_max, lat_max] with lon_min < "
                         "lon_max and -90 < lat_min < lat_max < 90")
    return box


Degrees = Annotated[float, Field(ge=-180, le=180, allow_inf_nan=False)]
LatLon = Annotated[list[Degrees], Field(min_length=2, max_length=2,
                                        description="[lat, lon], degrees (WGS84)"),
                   AfterValidator(_latitude)]
BBox = Annotated[list[Degrees], Field(min_length=4, max_length=4), AfterValidator(_bbox)]
ChartId = Annotated[str, Field(
    pattern=NAME_PATTERN,
    description="a chart in the library (GET /api/charts); a well-formed id that is not "
    "there is a 422 naming this field")]
Metres = Annotated[float, Field(allow_inf_nan=False, json_schema_extra=unit_extra("m"))]


class ChartFieldsIn(StrictModel):
    """The chart a request plans or exports on: which chart, the window cut from it, and the
    vessel whose hazards it keeps clear of (every one optional but ``chart_id``)."""

    chart_id: ChartId | None = Field(
        None, description="a chart of the library (instead of maze / maze_id): a bundled ENC "
        "cell or a stored upload. NOT FOR NAVIGATION")
    bbox: BBox | None = Field(
        None, description="with chart_id: the window to plan in, [lon_min, lat_min, lon_max, "
        "lat_max] degrees (the GIS order); default the whole chart. Not for a nav2 map")
    resolution: float | None = Field(
        None, ge=RESOLUTION_MIN, le=RESOLUTION_MAX, allow_inf_nan=False,
        json_schema_extra=unit_extra("m"),
        description=f"with chart_id: the raster's cell size, m (default "
        f"{DEFAULT_CHART_RESOLUTION:g}); the window at it must fit the work budget. Not for a "
        "nav2 map (its own resolution)")
    draft: Metres | None = Field(
        None, ge=0, le=DRAFT_MAX, description=f"with chart_id: the vessel's draft, m "
        f"(default: the vessel preset's, {_BOAT.draft:g} for the WAM-V 20); depths under "
        "draft + ukc are hazards")
    ukc: Metres | None = Field(
        None, ge=0, le=UKC_MAX, description="with chart_id: under-keel clearance kept beyond "
        "the draft, m (default: the chart library's, 0.5)")
    air_draft: Metres | None = Field(
        None, gt=0, le=AIR_DRAFT_MAX, description=f"with chart_id: the vessel's height above "
        f"the water, m, against bridges and overhead cables (default: the vessel preset's, "
        f"{_BOAT.air_draft:g} for the WAM-V 20; null: unknown, so every bridge and cable is "
        "a hazard)")

    def chart_only_fields(self) -> list[str]:
        """The chart fields given, which a request without ``chart_id`` may not have."""
        names = ("bbox", "resolution", "draft", "ukc", "air_draft")
        return [n for n in names if n in self.model_fields_set]


# ----------------------------------------------------------------------------- answers
class ChartEntryOut(BaseModel):
    id: str = Field(description="what chart_id names")
    name: str = Field(description="the chart's file name without its suffix (a cell's name)")
    kind: Literal["s57", "gis", "nav2"] = Field(
        description="s57: an S-57 ENC cell with its updates; gis: a GeoJSON or GeoPackage "
        "layer of land or obstacle polygons; nav2: a ROS nav2 map (YAML + image)")
    source: Literal["bundled", "stored"]
    read_only: bool = Field(description="bundled charts cannot be replaced or deleted")


class ChartList(BaseModel):
    charts: list[ChartEntryOut]
    notice: str = Field(NOT_FOR_NAVIGATION, description="charts here are not for navigation")


class ChartInfoOut(BaseModel):
    """``planner.chart_worlds.describe_chart``: what the chart is and what it holds."""

    id: str
    kind: Literal["s57", "gis", "nav2"]
    name: str = Field(description="the cell's name, or the file's")
    bounds: list[float] | None = Field(
        description="[lon_min, lat_min, lon_max, lat_max] of the data coverage (null for a "
        "nav2 map, which is not geo-referenced)")
    hazards: dict[str, int] = Field(
        description="features per class: on a cell, what the vessel keeps clear of for the "
        "draft asked (every class of the contract, 0 when none); a GIS layer: its features; a "
        "nav2 map: occupied and unknown cells")
    provenance: dict[str, Any] = Field(description="where the chart comes from")
    notice: str = Field(description="NOT FOR NAVIGATION")
    scale: int | None = Field(None, description="S-57: the compilation scale, 1:scale")
    edition: int | None = Field(None, description="S-57: the edition")
    update: int | None = Field(None, description="S-57: the last update applied")
    issue_date: str | None = Field(None, description="S-57: the issue date of that update")
    vessel: dict[str, Any] | None = Field(None, description="S-57: the draft, ukc and air "
                                          "draft the hazard counts are for")
    size: list[int] | None = Field(None, description="nav2: [width, height] in cells")
    resolution: float | None = Field(None, description="nav2: metres per cell")


class ChartSaved(BaseModel):
    created: bool
    chart: ChartEntryOut
    info: ChartInfoOut


# ----------------------------------------------------------------------------- the job
def vessel_fields(fields: ChartFieldsIn) -> tuple[tuple[str, Any], ...]:
    """The vessel fields the request gives, as ``planner.charts_mission.chart_vessel``'s
    keywords (``air_draft`` given as null: unknown)."""
    out = [(n, getattr(fields, n)) for n in ("draft", "ukc") if getattr(fields, n) is not None]
    if "air_draft" in fields.model_fields_set:
        out.append(("air_draft", fields.air_draft))
    return tuple(out)


def chart_radius(robot_radius: float | None, preset: str = DEFAULT_VESSEL) -> float:
    """The robot radius on a chart: the request's, else the preset's mission radius (the
    hull's reach plus the tracking margin, as ``chart_vessel`` and ``simulate`` use)."""
    if robot_radius is not None:
        return float(robot_radius)
    return float(mission_radius(vessel(preset).params))


def to_chart_job(fields: ChartFieldsIn, entry: ChartEntry, *, radius: float,
                 preset: str = DEFAULT_VESSEL, prefix: Loc = ("body",)) -> ChartJob:
    """The window and vessel a worker loads for ``entry`` (which sizes the window against
    the cell cap and the work budget before it reads the chart: ``app.jobs.chart_world``).
    A nav2 map takes no ``bbox`` or ``resolution``: a ``FieldError`` at the one given."""
    if entry.kind == "nav2":
        for name in ("bbox", "resolution"):
            if getattr(fields, name) is not None:
                raise FieldError((*prefix, name), f"chart {entry.id!r} is a nav2 map: it is "
                                 f"not geo-referenced and has its own resolution ({name} "
                                 "does not apply)")
    bbox = None if fields.bbox is None else tuple(fields.bbox)
    return ChartJob(str(entry.path), bbox, float(fields.resolution or DEFAULT_CHART_RESOLUTION),
                    preset, (*vessel_fields(fields), ("radius", radius)))
