"""The maze library: bundled mazes (read-only, ``mazes/*.json``) plus user mazes in a data dir.

User mazes are written atomically (temp file in the same folder, fsync, rename) so a crash
leaves the old file or the new one, never half a file; a temp file a crash left behind is
removed at start-up (``remove_stale_temp_files``). Names must match ``NAME_PATTERN``: no
dots, slashes or leading dashes, so a name can never leave the folder.

Safe under concurrency: writes and deletes take one lock (a thread lock plus ``flock`` on
the data folder itself, so several server processes agree too), which makes the library's
quota exact; reads never lock, and a file deleted under a read is a 404, never a 500.
"""

from __future__ import annotations

import contextlib
import json
import logging
import os
import re
import threading
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

try:
    import fcntl
except ImportError:  # not POSIX: the thread lock alone
    fcntl = None  # type: ignore[assignment]

from planner.core.cache import ByteLRU
from planner.world.maze import BUNDLED_DIR, Maze, MazeError, load_maze, write_atomic

log = logging.getLogger(__name__)

NAME_PATTERN = r"^[A-Za-z0-9][A-Za-z0-9_-]{0,63}$"
_NAME_RE = re.compile(NAME_PATTERN)


class StoreError(Exception):
    """A store operation that cannot be done; ``status`` is the HTTP status to answer.

    ``reason``: for a stored maze that cannot be read, the file's problem alone (the
    listing's ``unreadable`` entry), without the sentence around it."""

    def __init__(self, status: int, message: str, *, reason: str | None = None) -> None:
        super().__init__(message)
        self.status = status
        self.message = message
        self.reason = reason or message


def valid_name(name: str) -> bool:
    return isinstance(name, str) and _NAME_RE.fullmatch(name) is not None


@dataclass(frozen=True)
class MazeInfo:
    name: str
    source: str  # "bundled" or "user"
    width: int
    height: int
    resolution: float
    start: tuple[float, float] | None
    goal: tuple[float, float] | None
    robot_radius: float | None

    @property
    def read_only(self) -> bool:
        return self.source == "bundled"

    def to_dict(self) -> dict:
        return {
            "name": self.name,
            "source": self.source,
            "read_only": self.read_only,
            "width": self.width,
            "height": self.height,
            "cells": self.width * self.height,
            "resolution": self.resolution,
            "extent_m": [self.width * self.resolution, self.height * self.resolution],
            "start": None if self.start is None else list(self.start),
            "goal": None if self.goal is None else list(self.goal),
            "robot_radius": self.robot_radius,
        }


@dataclass(frozen=True)
class Unreadable:
    """A maze file of the library that cannot be read: its name, where it is, and why."""

    name: str
    source: str  # "bundled" or "user"
    reason: str

    def to_dict(self) -> dict:
        return {"name": self.name, "source": self.source, "reason": self.reason}


@dataclass(frozen=True)
class _Invalid:
    """The store's cache entry for a file that is not a valid maze (its 422's words)."""

    message: str
    reason: str


@dataclass(frozen=True)
class Listing:
    """The library: the mazes that could be read, and every file that could not."""

    mazes: list[MazeInfo]
    unreadable: list[Unreadable]


def defaults_problem(maze: Maze) -> tuple[str, str] | None:
    """``(field, message)`` if the maze's own start or goal is outside the map, inside a
    wall, or (when the maze records a robot radius) closer to a wall than that radius, or
    the radius itself does not fit the map or the work budget (``planner.world.budget``, checked
    before any table is built): a saved default problem must be one the planner accepts.
    ``None`` if they are fine. Builds clearance tables: the API runs it in a worker."""
    import numpy as np

    from planner.core.errors import BudgetError
    from planner.world import budget
    from planner.world.collision import ClearanceChecker

    if maze.robot_radius is not None:  # a default no plan could use, or over the budget
        try:
            budget.check_maze_radius(maze, maze.robot_radius)
        except BudgetError as exc:
            return "robot_radius", exc.message
    points = {f: getattr(maze, f) for f in ("start", "goal") if getattr(maze, f) is not None}
    if not points:
        return None
    width, height = maze.extent
    for field, (x, y) in points.items():
        if not (0 <= x <= width and 0 <= y <= height):
            return field, f"({x:g}, {y:g}) is outside the map [0, {width:g}] x [0, {height:g}]"
    if maze.blocked.all():  # (the clearance checker cannot be built for it)
        field, (x, y) = next(iter(points.items()))
        return field, f"({x:g}, {y:g}) is inside an obstacle: the maze has no free cell"
    radius = maze.robot_radius or 0.0
    checker = ClearanceChecker(maze, radius)
    for field, (x, y) in points.items():
        clearance = float(checker.clearance(np.array([[x, y]]))[0])
        if clearance <= 0:
            return field, f"({x:g}, {y:g}) is inside an obstacle"
        if clearance < radius:
            return field, (f"({x:g}, {y:g}) is {clearance:.2f} m from an obstacle, closer "
                           f"than the maze's robot_radius {radius:g} m")
    return None


def user_info(maze: Maze, name: str) -> MazeInfo:
    """The listing entry of ``maze`` saved as user maze ``name`` (without reading it back:
    a DELETE racing the PUT would turn a successful save into a 404)."""
    return _info(maze, name, "user")


def _info(maze: Maze, name: str, source: str) -> MazeInfo:
    return MazeInfo(
        name, source, maze.width, maze.height, maze.resolution, maze.start, maze.goal,
        maze.robot_radius,
    )


@contextlib.contextmanager
def folder_lock(folder: Path, lock: threading.Lock, what: str) -> Iterator[None]:
    """Hold ``lock`` (this process's threads) and ``flock`` on ``folder`` itself (other
    processes; no lock file), creating the folder; ``StoreError`` 507 if it is not usable.
    ``what`` names the folder in the message (``maze``, ``chart``)."""
    with lock:
        try:
            folder.mkdir(parents=True, exist_ok=True)
            fd = os.open(folder, os.O_RDONLY)
        except OSError as exc:
            log.error("cannot open the %s folder %s: %s", what, folder, exc)
            raise StoreError(507, f"the {what} folder is not usable: "
                                  f"{exc.strerror or exc}") from None
        try:
            if fcntl is not None:
                fcntl.flock(fd, fcntl.LOCK_EX)
            yield
        finally:
            os.close(fd)  # releases the flock


class MazeStore:
    """Bundled plus user mazes, with a cache of parsed files keyed on (mtime, size) and
    bounded by bytes."""

    def __init__(
        self,
        data_dir: Path,
        bundled_dir: Path = BUNDLED_DIR,
        *,
        max_user_mazes: int = 1000,
        cache_bytes: int = 64 * 2**20,
    ) -> None:
        self.data_dir = Path(data_dir)
        self.bundled_dir = Path(bundled_dir)
        self.max_user_mazes = max_user_mazes
        # parsed files by path: ((mtime, size), Maze), bounded by the grids' bytes; an invalid
        # file's error too (_Invalid: not re-parsed and re-logged at every listing)
        self._cache = ByteLRU(cache_bytes)
        self._lock = threading.Lock()  # the cache
        self._write_lock = threading.Lock()  # puts and deletes of this process

    def _writing(self) -> contextlib.AbstractContextManager[None]:
        """One writer at a time: threads of this process, and other processes (``flock``)."""
        return folder_lock(self.data_dir, self._write_lock, "maze")

    def remove_stale_temp_files(self) -> int:
        """Remove temp files a crash left mid-write (``.<name>.json.*.tmp``); how many.

        Takes the write lock, so no write of this or another process is in progress."""
        if not self.data_dir.is_dir():
            return 0
        removed = 0
        with self._writing():
            for tmp in self.data_dir.glob(".*.json.*.tmp"):
                with contextlib.suppress(FileNotFoundError):
                    tmp.unlink()
                    removed += 1
        if removed:
            log.info("removed %d stale temp file(s) from %s", removed, self.data_dir)
        return removed

    # ------------------------------------------------------------------ lookup
    def _bundled_path(self, name: str) -> Path:
        return self.bundled_dir / f"{name}.json"

    def _user_path(self, name: str) -> Path:
        return self.data_dir / f"{name}.json"

    def is_bundled(self, name: str) -> bool:
        return valid_name(name) and self._bundled_path(name).is_file()

    def _locate(self, name: str) -> tuple[Path, str]:
        if not valid_name(name):
            raise StoreError(422, f"invalid maze name {name!r}: must match {NAME_PATTERN}")
        path = self._bundled_path(name)
        if path.is_file():
            return path, "bundled"
        path = self._user_path(name)
        if path.is_file():
            return path, "user"
        raise StoreError(404, f"unknown maze {name!r}")

    def _load(self, path: Path, name: str) -> Maze:
        """The maze in ``path``; ``StoreError`` 404 if it is gone, 422 (with the file's problem
        as ``reason``) if it cannot be read or is not a valid maze."""
        try:
            st = path.stat()
        except FileNotFoundError:
            raise StoreError(404, f"unknown maze {name!r}") from None
        sig = (st.st_mtime_ns, st.st_size)
        with self._lock:
            hit = self._cache.get(path)
            if hit is not None and hit[0] == sig:
                self._cache.move_to_end(path)
                if isinstance(hit[1], _Invalid):
                    raise StoreError(422, hit[1].message, reason=hit[1].reason)
                return hit[1]
        try:
            maze = load_maze(path)
        except FileNotFoundError:  # deleted between the stat and the read
            raise StoreError(404, f"unknown maze {name!r}") from None
        except MazeError as exc:
            if not path.is_file():
                raise StoreError(404, f"unknown maze {name!r}") from None
            log.warning("maze file %s is invalid: %s", path, exc)
            invalid = _Invalid(f"maze {name!r} is stored but invalid: {exc}", str(exc))
            self._remember(path, sig, invalid)
            raise StoreError(422, invalid.message, reason=invalid.reason) from None
        except OSError as exc:
            log.error("cannot read maze file %s: %s", path, exc)
            raise StoreError(422, f"maze {name!r} is stored but unreadable",
                             reason=f"cannot be read: {exc.strerror or exc}") from None
        except Exception:  # a defect of the parser: logged, and the library still answers
            log.exception("cannot load maze file %s", path)
            raise StoreError(422, f"maze {name!r} is stored but unreadable",
                             reason="cannot be loaded (the error is logged on the "
                             "server)") from None
        maze = Maze(
            blocked=maze.blocked, resolution=maze.resolution, name=name, start=maze.start,
            goal=maze.goal, robot_radius=maze.robot_radius, origin=maze.origin,
        )
        self._remember(path, sig, maze)
        return maze

    def _remember(self, path: Path, sig: tuple[int, int], value: Maze | _Invalid) -> None:
        with self._lock:
            self._cache[path] = (sig, value)
            self._cache.move_to_end(path)

    def get(self, name: str) -> Maze:
        """The maze called ``name``; ``StoreError`` 404 if there is none, 422 if misnamed."""
        path, _ = self._locate(name)
        return self._load(path, name)

    def get_dict(self, name: str) -> dict:
        """The maze as its JSON file object (``name``, ``resolution``, ``rows``, defaults)."""
        return self.get(name).to_dict()

    def info(self, name: str) -> MazeInfo:
        path, source = self._locate(name)
        return _info(self._load(path, name), name, source)

    def _user_names(self) -> list[str]:
        try:
            entries = list(self.data_dir.glob("*.json"))
        except OSError:
            return []
        return sorted(p.stem for p in entries if valid_name(p.stem))

    def listing(self) -> Listing:
        """Every bundled maze, then every user maze, that can be read; and, for every file
        that cannot, its name and the reason. A file deleted meanwhile is left out."""
        bundled = sorted(p.stem for p in self.bundled_dir.glob("*.json") if valid_name(p.stem))
        taken = set(bundled)
        names = [(n, "bundled") for n in bundled]
        names += [(n, "user") for n in self._user_names() if n not in taken]
        mazes, unreadable = [], []
        for name, source in names:
            path = self._bundled_path(name) if source == "bundled" else self._user_path(name)
            try:
                mazes.append(_info(self._load(path, name), name, source))
            except StoreError as exc:
                if exc.status != 404:
                    unreadable.append(Unreadable(name, source, exc.reason))
        return Listing(mazes, unreadable)

    def entries(self) -> list[MazeInfo]:
        """Every bundled maze, then every user maze; unreadable files are skipped."""
        return self.listing().mazes

    # ------------------------------------------------------------------ changes
    def put(self, name: str, maze: Maze) -> bool:
        """Save a user maze atomically; ``True`` if it is new. Bundled names are read-only."""
        if not valid_name(name):
            raise StoreError(422, f"invalid maze name {name!r}: must match {NAME_PATTERN}")
        if self._bundled_path(name).is_file():
            raise StoreError(403, f"maze {name!r} is bundled and read-only")
        path = self._user_path(name)
        data = maze.to_dict()
        data["name"] = name
        text = json.dumps(data, separators=(",", ":")) + "\n"
        with self._writing():  # the count and the write as one step: an exact quota
            created = not path.is_file()
            if created and len(self._user_names()) >= self.max_user_mazes:
                raise StoreError(
                    507, f"the maze library is full ({self.max_user_mazes} user mazes)"
                )
            try:
                write_atomic(path, text)
            except OSError as exc:
                log.error("could not save maze %r: %s", name, exc)
                raise StoreError(
                    507, f"could not save maze {name!r}: {exc.strerror or exc}"
                ) from None
            with self._lock:
                self._cache.pop(path, None)
        return created

    def delete(self, name: str) -> None:
        if not valid_name(name):
            raise StoreError(422, f"invalid maze name {name!r}: must match {NAME_PATTERN}")
        if self._bundled_path(name).is_file():
            raise StoreError(403, f"maze {name!r} is bundled and read-only")
        path = self._user_path(name)
        with self._writing():
            try:
                os.unlink(path)
            except FileNotFoundError:
                raise StoreError(404, f"unknown maze {name!r}") from None
            except OSError as exc:
                raise StoreError(
                    507, f"could not delete maze {name!r}: {exc.strerror}"
                ) from None
            with self._lock:
                self._cache.pop(path, None)
