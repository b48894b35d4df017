"""The chart library: the bundled cells (read-only, ``mazes/charts/<cell>/``) plus the charts
uploaded to the store's folder (``<charts dir>/<id>/``). Not for navigation.

The interface the API and the scene use:

- ``list_charts() -> list[ChartEntry]``: every bundled chart, then every stored one (an id
  that is both is the bundled one); a :class:`ChartEntry` names the file to open.
- ``chart_path(chart_id) -> Path``: that file; ``StoreError`` 404 for an unknown id, 422 for
  a malformed one.
- ``stage(chart_id, data, limits)`` / ``commit(staged)`` / ``discard(staged)``: an upload,
  extracted into a temp folder beside the store (a zip checked member by member against
  :class:`ZipLimits`, traversal and symlinks before anything is written), proven readable by
  the caller (``planner.chart_worlds.describe_chart``, in a worker), then renamed into place:
  nothing is ever half-stored. ``delete(chart_id)``.

Ids match ``app.store.NAME_PATTERN``, so an id can never leave the folder. Writes take one
lock (a thread lock plus ``flock`` on the folder). No engine and no chart library is loaded
here: kinds are told by suffix and magic bytes, the files are read by the planner's readers.
"""

from __future__ import annotations

import contextlib
import io
import logging
import os
import secrets
import shutil
import stat
import threading
import zipfile
from dataclasses import dataclass
from pathlib import Path, PurePosixPath

from planner.world.maze import BUNDLED_DIR

from .store import NAME_PATTERN, StoreError, folder_lock, valid_name

log = logging.getLogger(__name__)

BUNDLED_CHARTS_DIR = BUNDLED_DIR / "charts"
# the file a chart is opened by, in order of precedence, and its kind
MAIN_SUFFIXES: dict[str, str] = {".000": "s57", ".yaml": "nav2", ".yml": "nav2",
                                 ".gpkg": "gis", ".geojson": "gis"}
ZIP_KINDS = ("s57", "nav2")  # what a zip may hold (GIS files come as themselves)
_TEMP, _OLD = ".tmp-", ".old-"  # prefixes of an upload in progress and of a replaced chart
_CHUNK = 1 << 16
_SMALL = 1 << 20  # bytes: a member (or archive) this small is never a bomb, whatever its ratio


class ChartUploadError(ValueError):
    """The uploaded bytes are not a chart the store takes (answered 422 at ``body``)."""


@dataclass(frozen=True)
class ChartEntry:
    """A chart of the library: ``id`` (what requests name), ``name`` (its main file's stem:
    the cell name for a cell), ``kind`` (``s57``, ``gis`` or ``nav2``), ``source``
    (``bundled`` or ``stored``) and ``path``, the file to open."""

    id: str
    name: str
    kind: str
    source: str
    path: Path

    @property
    def read_only(self) -> bool:
        return self.source == "bundled"

    def to_dict(self) -> dict:
        return {"id": self.id, "name": self.name, "kind": self.kind, "source": self.source,
                "read_only": self.read_only}


@dataclass(frozen=True)
class ZipLimits:
    """What an uploaded zip may hold, checked on its directory before anything is extracted
    (and again while extracting: a member is never written past its declared size)."""

    max_members: int
    max_member_bytes: int
    max_total_bytes: int
    max_ratio: float  # uncompressed / compressed, of a member or the archive over 1 MiB


@dataclass(frozen=True)
class Staged:
    """An upload extracted into ``folder`` (a temp folder in the store), to commit or
    discard; ``main`` is the file to open."""

    chart_id: str
    folder: Path
    main: Path
    kind: str


def main_file(folder: Path) -> Path | None:
    """The file a chart folder is opened by: its ``.000``, else its nav2 ``.yaml``, else its
    GeoPackage or GeoJSON (``None``: none)."""
    found = [p for p in sorted(folder.rglob("*")) if p.suffix.lower() in MAIN_SUFFIXES
             and p.is_file()]
    order = list(MAIN_SUFFIXES)
    return min(found, key=lambda p: order.index(p.suffix.lower()), default=None)


def kind_of(path: Path) -> str:
    return MAIN_SUFFIXES[path.suffix.lower()]


class ChartStore:
    """Bundled plus stored charts; ``max_charts`` stored at most (507 beyond)."""

    def __init__(self, root: Path, bundled_dir: Path = BUNDLED_CHARTS_DIR, *,
                 max_charts: int = 100) -> None:
        self.root = Path(root)
        self.bundled_dir = Path(bundled_dir)
        self.max_charts = max_charts
        self._write_lock = threading.Lock()

    # ------------------------------------------------------------------ lookup
    def _bundled(self) -> dict[str, ChartEntry]:
        """The bundled cells by cell name (every ``.000`` under the bundled folder)."""
        if not self.bundled_dir.is_dir():
            return {}
        cells = sorted(self.bundled_dir.glob("*/*.000"))
        return {p.stem: ChartEntry(p.stem, p.stem, "s57", "bundled", p)
                for p in cells if valid_name(p.stem)}

    def _stored(self, chart_id: str) -> ChartEntry | None:
        folder = self.root / chart_id
        main = main_file(folder) if folder.is_dir() else None
        if main is None:
            return None
        return ChartEntry(chart_id, main.stem, kind_of(main), "stored", main)

    def list_charts(self) -> list[ChartEntry]:
        """Every bundled chart, then every stored one, by id."""
        bundled = self._bundled()
        try:
            ids = sorted(p.name for p in self.root.iterdir() if valid_name(p.name))
        except OSError:
            ids = []
        stored = [self._stored(i) for i in ids if i not in bundled]
        return [*bundled.values(), *(e for e in stored if e is not None)]

    def entry(self, chart_id: str) -> ChartEntry:
        """The chart ``chart_id``; ``StoreError`` 404 if there is none, 422 if misnamed."""
        if not valid_name(chart_id):
            raise StoreError(422, f"invalid chart id {chart_id!r}: must match {NAME_PATTERN}")
        found = self._bundled().get(chart_id) or self._stored(chart_id)
        if found is None:
            raise StoreError(404, f"unknown chart {chart_id!r}")
        return found

    def chart_path(self, chart_id: str) -> Path:
        """The file to open for ``chart_id`` (see :meth:`entry`)."""
        return self.entry(chart_id).path

    def is_bundled(self, chart_id: str) -> bool:
        return chart_id in self._bundled()

    # ------------------------------------------------------------------ changes
    def _writing(self) -> contextlib.AbstractContextManager[None]:
        """One writer at a time: threads of this process, and other processes (``flock``)."""
        return folder_lock(self.root, self._write_lock, "chart")

    def _read_only(self, chart_id: str) -> None:
        if not valid_name(chart_id):
            raise StoreError(422, f"invalid chart id {chart_id!r}: must match {NAME_PATTERN}")
        if self.is_bundled(chart_id):
            raise StoreError(403, f"chart {chart_id!r} is bundled and read-only")

    def stage(self, chart_id: str, data: bytes, limits: ZipLimits) -> Staged:
        """Extract an upload into a new temp folder of the store; ``ChartUploadError`` if it
        is not a chart the store takes (the temp folder is then already gone)."""
        self._read_only(chart_id)
        try:
            self.root.mkdir(parents=True, exist_ok=True)
            folder = self.root / f"{_TEMP}{chart_id}-{secrets.token_hex(6)}"
            folder.mkdir()
        except OSError as exc:
            raise StoreError(507, f"the chart folder is not usable: {exc.strerror or exc}"
                             ) from None
        try:
            main = _unpack(data, folder, chart_id, limits)
        except BaseException:
            shutil.rmtree(folder, ignore_errors=True)
            raise
        return Staged(chart_id, folder, main, kind_of(main))

    def discard(self, staged: Staged) -> None:
        """Remove a staged upload (nothing if it was committed)."""
        shutil.rmtree(staged.folder, ignore_errors=True)

    def commit(self, staged: Staged) -> tuple[ChartEntry, bool]:
        """Rename a staged upload into place (replacing a stored chart of that id); the entry
        and whether it is new. ``StoreError`` 507 when the store is full."""
        self._read_only(staged.chart_id)
        target = self.root / staged.chart_id
        with self._writing():
            created = not target.exists()
            if created and self._count() >= self.max_charts:
                raise StoreError(507, f"the chart store is full ({self.max_charts} charts)")
            old = self.root / f"{_OLD}{staged.chart_id}-{secrets.token_hex(6)}"
            try:
                if not created:
                    os.rename(target, old)
                os.rename(staged.folder, target)
                _fsync_dir(self.root)
            except OSError as exc:
                log.error("could not store chart %r: %s", staged.chart_id, exc)
                if old.exists() and not target.exists():
                    os.rename(old, target)  # put the old one back
                raise StoreError(507, f"could not store chart {staged.chart_id!r}: "
                                      f"{exc.strerror or exc}") from None
            shutil.rmtree(old, ignore_errors=True)
        main = target / staged.main.relative_to(staged.folder)
        return ChartEntry(staged.chart_id, main.stem, staged.kind, "stored", main), created

    def _count(self) -> int:
        return sum(1 for p in self.root.iterdir() if valid_name(p.name) and p.is_dir())

    def delete(self, chart_id: str) -> None:
        """Delete a stored chart; 403 for a bundled one, 404 for an unknown one."""
        self._read_only(chart_id)
        target = self.root / chart_id
        with self._writing():
            if not target.is_dir():
                raise StoreError(404, f"unknown chart {chart_id!r}")
            gone = self.root / f"{_OLD}{chart_id}-{secrets.token_hex(6)}"
            os.rename(target, gone)  # the id is gone at once; the files go after
            shutil.rmtree(gone, ignore_errors=True)

    def remove_stale_temp_dirs(self) -> int:
        """Remove the temp folders a crash left mid-upload or mid-replace; how many."""
        if not self.root.is_dir():
            return 0
        with self._writing():
            stale = [p for p in self.root.iterdir() if p.name.startswith((_TEMP, _OLD))]
            for p in stale:
                shutil.rmtree(p, ignore_errors=True)
        if stale:
            log.info("removed %d stale chart upload(s) from %s", len(stale), self.root)
        return len(stale)


# ---------------------------------------------------------------------- unpacking
_ZIP_MAGIC = (b"PK\x03\x04", b"PK\x05\x06")
_SQLITE_MAGIC = b"SQLite format 3\x00"


def _unpack(data: bytes, folder: Path, chart_id: str, limits: ZipLimits) -> Path:
    """Write the upload into ``folder``: a zip's members, or a GeoPackage / GeoJSON as one
    file; the chart's main file."""
    if data.startswith(_ZIP_MAGIC):
        return _unpack_zip(data, folder, limits)
    if data.startswith(_SQLITE_MAGIC):
        return _write_file(folder / f"{chart_id}.gpkg", data)
    if data.lstrip()[:1] == b"{":
        return _write_file(folder / f"{chart_id}.geojson", data)
    raise ChartUploadError("the upload is not a chart the store takes: a zip of an S-57 cell "
                           "(.000 with its updates) or of a nav2 map (.yaml with its image), a "
                           "GeoJSON or a GeoPackage")


def _write_file(path: Path, data: bytes) -> Path:
    with open(path, "xb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    return path


def _unpack_zip(data: bytes, folder: Path, limits: ZipLimits) -> Path:
    try:
        archive = zipfile.ZipFile(io.BytesIO(data))
    except (zipfile.BadZipFile, zipfile.LargeZipFile, ValueError, OSError) as exc:
        raise ChartUploadError(f"the upload is not a readable zip: {exc}") from None
    with archive:
        members = _checked_members(archive.infolist(), limits)
        for info, name in members:
            _extract(archive, info, folder / name)
    return _zip_main(folder)


def _checked_members(infos: list[zipfile.ZipInfo], limits: ZipLimits
                     ) -> list[tuple[zipfile.ZipInfo, PurePosixPath]]:
    """The zip's files with their safe relative names, or a ``ChartUploadError`` naming the
    first member at fault: too many, too large, too compressed, encrypted, a link, a name that
    leaves the folder or comes twice."""
    if len(infos) > limits.max_members:
        raise ChartUploadError(f"the zip has {len(infos)} members, over the limit of "
                               f"{limits.max_members}")
    out, seen, total, packed = [], set(), 0, 0
    for info in infos:
        name = _safe_name(info.filename)
        if _is_link(info):
            raise ChartUploadError(f"zip member {info.filename!r} is a symbolic link")
        if info.is_dir():
            continue
        if info.flag_bits & 0x1:
            raise ChartUploadError(f"zip member {info.filename!r} is encrypted")
        if info.file_size > limits.max_member_bytes:
            raise ChartUploadError(f"zip member {info.filename!r} unpacks to {info.file_size} "
                                   f"bytes, over the limit of {limits.max_member_bytes}")
        _check_ratio(info.file_size, info.compress_size, limits, f"zip member "
                     f"{info.filename!r}")
        if name.as_posix().lower() in seen:
            raise ChartUploadError(f"zip member {info.filename!r} comes twice")
        seen.add(name.as_posix().lower())
        total += info.file_size
        packed += info.compress_size
        out.append((info, name))
    if total > limits.max_total_bytes:
        raise ChartUploadError(f"the zip unpacks to {total} bytes, over the limit of "
                               f"{limits.max_total_bytes}")
    _check_ratio(total, packed, limits, "the zip")
    return out


def _check_ratio(size: int, packed: int, limits: ZipLimits, what: str) -> None:
    ratio = size / max(packed, 1)
    if size > _SMALL and ratio > limits.max_ratio:
        raise ChartUploadError(f"{what} is compressed {ratio:.0f}:1, over the limit of "
                               f"{limits.max_ratio:g}:1 (a zip bomb?)")


def _safe_name(name: str) -> PurePosixPath:
    """``name`` as a relative path inside the folder; ``ChartUploadError`` for an absolute
    name, a drive, ``..``, or a NUL."""
    parts = name.replace("\\", "/").split("/")
    absolute = name.startswith(("/", "\\")) or (len(parts[0]) == 2 and parts[0][1] == ":")
    if absolute or ".." in parts or "\x00" in name:
        raise ChartUploadError(f"zip member {name!r} would be written outside the chart's "
                               "folder")
    kept = [p for p in parts if p not in ("", ".")]
    if not kept:
        raise ChartUploadError(f"zip member {name!r} has no file name")
    return PurePosixPath(*kept)


def _is_link(info: zipfile.ZipInfo) -> bool:
    return stat.S_ISLNK(info.external_attr >> 16)


def _extract(archive: zipfile.ZipFile, info: zipfile.ZipInfo, target: Path) -> None:
    """One member, never more than its declared size (zipfile stops there and checks the
    CRC), into a new file."""
    written = 0
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        with archive.open(info) as src, open(target, "xb") as dst:
            while chunk := src.read(_CHUNK):
                written += len(chunk)
                if written > info.file_size:
                    raise ChartUploadError(f"zip member {info.filename!r} unpacks past its "
                                           "declared size")
                dst.write(chunk)
            dst.flush()
            os.fsync(dst.fileno())
    except (zipfile.BadZipFile, zipfile.LargeZipFile, NotImplementedError, EOFError) as exc:
        raise ChartUploadError(f"zip member {info.filename!r} cannot be unpacked: {exc}"
                               ) from None
    except (FileExistsError, NotADirectoryError, IsADirectoryError):
        raise ChartUploadError(f"zip member {info.filename!r} clashes with another member's "
                               "name") from None


def _zip_main(folder: Path) -> Path:
    """The zip's one S-57 base cell or nav2 YAML, or a ``ChartUploadError`` saying why not."""
    files = [p for p in folder.rglob("*") if p.is_file()]
    by_kind = {k: [p for p in files if MAIN_SUFFIXES.get(p.suffix.lower()) == k]
               for k in ZIP_KINDS}
    cells, maps = by_kind["s57"], by_kind["nav2"]
    if cells and maps:
        raise ChartUploadError("the zip holds both an S-57 cell (.000) and a nav2 map (.yaml): "
                               "upload one chart at a time")
    found = cells or maps
    if not found:
        raise ChartUploadError("the zip holds no S-57 base cell (.000) and no nav2 map "
                               "(.yaml)")
    if len(found) > 1:
        names = ", ".join(sorted(p.name for p in found)[:6])
        raise ChartUploadError(f"the zip holds {len(found)} charts ({names}): upload one at a "
                               "time")
    return found[0]


def _fsync_dir(path: Path) -> None:
    with contextlib.suppress(OSError):
        fd = os.open(path, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
