"""Paths out of the lab: mission, map and ROS files, each written by the library made for it.

=========== ============================================ ===================== ==========
suffix      format                                       library               geographic
=========== ============================================ ===================== ==========
.plan       QGroundControl plan (JSON)                   pyproj                yes
.waypoints  QGC WPL 110 (ArduPilot, Mission Planner)     pymavlink, pyproj     yes
.geojson    RFC 7946 FeatureCollection, LineString       geojson, pyproj       yes
.gpx        GPX 1.1 route (+ sailed track)               gpxpy, pyproj         yes
.mcap       ROS 2 nav_msgs/msg/Path, frame ``map``       rosbags               no
.yaml       ROS nav2 map_server map of the world         PyYAML, Pillow        no
            (YAML + PGM beside it)
=========== ============================================ ===================== ==========

The libraries are part of the base install (``pip install -e .``); a geographic format
needs the maze's ``origin`` (:mod:`planner.world.georef`).

:data:`FORMATS` are the formats of one file each (what the scene's download button and the
API offer today); :data:`BUNDLES` the formats of several files (the nav2 map: the YAML and
its image), which :func:`write` writes beside each other and :func:`render` gives as a zip.
:func:`format_of` (by suffix) and :func:`format_named` know both.
"""

from __future__ import annotations

import importlib.util
import io
import os
import re
import tempfile
import zipfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from planner.export.data import MissionData, mission_data
from planner.export.geo import write_geojson, write_gpx
from planner.export.mission import write_qgc_plan, write_qgc_wpl
from planner.export.nav2 import IMAGE_SUFFIX, write_nav2_map
from planner.export.ros import write_mcap
from planner.world.georef import GeoError


class ExportError(ValueError):
    """An export cannot be made: unknown format, no origin, or a library not installed."""


@dataclass(frozen=True)
class Format:
    name: str
    suffix: str
    title: str
    media_type: str
    modules: tuple[str, ...]
    geographic: bool
    write: Callable[[MissionData, Path], None]
    companions: tuple[str, ...] = ()  # suffixes of the files written beside the target

    @property
    def download_suffix(self) -> str:
        """The suffix of what :func:`render` gives: the file's own, or ``.zip`` for a
        format of several files."""
        return ".zip" if self.companions else self.suffix

    def filename(self, stem: str) -> str:
        """The name of a download of this format: ``stem`` and :attr:`download_suffix`."""
        return f"{stem}{self.download_suffix}"


FORMATS: dict[str, Format] = {f.name: f for f in (
    Format("plan", ".plan", "QGroundControl plan", "application/json", ("pyproj",), True,
           write_qgc_plan),
    Format("waypoints", ".waypoints", "QGC WPL 110 mission", "text/plain",
           ("pymavlink", "pyproj"), True, write_qgc_wpl),
    Format("geojson", ".geojson", "GeoJSON (RFC 7946)", "application/geo+json",
           ("geojson", "pyproj"), True, write_geojson),
    Format("gpx", ".gpx", "GPX 1.1 route and track", "application/gpx+xml",
           ("gpxpy", "pyproj"), True, write_gpx),
    Format("mcap", ".mcap", "ROS 2 nav_msgs/Path (MCAP)", "application/octet-stream",
           ("rosbags",), False, write_mcap),
)}
BUNDLES: dict[str, Format] = {f.name: f for f in (
    Format("nav2", ".yaml", "nav2 map (map_server YAML + PGM)", "application/zip",
           ("yaml", "PIL"), False, write_nav2_map, companions=(IMAGE_SUFFIX,)),
)}
SUFFIXES = {f.suffix: f for f in (*FORMATS.values(), *BUNDLES.values())}


def format_named(name: str) -> Format:
    """The format of a name (``plan`` ... ``mcap``, ``nav2``)."""
    fmt = FORMATS.get(name) or BUNDLES.get(name)
    if fmt is None:
        raise ExportError(f"unknown export format {name!r}: use one of "
                          f"{', '.join([*FORMATS, *BUNDLES])}")
    return fmt


def format_of(target: str | os.PathLike) -> Format:
    """The format a file name asks for, by its suffix."""
    suffix = Path(target).suffix.lower()
    if suffix not in SUFFIXES:
        raise ExportError(f"unknown export format {suffix or Path(target).name!r}: use one of "
                          f"{', '.join(SUFFIXES)}")
    return SUFFIXES[suffix]


def missing_modules(fmt: Format) -> list[str]:
    return [m for m in fmt.modules if importlib.util.find_spec(m) is None]


def check_format(fmt: Format, *, has_origin: bool) -> None:
    """Raise ``ExportError`` now, before any planning, if ``fmt`` cannot be written."""
    missing = missing_modules(fmt)
    if missing:
        raise ExportError(f"writing {fmt.suffix} ({fmt.title}) needs {', '.join(missing)}: "
                          f"reinstall rrt-gpmp2 (pip install -e .), whose base install has them")
    if fmt.geographic and not has_origin:
        raise ExportError(f"{fmt.suffix} ({fmt.title}) is geographic and the maze has no "
                          "origin: add \"origin\": {\"lat\", \"lon\", \"heading_deg\"} to the "
                          "maze JSON or pass --origin LAT LON [HEADING]")


def _write_to(fmt: Format, data: MissionData, target: Path) -> None:
    """``fmt``'s writer, its ``GeoError`` as an ``ExportError``."""
    try:
        fmt.write(data, target)
    except GeoError as exc:
        raise ExportError(str(exc)) from None


def write(target: str | os.PathLike, data: MissionData) -> Path:
    """Write ``data`` to ``target`` in the format its suffix names, atomically: a temp file
    in the same folder, then a rename (a format of several files writes each of them so
    itself, its companions first)."""
    target = Path(target)
    fmt = format_of(target)
    check_format(fmt, has_origin=data.origin is not None)
    target.parent.mkdir(parents=True, exist_ok=True)
    if fmt.companions:
        _write_to(fmt, data, target)
        return target
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    os.close(fd)
    try:
        _write_to(fmt, data, Path(tmp))
        os.chmod(tmp, 0o644)
        os.replace(tmp, target)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return target


def written_files(fmt: Format, target: str | os.PathLike) -> list[Path]:
    """The files :func:`write` makes for ``target``: it, then its companions."""
    target = Path(target)
    return [target, *(target.with_suffix(s) for s in fmt.companions)]


def _stem(name: str) -> str:
    """A file stem of a mission's name (letters, digits, ``._-``)."""
    return re.sub(r"[^A-Za-z0-9._-]+", "_", name).strip("._") or "export"


def render(fmt: Format, data: MissionData) -> bytes:
    """The file's bytes (for an HTTP answer or a download button); a format of several
    files as a zip of them (named after the mission), :attr:`Format.download_suffix`."""
    check_format(fmt, has_origin=data.origin is not None)
    with tempfile.TemporaryDirectory() as tmp:
        target = Path(tmp) / f"{_stem(data.name) if fmt.companions else 'export'}{fmt.suffix}"
        _write_to(fmt, data, target)
        if not fmt.companions:
            return target.read_bytes()
        buf = io.BytesIO()
        with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as archive:
            for path in written_files(fmt, target):
                archive.write(path, path.name)
        return buf.getvalue()


__all__ = ["BUNDLES", "FORMATS", "ExportError", "Format", "MissionData", "check_format",
           "format_named", "format_of", "mission_data", "render", "write", "written_files"]
