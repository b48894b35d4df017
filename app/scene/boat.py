"""Sailing: the simulated WAM-V 20 follows the planned path; the scene animates it at a chosen
speed-up with a wake trail beside the desired path, live cross-track error and mission time.

The mission is simulated in full first (it runs much faster than real time), then replayed.
"""

from __future__ import annotations

import logging
import math
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import viser

from planner.maze import Maze
from planner.usv import WAMV20, Disturbance, MissionResult, SimSettings, simulate_mission

from . import style

log = logging.getLogger(__name__)

FPS = 20.0


@dataclass(frozen=True)
class SailOptions:
    """What the Sail panel chooses. Directions are degrees from east, counter-clockwise
    (the way the current flows and the wind blows)."""

    cruise_speed: float = 2.0
    current_speed: float = 0.0
    current_dir_deg: float = 0.0
    wind_speed: float = 0.0
    wind_dir_deg: float = 0.0

    def disturbance(self) -> Disturbance:
        a = math.radians(self.current_dir_deg)
        return Disturbance(
            current=(self.current_speed * math.cos(a), self.current_speed * math.sin(a)),
            wind_speed=self.wind_speed,
            wind_direction=math.radians(self.wind_dir_deg),
        )

    def settings(self) -> SimSettings:
        return SimSettings(cruise_speed=self.cruise_speed)


def simulate(path: np.ndarray, maze: Maze | None, options: SailOptions) -> MissionResult:
    """Run the closed-loop mission (LOS guidance + autopilot + 3-DOF dynamics)."""
    return simulate_mission(
        np.asarray(path, dtype=float), maze=maze, settings=options.settings(),
        disturbance=options.disturbance(),
    )


def yaw_wxyz(psi: float) -> tuple[float, float, float, float]:
    return (math.cos(psi / 2), 0.0, 0.0, math.sin(psi / 2))


class BoatView:
    """The boat model, its wake and the replay loop.

    ``on_progress(t, cross_track, done, mission)`` is called each frame from the replay thread.
    """

    def __init__(
        self,
        scene: viser.SceneApi,
        *,
        on_progress: Callable[[float, float, bool, MissionResult], None] | None = None,
    ) -> None:
        self.scene = scene
        self.on_progress = on_progress
        self.speedup = 20.0
        self.mission: MissionResult | None = None
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.frame = scene.add_frame("/boat", show_axes=False, visible=False)
        self.halo = scene.add_cylinder(
            "/boat/halo", radius=4.0, height=0.05, color=(255, 196, 0), opacity=0.55,
            cast_shadow=False, receive_shadow=False, position=(0.0, 0.0, -0.2),
        )
        # (name, colour, size and offset in hull lengths / beams / metres of height)
        self._parts = {
            name: (scene.add_box(f"/boat/{name}", color=colour, dimensions=(1.0, 1.0, 1.0),
                                 cast_shadow=False, receive_shadow=False), dims, offset)
            for name, colour, dims, offset in (
                ("port", (240, 240, 240), (1.0, 0.22, 0.5), (0.0, 0.4, 0.25)),
                ("starboard", (240, 240, 240), (1.0, 0.22, 0.5), (0.0, -0.4, 0.25)),
                ("deck", (60, 70, 90), (0.45, 0.8, 0.15), (0.0, 0.0, 0.6)),
                ("bow", (255, 110, 0), (0.1, 0.8, 0.2), (0.45, 0.0, 0.6)),
            )
        }  # fmt: skip
        self.model_scale = 1.0
        self._size_model(1.0)
        self.wake = scene.add_line_segments(
            "/boat_wake", style.EMPTY_SEGMENTS, style.WAKE, thickness=2.0,
            thickness_units="screen", visible=False,
        )

    @property
    def sailing(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def _size_model(self, k: float) -> None:
        length, beam = WAMV20.length * k, WAMV20.beam * k
        for handle, (dl, db, dh), (ol, ob, oh) in self._parts.values():
            handle.dimensions = (dl * length, db * beam, dh * k)
            handle.position = (ol * length, ob * beam, oh * k)
        self.model_scale = k

    def set_scale(self, span: float) -> None:
        """Make the boat findable on a map ``span`` metres across: a halo, and the model drawn
        up to 2x its true size (the simulation's hull check uses the true size)."""
        self.halo.radius = max(4.0, 0.016 * span)
        self._size_model(float(min(2.0, max(1.0, 0.02 * span / WAMV20.length))))

    def show_pose(self, mission: MissionResult, k: int) -> None:
        """Put the boat at recorded step ``k`` and draw the wake up to it."""
        k = int(min(max(k, 0), len(mission.times) - 1))
        x, y, psi = (float(v) for v in mission.states[k, :3])
        self.frame.position = (x, y, style.Z_BOAT)
        self.frame.wxyz = yaw_wxyz(psi)
        self.frame.visible = True
        seg = style.polyline_segments(mission.states[: k + 1, :2], style.Z_WAKE)
        self.wake.points = style.or_placeholder(seg)
        self.wake.visible = len(seg) > 0

    def start(self, mission: MissionResult) -> None:
        """Replay ``mission`` from its start in a thread."""
        self.stop()
        self.mission = mission
        self._stop.clear()
        self._thread = threading.Thread(
            target=self._run, args=(mission,), name="boat", daemon=True
        )
        self._thread.start()

    def stop(self) -> None:
        self._stop.set()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout=2.0)
        self._thread = None

    def hide(self) -> None:
        self.stop()
        self.frame.visible = False
        self.wake.visible = False

    def _run(self, mission: MissionResult) -> None:
        t_mission, last = 0.0, time.perf_counter()
        end = float(mission.times[-1])
        while not self._stop.is_set():
            now = time.perf_counter()
            t_mission = min(end, t_mission + (now - last) * self.speedup)
            last = now
            k = int(np.searchsorted(mission.times, t_mission, side="right")) - 1
            self.show_pose(mission, k)
            done = t_mission >= end
            if self.on_progress is not None:
                self.on_progress(t_mission, float(mission.cross_track[max(k, 0)]), done, mission)
            if done:
                return
            self._stop.wait(1.0 / FPS)
