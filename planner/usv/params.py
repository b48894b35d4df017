"""Boat parameters: the WAM-V 20 as the VRX Gazebo plugins model it.

Body frame: x forward, y to port (left), z up; yaw ``r`` positive counter-clockwise. Units are SI
(kg, m, s, N); drag coefficients are the VRX ``usv_gazebo_dynamics_plugin`` values, with the
linear terms in N/(m/s) (N m/(rad/s) for yaw) and the quadratic ones in N/(m/s)^2.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class BoatParams:
    """Rigid-body, drag, hull and thruster constants of a twin-thruster surface vessel."""

    mass: float = 180.0  # kg
    izz: float = 446.0  # kg m^2, yaw inertia
    length: float = 4.9  # m, hull footprint along x
    beam: float = 2.4  # m, hull footprint along y
    added_mass_u: float = 0.0  # kg (VRX xDotU)
    added_mass_v: float = 0.0  # kg (VRX yDotV)
    added_mass_r: float = 0.0  # kg m^2 (VRX nDotR)
    x_u: float = 51.3  # N/(m/s), linear surge drag
    x_uu: float = 72.4  # N/(m/s)^2, quadratic surge drag
    y_v: float = 40.0  # N/(m/s), linear sway drag
    y_vv: float = 0.0  # N/(m/s)^2
    n_r: float = 400.0  # N m/(rad/s), linear yaw drag
    n_rr: float = 0.0  # N m/(rad/s)^2
    thruster_x: float = -2.37  # m, both thrusters (aft of the centre)
    thruster_y: float = 1.03  # m, port thruster at +y, starboard at -y
    max_forward_thrust: float = 250.0  # N per thruster
    max_reverse_thrust: float = 100.0  # N per thruster (magnitude)

    def __post_init__(self) -> None:
        for name in ("mass", "izz", "length", "beam", "thruster_y", "max_forward_thrust"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)!r}")
        for name in ("x_u", "x_uu", "y_v", "y_vv", "n_r", "n_rr", "max_reverse_thrust"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"{name} must be >= 0, got {getattr(self, name)!r}")

    @property
    def m11(self) -> float:
        """Surge inertia incl. added mass, kg."""
        return self.mass + self.added_mass_u

    @property
    def m22(self) -> float:
        """Sway inertia incl. added mass, kg."""
        return self.mass + self.added_mass_v

    @property
    def m33(self) -> float:
        """Yaw inertia incl. added inertia, kg m^2."""
        return self.izz + self.added_mass_r

    @property
    def max_yaw_moment(self) -> float:
        """Largest yaw moment of the pair (one full ahead, one full astern), N m."""
        return self.thruster_y * (self.max_forward_thrust + self.max_reverse_thrust)


def steady_surge_speed(params: BoatParams, total_thrust: float) -> float:
    """Speed (m/s) where ``x_u u + x_uu u|u| = total_thrust`` (N), solved in closed form."""
    t = float(total_thrust)
    a, b = params.x_uu, params.x_u
    sign = 1.0 if t >= 0 else -1.0
    t = abs(t)
    if a == 0.0:
        return sign * (t / b if b > 0 else float("inf"))
    return sign * (-b + (b * b + 4.0 * a * t) ** 0.5) / (2.0 * a)


WAMV20 = BoatParams()


def wamv20() -> BoatParams:
    """The WAM-V 20 of VRX (the defaults of :class:`BoatParams`)."""
    return WAMV20
