"""Start (green) and goal (red) markers on gizmos locked to the ground plane.

A drop is judged by ``validate(xy) -> str | None`` (the reason it is refused); a refused drop
snaps the gizmo back to where it was and reports through ``on_refused``.
"""

from __future__ import annotations

import logging
from collections.abc import Callable

import viser

from . import style

log = logging.getLogger(__name__)

XY = tuple[float, float]


class Endpoint:
    """One draggable endpoint: a transform gizmo with a coloured disc and a label."""

    def __init__(
        self,
        scene: viser.SceneApi,
        name: str,
        colour: style.Rgb,
        *,
        validate: Callable[[XY], str | None],
        on_moved: Callable[[str, XY], None],
        on_refused: Callable[[str, XY, str], None],
    ) -> None:
        self.name = name
        self.colour = colour
        self.validate = validate
        self.on_moved = on_moved
        self.on_refused = on_refused
        self.xy: XY = (0.0, 0.0)
        self.gizmo = scene.add_transform_controls(
            f"/{name}", scale=90.0, fixed=True, active_axes=(True, True, False),
            disable_rotations=True, depth_test=False, position=(0.0, 0.0, style.Z_MARKER),
        )
        self.disc = scene.add_cylinder(
            f"/{name}/disc", radius=1.0, height=0.2, color=colour, radial_segments=40,
            cast_shadow=False, receive_shadow=False,
        )
        self.label = scene.add_label(
            f"/{name}/label", name, position=(0.0, 0.0, 0.5), anchor="bottom-center",
        )
        self.gizmo.on_update(self._updated)

    def place(self, xy: XY, *, size: float, limits: XY) -> None:
        """Put the marker at ``xy`` with a disc of radius ``size`` (drops outside ``[0, w] x
        [0, h]`` are refused by ``validate``)."""
        self.xy = (float(xy[0]), float(xy[1]))
        self.gizmo.position = (self.xy[0], self.xy[1], style.Z_MARKER)
        self.disc.radius = size
        self.label.position = (0.0, 1.15 * size, 0.5)
        self.disc.color = self.colour

    def _updated(self, event: viser.TransformControlsEvent) -> None:
        pos = event.target.position
        xy = (float(pos[0]), float(pos[1]))
        reason = self.validate(xy)
        if event.phase != "end":
            self.disc.color = style.REFUSED if reason else self.colour
            self.label.text = f"{self.name}: {reason}" if reason else self.name
            return
        self.drop(xy, reason)

    def drop(self, xy: XY, reason: str | None = ...) -> bool:  # type: ignore[assignment]
        """Accept ``xy`` or snap back; returns whether it was accepted."""
        if reason is ...:
            reason = self.validate(xy)
        self.label.text = self.name
        self.disc.color = self.colour
        if reason:
            self.gizmo.position = (self.xy[0], self.xy[1], style.Z_MARKER)
            self.on_refused(self.name, xy, reason)
            return False
        self.xy = (float(xy[0]), float(xy[1]))
        self.gizmo.position = (self.xy[0], self.xy[1], style.Z_MARKER)
        self.on_moved(self.name, self.xy)
        return True
