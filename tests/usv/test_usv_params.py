"""Vessel presets: the VRX values pinned, the GLF thrust curve, cruise speeds within reach."""

import numpy as np
import pytest

from planner.usv import (
    DEFAULT_VESSEL,
    VESSELS,
    full_thrust_speed,
    simulate_open_loop,
    vessel,
    vrx_glf_thrust,
)


def test_the_classic_vrx_thrust_curve():
    # usv_gazebo_thrust_plugin.cc, GlfThrustCmd: +242.7 N at command +1, -101.9 N at -1
    # (clipped to maxForceRev -100 N), about 0 at rest, monotonic in between
    assert vrx_glf_thrust(1.0) == pytest.approx(242.67, abs=0.01)
    assert vrx_glf_thrust(-1.0) == -100.0
    assert vrx_glf_thrust(-1.0, max_reverse=200.0) == pytest.approx(-101.85, abs=0.01)
    assert abs(vrx_glf_thrust(0.0)) < 0.1
    cmds = np.linspace(-1.0, 1.0, 201)
    thrust = np.array([vrx_glf_thrust(c) for c in cmds])
    assert np.all(np.diff(thrust[cmds > 0.02]) > 0) and np.all(np.diff(thrust[cmds < 0]) >= 0)


def test_vrx_classic_is_the_gazebo_classic_wamv():
    v = vessel("vrx-classic")
    p = v.params
    assert DEFAULT_VESSEL == "vrx-classic"
    assert (p.mass, p.izz, p.length, p.beam) == (180.0, 446.0, 4.9, 2.4)
    assert (p.added_mass_u, p.added_mass_v, p.added_mass_r) == (0.0, 0.0, 0.0)
    assert (p.x_u, p.x_uu, p.y_v, p.y_vv, p.n_r, p.n_rr) == (51.3, 72.4, 40.0, 0.0, 400.0, 0.0)
    assert p.max_forward_thrust == pytest.approx(vrx_glf_thrust(1.0))
    assert p.max_reverse_thrust == 100.0
    assert v.cruise_speed == 2.0


def test_vrx_2023_has_the_damping_of_pr_706():
    p = vessel("vrx-2023").params
    assert (p.x_u, p.x_uu, p.y_v, p.y_vv, p.n_r, p.n_rr) == (
        100.0, 150.0, 100.0, 100.0, 800.0, 800.0
    )
    classic = vessel("vrx-classic").params
    assert (p.mass, p.izz, p.max_forward_thrust) == (
        classic.mass, classic.izz, classic.max_forward_thrust
    )


def test_unknown_vessel_is_a_clear_error():
    with pytest.raises(ValueError, match="vrx-classic"):
        vessel("queen-mary")


@pytest.mark.parametrize("name", sorted(VESSELS))
def test_each_preset_can_reach_its_cruise_speed(name):
    v = vessel(name)
    top = full_thrust_speed(v.params)
    # the drag law x_u u + x_uu u^2 balances both engines at full thrust
    drag = v.params.x_u * top + v.params.x_uu * top * top
    assert drag == pytest.approx(2.0 * v.params.max_forward_thrust, rel=1e-9)
    # cruise leaves >= 10 % of the speed for steering differential thrust
    assert v.cruise_speed <= 0.9 * top
    # and the integrated model gets there at full thrust
    f = v.params.max_forward_thrust
    states = simulate_open_loop(np.zeros(6), (f, f), 0.05, 2400, params=v.params)
    assert states[-1, 3] == pytest.approx(top, rel=0.01)
    assert states[-1, 3] > v.cruise_speed


def test_full_thrust_speeds():
    assert full_thrust_speed(vessel("vrx-classic").params) == pytest.approx(2.259, abs=1e-3)
    assert full_thrust_speed(vessel("vrx-2023").params) == pytest.approx(1.496, abs=1e-3)


def test_the_planning_radius_covers_the_hull_and_the_tracking_margin():
    from planner.usv import TRACKING_MARGIN, mission_radius, planning_radius

    p = vessel("vrx-classic").params
    assert p.hull_reach == pytest.approx(np.hypot(2.45, 1.2))  # 2.73 m: half the diagonal
    assert TRACKING_MARGIN == 0.5
    assert planning_radius(p) == pytest.approx(p.hull_reach + 0.5)
    assert vessel("vrx-2023").planning_radius == pytest.approx(3.228, abs=1e-3)
    assert planning_radius(p, margin=0.0) == pytest.approx(p.hull_reach)
    assert mission_radius(p, 2.5) == planning_radius(p)  # usv-demo's 2.5 m is less
    assert mission_radius(p, 5.0) == 5.0 and mission_radius(p, None) == planning_radius(p)
    with pytest.raises(ValueError, match="margin"):
        planning_radius(p, margin=-1.0)
