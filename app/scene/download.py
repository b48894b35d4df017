"""The scene's download button: the current path (and sailed track) as an export file, in
the formats planner.export can write here (and, for a maze without an origin, the ones
that need none), or the world planned on as a nav2 map (``BUNDLES['nav2']``: the YAML and
its PGM in a zip)."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

from planner import export
from planner.world.georef import GeoError


def formats_here() -> tuple[str, ...]:
    """The formats planner.export can write here (their libraries installed): the files of
    one format each, then the bundles (the nav2 world)."""
    return tuple(name for name, fmt in (*export.FORMATS.items(), *export.BUNDLES.items())
                 if not export.missing_modules(fmt))


FORMAT_CHOICES = formats_here()  # the scene never offers another
DEFAULT_FORMAT = "mcap"


def writable(has_origin: bool) -> tuple[str, ...]:
    """The formats a maze can be downloaded in: those written here, the geographic ones
    only for a maze with an origin (lat, lon, heading)."""
    return tuple(name for name in FORMAT_CHOICES
                 if has_origin or not export.format_named(name).geographic)  # fmt: skip


def geographic() -> tuple[str, ...]:
    """The formats written here that need the maze's origin."""
    return tuple(name for name in FORMAT_CHOICES if export.format_named(name).geographic)


def download_path(session: Any, fmt_name: str) -> bool:
    """Send the session's last successful path to its browser as a ``fmt_name`` file;
    a notification says why when it cannot (no path, no origin, a library missing)."""
    with session.lock:
        result, mission = session.result, session.mission
        maze = replace(session.maze(), origin=getattr(session, "origin", None))
        radius = float(session.form.robot_radius)
    if result is None or not result.ok:
        session.notify("Nothing to download", "plan a path first", error=True)
        return False
    fmt = export.FORMATS.get(fmt_name) or export.BUNDLES.get(fmt_name)
    if fmt is None or fmt_name not in FORMAT_CHOICES:
        session.notify("Cannot download", f"{fmt_name!r} is not a format this install writes "
                       f"(it writes {', '.join(FORMAT_CHOICES) or 'none'})", error=True)
        return False
    sailed = None
    if mission is not None and len(mission.desired_path) == len(result.path):
        sailed = mission  # the track sailed along this very path
    try:
        data = export.mission_data(
            maze, result.path, radius,
            sailed=None if sailed is None else sailed.real_path,
            sailed_times=None if sailed is None else sailed.times,
        )
        content = export.render(fmt, data)
    except (export.ExportError, GeoError, ValueError) as exc:
        session.notify(f"Cannot write {fmt.suffix}", str(exc), error=True)
        return False
    # saved at once: no link left in a notification over the drawing
    name = fmt.filename(maze.name)
    session.client.send_file_download(name, content, save_immediately=True)
    session.ui.set_status(f"downloaded {name} ({fmt.title}, {len(content) / 1024:.0f} kB)",
                          "ok")  # fmt: skip
    return True
