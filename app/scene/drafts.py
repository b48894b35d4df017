"""Unsaved maze edits kept across a reload of the page.

A viser client lives as long as its websocket: a reload is a new client with a new id, and
viser keeps nothing of the old one. What viser does offer is the browser's localStorage
(``client.local_storage``): each browser gets a random id there (``BROWSER_KEY``), and the
scene's working maze (grid, start, goal, robot radius, whether it was edited; on a chart,
the chart too: its id, window, resolution and vessel, so it opens again with its picture)
is written, atomically, to ``<folder>/<browser id>.json`` a moment after every change. A new client
with that id in its localStorage is the same browser come back: it opens on its draft.
When a browser cannot answer (localStorage blocked, no reply in time), the newest draft of
this server is restored instead, and the scene says so.
"""

from __future__ import annotations

import json
import logging
import re
import threading
import time
import uuid
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import viser

from planner.world.maze import Maze, MazeError, write_atomic

from .charts import ChartRef

log = logging.getLogger(__name__)

BROWSER_KEY = "rrt-gpmp2-browser"
_ID = re.compile(r"[0-9a-f]{32}")
MAX_DRAFTS = 500  # browsers whose drafts are kept (the oldest go first)
DRAFT_DELAY_S = 0.5  # a draft is written this long after the last change
DRAFT_ID_TIMEOUT_S = 3.0  # how long a new tab's browser has to tell its id
ANONYMOUS_DRAFT = "0" * 32  # the draft of browsers that gave no id


@dataclass(frozen=True)
class Draft:
    """A session's working maze (its start, goal and robot radius on it); ``chart``: the
    chart window it is the raster of (``None``: a plain maze)."""

    maze: Maze
    edited: bool
    saved_at: float  # time.time()
    chart: ChartRef | None = None

    def to_json(self) -> str:
        return json.dumps({"maze": self.maze.to_dict(), "edited": self.edited,
                           "saved_at": self.saved_at,
                           "chart": None if self.chart is None else self.chart.to_dict()})

    @classmethod
    def from_json(cls, text: str) -> Draft:
        data = json.loads(text)
        chart = data.get("chart")
        return cls(Maze.from_dict(data["maze"]), bool(data.get("edited", False)),
                   float(data.get("saved_at", 0.0)),
                   None if chart is None else ChartRef.from_dict(chart))  # fmt: skip


def valid_id(value: object) -> bool:
    """A browser id as this module makes them (the browser may send anything)."""
    return isinstance(value, str) and _ID.fullmatch(value) is not None


class DraftStore:
    """One draft file per browser id in ``folder``."""

    def __init__(self, folder: Path, *, max_drafts: int = MAX_DRAFTS) -> None:
        self.folder = Path(folder)
        self.max_drafts = max_drafts

    def _path(self, browser_id: str) -> Path:
        if not valid_id(browser_id):
            raise ValueError(f"not a browser id: {browser_id!r}")
        return self.folder / f"{browser_id}.json"

    def save(self, browser_id: str, draft: Draft) -> None:
        write_atomic(self._path(browser_id), draft.to_json())
        self._prune()

    def load(self, browser_id: str) -> Draft | None:
        """The browser's draft; ``None`` if it has none (or it cannot be read)."""
        return self._read(self._path(browser_id))

    def latest(self) -> Draft | None:
        """The newest draft of any browser."""
        files = self._files()
        return self._read(files[-1]) if files else None

    def _files(self) -> list[Path]:
        if not self.folder.is_dir():
            return []
        files = [p for p in self.folder.glob("*.json") if valid_id(p.stem)]
        return sorted(files, key=lambda p: p.stat().st_mtime)

    def _read(self, path: Path) -> Draft | None:
        try:
            return Draft.from_json(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            return None
        except (OSError, ValueError, KeyError, TypeError, MazeError):
            log.warning("draft %s unreadable: ignored", path, exc_info=True)
            return None

    def _prune(self) -> None:
        files = self._files()
        for path in files[: max(0, len(files) - self.max_drafts)]:
            path.unlink(missing_ok=True)


def browser_id(client: viser.ClientHandle, timeout: float = 3.0) -> tuple[str | None, bool]:
    """This browser's id from its localStorage (a new one is stored if it has none) and
    whether it came back with one; ``(None, False)`` if the browser did not answer."""
    try:
        value = client.local_storage.get_item(BROWSER_KEY, timeout=timeout)
    except (RuntimeError, TimeoutError) as exc:
        log.info("client %s: no localStorage answer (%s)", client.client_id, exc)
        return None, False
    if valid_id(value):
        return value, True  # type: ignore[return-value]
    new = uuid.uuid4().hex
    client.local_storage.set_item(BROWSER_KEY, new)
    return new, False


def age_text(saved_at: float, now: float | None = None) -> str:
    """``12 s ago``, ``5 min ago``, ``3 h ago``."""
    age = max(0.0, (time.time() if now is None else now) - saved_at)
    if age < 90:
        return f"{age:.0f} s ago"
    if age < 90 * 60:
        return f"{age / 60:.0f} min ago"
    return f"{age / 3600:.0f} h ago"


class DraftKeeper:
    """One session's draft: found when its tab connects, written ``DRAFT_DELAY_S`` after the
    last change (on the session's worker, through ``post``). ``snapshot()`` is the draft
    of now: the working maze (its start, goal, radius and origin), whether it was edited and
    the chart open. With no ``store`` nothing is kept."""

    def __init__(
        self,
        store: DraftStore | None,
        *,
        snapshot: Callable[[], Draft],
        post: Callable[..., None],
        notify: Callable[..., None],
    ) -> None:
        self.store = store
        self.snapshot = snapshot
        self.post = post
        self.notify = notify
        self.browser_id: str | None = None
        self._lock = threading.Lock()
        self._timer: threading.Timer | None = None
        self._stopped = False

    def find(self, client: viser.ClientHandle) -> tuple[Draft | None, str | None]:
        """This browser's draft if it comes back with an id; the server's newest draft if
        it cannot tell (no localStorage answer), said so; none for a new browser. With the
        draft, what the maze line says of it."""
        if self.store is None:
            return None, None
        self.browser_id, came_back = browser_id(client, DRAFT_ID_TIMEOUT_S)
        if self.browser_id is None:
            draft = self.store.latest()
            if draft is None:
                return None, None
            self.notify("Draft restored", "this browser could not say which edits were "
                        f"its own: opened the newest draft on this server ({draft.maze.name}"
                        f", {age_text(draft.saved_at)}); load a maze to start afresh")
            return draft, "the newest draft on this server"
        draft = self.store.load(self.browser_id) if came_back else None
        if draft is None:
            return None, None
        self.notify("Edits restored", f"{draft.maze.name} as you left it "
                    f"{age_text(draft.saved_at)} (undo history not kept)")  # fmt: skip
        return draft, "your draft, kept across the reload"

    def changed(self) -> None:
        """The working maze changed: write the draft a moment after the last change (off
        the live re-plan's way)."""
        with self._lock:
            if self.store is None or self._stopped:
                return
            if self._timer is not None:
                self._timer.cancel()
            self._timer = threading.Timer(DRAFT_DELAY_S, self.post, args=(self.save,))
            self._timer.daemon = True
            self._timer.start()

    def save(self) -> bool:
        """Write the working maze as this browser's draft, or as the server's newest when the
        browser has no id."""
        if self.store is None:
            return False
        with self._lock:
            self._timer = None
        try:
            self.store.save(self.browser_id or ANONYMOUS_DRAFT, self.snapshot())
        except (OSError, ValueError):
            log.warning("draft not saved", exc_info=True)
            return False
        return True

    def stop(self) -> bool:
        """No more drafts (the tab closed); whether one was still to be written (then
        :meth:`save` it now, before the tab's state goes)."""
        with self._lock:
            self._stopped = True
            unsaved = self._timer is not None
            if unsaved:
                self._timer.cancel()
            return unsaved
