"""USV mission simulation: a WAM-V 20 (VRX model) following a planned path, faster than real time.

Pure functions over numpy and frozen dataclasses; no ROS, no plotting.
"""

from .control import (
    AutopilotGains,
    AutopilotState,
    PIDGains,
    autopilot_step,
    mix_thrusters,
    pid_step,
    surge_feedforward,
)
from .dynamics import (
    Disturbance,
    kinetic_energy,
    rk4_step,
    saturate_thrust,
    simulate_open_loop,
    state_derivative,
    thrust_to_tau,
    wrap_angle,
)
from .guidance import LOSOutput, LOSState, PolylinePath, cross_track_error, los_step
from .params import (
    DEFAULT_VESSEL,
    VESSELS,
    WAMV20,
    BoatParams,
    Vessel,
    full_thrust_speed,
    steady_surge_speed,
    vessel,
    vrx_glf_thrust,
    wamv20,
)
from .simulate import (
    MissionResult,
    SimSettings,
    hull_collisions,
    hull_footprint,
    score_waypoints,
    simulate_mission,
    wayfinding_errors,
)

__all__ = [
    "DEFAULT_VESSEL",
    "VESSELS",
    "Vessel",
    "full_thrust_speed",
    "vessel",
    "vrx_glf_thrust",
    "WAMV20",
    "AutopilotGains",
    "AutopilotState",
    "BoatParams",
    "Disturbance",
    "LOSOutput",
    "LOSState",
    "MissionResult",
    "PIDGains",
    "PolylinePath",
    "SimSettings",
    "autopilot_step",
    "cross_track_error",
    "hull_collisions",
    "hull_footprint",
    "kinetic_energy",
    "los_step",
    "mix_thrusters",
    "pid_step",
    "rk4_step",
    "saturate_thrust",
    "simulate_mission",
    "simulate_open_loop",
    "state_derivative",
    "steady_surge_speed",
    "surge_feedforward",
    "thrust_to_tau",
    "wamv20",
    "score_waypoints",
    "wayfinding_errors",
    "wrap_angle",
]
