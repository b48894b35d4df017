""":class:`SceneApp` gives each connecting browser tab its own :class:`Session` (maze, start,
goal, results, views) and tears it down on disconnect. Planning goes through the shared
``JobPool``; the scene never runs the planner itself.
"""

from __future__ import annotations

import logging
import threading
from collections.abc import Callable

import viser

from planner.world.maze import Maze, bundled_maze_path, load_maze

from .charts import ChartSource, list_charts
from .drafts import DraftStore
from .library import BundledLibrary, MazeLibrary
from .plan_ctl import PlanPool
from .session import Session

log = logging.getLogger(__name__)

class SceneApp:
    """Binds a ``viser.ViserServer`` to sessions. ``maze`` is what every new tab opens on."""

    def __init__(
        self,
        server: viser.ViserServer,
        pool: PlanPool,
        *,
        maze: Maze | None = None,
        library: MazeLibrary | None = None,
        plan_on_connect: bool = True,
        live: bool = True,
        drafts: DraftStore | None = None,
        charts: Callable[[], list[ChartSource]] = list_charts,
    ) -> None:
        self.server = server
        self.pool = pool
        self.maze = maze or load_maze(bundled_maze_path("paper-1"))
        self.library = library or BundledLibrary()
        self.plan_on_connect = plan_on_connect
        self.live = live  # new tabs re-plan by themselves after every change
        self.drafts = drafts  # unsaved edits kept across a reload (None: not kept)
        self.charts = charts  # the charts the Chart tab lists (app.scene.charts)
        self.sessions: dict[int, Session] = {}
        self._lock = threading.Lock()
        self._ready = threading.Condition(self._lock)
        server.scene.set_up_direction("+z")
        server.on_client_connect(self._connect)
        server.on_client_disconnect(self._disconnect)

    def _connect(self, client: viser.ClientHandle) -> None:
        log.info("scene: client %s connected", client.client_id)
        session = Session(client, self.pool, self.maze, library=self.library,
                          plan_on_connect=self.plan_on_connect, live=self.live,
                          drafts=self.drafts, charts=self.charts)  # fmt: skip
        with self._ready:
            self.sessions[client.client_id] = session
            self._ready.notify_all()

    def _disconnect(self, client: viser.ClientHandle) -> None:
        with self._lock:
            session = self.sessions.pop(client.client_id, None)
        if session is not None:
            session.close()
        log.info("scene: client %s disconnected", client.client_id)

    def wait_for_session(self, client_id: int, timeout: float = 10.0) -> Session:
        """The session of ``client_id`` once its tab has connected (raises TimeoutError)."""
        with self._ready:
            if not self._ready.wait_for(lambda: client_id in self.sessions, timeout):
                raise TimeoutError(f"no session for client {client_id}")
            return self.sessions[client_id]

    def close(self) -> None:
        with self._lock:
            sessions = list(self.sessions.values())
            self.sessions.clear()
        for session in sessions:
            session.close()
