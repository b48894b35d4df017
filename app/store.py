"""The maze library: bundled mazes (read-only, ``mazes/*.json``) plus user mazes in a data dir.

User mazes are written atomically (temp file in the same folder, fsync, rename) so a crash
leaves the old file or the new one, never half a file. Names must match ``NAME_PATTERN``: no
dots, slashes or leading dashes, so a name can never leave the folder.
"""

from __future__ import annotations

import json
import logging
import os
import re
import threading
from collections import OrderedDict
from dataclasses import dataclass
from pathlib import Path

from planner.maze import BUNDLED_DIR, Maze, MazeError, load_maze, write_atomic

log = logging.getLogger(__name__)

NAME_PATTERN = r"^[A-Za-z0-9][A-Za-z0-9_-]{0,63}$"
_NAME_RE = re.compile(NAME_PATTERN)


class StoreError(Exception):
    """A store operation that cannot be done; ``status`` is the HTTP status to answer."""

    def __init__(self, status: int, message: str) -> None:
        super().__init__(message)
        self.status = status
        self.message = message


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


def _info(maze: Maze, name: str, source: str) -> MazeInfo:
    return MazeInfo(
        name, source, maze.width, maze.height, maze.resolution, maze.start, maze.goal,
        maze.robot_radius,
    )


class MazeStore:
    """Bundled plus user mazes, with a small cache of parsed files keyed on (mtime, size)."""

    def __init__(
        self,
        data_dir: Path,
        bundled_dir: Path = BUNDLED_DIR,
        *,
        max_user_mazes: int = 1000,
        cache_size: int = 32,
    ) -> None:
        self.data_dir = Path(data_dir)
        self.bundled_dir = Path(bundled_dir)
        self.max_user_mazes = max_user_mazes
        self._cache: OrderedDict[Path, tuple[tuple[int, int], Maze]] = OrderedDict()
        self._cache_size = cache_size
        self._lock = threading.Lock()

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
        try:
            st = path.stat()
        except FileNotFoundError:
            raise StoreError(404, f"unknown maze {name!r}") from None
        sig = (st.st_mtime_ns, st.st_size)
        with self._lock:
            hit = self._cache.get(path)
            if hit is not None and hit[0] == sig:
                self._cache.move_to_end(path)
                return hit[1]
        try:
            maze = load_maze(path)
        except MazeError as exc:
            if not path.is_file():
                raise StoreError(404, f"unknown maze {name!r}") from None
            log.warning("maze file %s is invalid: %s", path, exc)
            raise StoreError(422, f"maze {name!r} is stored but invalid: {exc}") from None
        maze = Maze(
            blocked=maze.blocked, resolution=maze.resolution, name=name, start=maze.start,
            goal=maze.goal, robot_radius=maze.robot_radius, origin=maze.origin,
        )
        with self._lock:
            self._cache[path] = (sig, maze)
            self._cache.move_to_end(path)
            while len(self._cache) > self._cache_size:
                self._cache.popitem(last=False)
        return maze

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

    def entries(self) -> list[MazeInfo]:
        """Every bundled maze, then every user maze; unreadable files are skipped."""
        bundled = sorted(p.stem for p in self.bundled_dir.glob("*.json") if valid_name(p.stem))
        taken = set(bundled)
        names = [(n, "bundled") for n in bundled]
        names += [(n, "user") for n in self._user_names() if n not in taken]
        out = []
        for name, source in names:
            path = self._bundled_path(name) if source == "bundled" else self._user_path(name)
            try:
                out.append(_info(self._load(path, name), name, source))
            except StoreError as exc:
                log.warning("skipping maze %r in the listing: %s", name, exc.message)
        return out

    # ------------------------------------------------------------------ changes
    def put(self, name: str, maze: Maze) -> bool:
        """Save a user maze atomically; ``True`` if it is new. Bundled names are read-only."""
        if not valid_name(name):
            raise StoreError(422, f"invalid maze name {name!r}: must match {NAME_PATTERN}")
        if self._bundled_path(name).is_file():
            raise StoreError(403, f"maze {name!r} is bundled and read-only")
        path = self._user_path(name)
        created = not path.is_file()
        if created and len(self._user_names()) >= self.max_user_mazes:
            raise StoreError(507, f"the maze library is full ({self.max_user_mazes} user mazes)")
        data = maze.to_dict()
        data["name"] = name
        try:
            write_atomic(path, json.dumps(data, separators=(",", ":")) + "\n")
        except OSError as exc:
            log.error("could not save maze %r: %s", name, exc)
            raise StoreError(507, f"could not save maze {name!r}: {exc.strerror or exc}") from None
        with self._lock:
            self._cache.pop(path, None)
        return created

    def delete(self, name: str) -> None:
        if not valid_name(name):
            raise StoreError(422, f"invalid maze name {name!r}: must match {NAME_PATTERN}")
        if self._bundled_path(name).is_file():
            raise StoreError(403, f"maze {name!r} is bundled and read-only")
        path = self._user_path(name)
        try:
            os.unlink(path)
        except FileNotFoundError:
            raise StoreError(404, f"unknown maze {name!r}") from None
        except OSError as exc:
            raise StoreError(507, f"could not delete maze {name!r}: {exc.strerror}") from None
        with self._lock:
            self._cache.pop(path, None)
