"""3-DOF WAM-V dynamics: rest, steady surge from the drag law, energy decay, current drift."""

import math

import numpy as np
import pytest

from planner.usv import (
    WAMV20,
    BoatParams,
    Disturbance,
    kinetic_energy,
    rk4_step,
    simulate_open_loop,
    state_derivative,
    steady_surge_speed,
    thrust_to_tau,
)

DT = 0.05


def analytic_surge(total_thrust: float, xu: float = 51.3, xuu: float = 72.4) -> float:
    """Positive root of xuu u^2 + xu u - T = 0."""
    return (-xu + math.sqrt(xu * xu + 4.0 * xuu * total_thrust)) / (2.0 * xuu)


def test_params_are_the_vrx_wamv():
    p = WAMV20
    assert (p.mass, p.izz, p.length, p.beam) == (180.0, 446.0, 4.9, 2.4)
    assert (p.x_u, p.x_uu, p.y_v, p.y_vv, p.n_r, p.n_rr) == (51.3, 72.4, 40.0, 0.0, 400.0, 0.0)
    assert (p.thruster_x, p.thruster_y) == (-2.37, 1.03)
    assert p.max_forward_thrust == pytest.approx(242.7, abs=0.05)  # VRX GLF at command +1
    assert p.max_reverse_thrust == 100.0
    with pytest.raises(ValueError):
        BoatParams(mass=0.0)


@pytest.mark.parametrize("pose", [(0.0, 0.0, 0.0), (3.0, -2.0, 1.0), (50.0, 7.5, -2.9)])
def test_rest_without_thrust_stays_at_rest(pose):
    state0 = np.array([*pose, 0.0, 0.0, 0.0])
    states = simulate_open_loop(state0, (0.0, 0.0), DT, 2000)
    assert np.abs(states - state0).max() <= 1e-12
    assert np.array_equal(state_derivative(state0, (0.0, 0.0)), np.zeros(6))


@pytest.mark.parametrize("thrust", [240.0, 150.0, 50.0])
def test_equal_thrust_settles_at_the_drag_speed(thrust):
    states = simulate_open_loop(np.zeros(6), (thrust, thrust), DT, 2400)  # 120 s
    expected = analytic_surge(2.0 * thrust)
    assert states[-1, 3] == pytest.approx(expected, rel=0.01)
    assert steady_surge_speed(WAMV20, 2.0 * thrust) == pytest.approx(expected, rel=1e-12)
    # straight run along +x: no heading, sway, yaw rate or lateral offset
    assert np.abs(states[:, [1, 2, 4, 5]]).max() < 1e-12
    assert states[-1, 0] == pytest.approx(np.sum(states[:-1, 3] + states[1:, 3]) * DT / 2, rel=1e-3)


def test_full_thrust_steady_speed_is_about_2_26_m_per_s():
    assert analytic_surge(2.0 * 242.666) == pytest.approx(2.259, abs=1e-3)
    states = simulate_open_loop(np.zeros(6), (250.0, 250.0), DT, 2400)  # clipped to 242.7 N
    assert states[-1, 3] == pytest.approx(2.259, rel=0.01)


def test_reverse_thrust_is_saturated_at_100_n():
    states = simulate_open_loop(np.zeros(6), (-400.0, -400.0), DT, 2400)
    assert states[-1, 3] == pytest.approx(-analytic_surge(200.0), rel=0.01)


def test_thrust_mixing_and_saturation():
    x, y, n = thrust_to_tau(1000.0, -1000.0)
    assert (x, y) == pytest.approx((WAMV20.max_forward_thrust - 100.0, 0.0))
    assert n == pytest.approx(1.03 * (-100.0 - WAMV20.max_forward_thrust))
    # more starboard thrust turns the boat counter-clockwise (positive yaw rate)
    states = simulate_open_loop(np.zeros(6), (50.0, 200.0), DT, 60)  # 3 s
    assert np.all(np.diff(states[:, 2]) > 0)
    assert states[-1, 5] == pytest.approx(1.03 * 150.0 / 400.0, rel=0.2)  # towards n_r r = N


def test_energy_is_never_created_without_thrust():
    state0 = np.array([0.0, 0.0, 0.3, 2.0, -0.8, 0.6])
    states = simulate_open_loop(state0, (0.0, 0.0), DT, 1200)  # 60 s coasting
    energy = kinetic_energy(states)
    assert energy[0] == pytest.approx(0.5 * (180 * 4.0 + 180 * 0.64 + 446 * 0.36))
    assert np.all(np.diff(energy) <= 1e-12 * energy[0])
    assert energy[-1] < 1e-3 * energy[0]


def test_coriolis_alone_conserves_energy():
    no_drag = BoatParams(x_u=0.0, x_uu=0.0, y_v=0.0, n_r=0.0)
    states = simulate_open_loop(np.array([0, 0, 0, 2.0, 0.5, 0.4]), (0.0, 0.0), DT, 1000, no_drag)
    energy = kinetic_energy(states, no_drag)
    assert np.all(np.diff(energy) <= 1e-12 * energy[0])  # RK4 may only lose energy
    assert energy[-1] == pytest.approx(energy[0], rel=1e-6)


def test_current_carries_the_boat():
    current = (0.5, -0.3)
    dist = Disturbance(current=current)
    states = simulate_open_loop(np.array([0, 0, 0.7, 0, 0, 0]), (0.0, 0.0), DT, 2400, WAMV20, dist)
    x, y, psi, u, v, _ = states[-1]
    vx = u * math.cos(psi) - v * math.sin(psi)
    vy = u * math.sin(psi) + v * math.cos(psi)
    assert (vx, vy) == pytest.approx(current, abs=1e-3)  # the boat approaches the current
    assert psi == pytest.approx(0.7, abs=1e-12)  # no yaw from a uniform current
    t = 2400 * DT
    assert (x / t, y / t) == pytest.approx(current, rel=0.05)


def test_boat_moving_with_the_current_feels_no_drag():
    cx, cy = 0.4, 0.2
    psi = 0.5
    u = cx * math.cos(psi) + cy * math.sin(psi)
    v = -cx * math.sin(psi) + cy * math.cos(psi)
    states = simulate_open_loop(
        np.array([1.0, 2.0, psi, u, v, 0.0]),
        (0.0, 0.0),
        DT,
        1000,
        WAMV20,
        Disturbance(current=(cx, cy)),
    )
    t = 1000 * DT
    assert states[-1, :2] == pytest.approx([1.0 + cx * t, 2.0 + cy * t], abs=1e-9)


def test_wind_force_pushes_to_the_drag_balance():
    dist = Disturbance(wind_force=(100.0, 0.0))
    states = simulate_open_loop(np.zeros(6), (0.0, 0.0), DT, 2400, WAMV20, dist)
    assert states[-1, 3] == pytest.approx(analytic_surge(100.0), rel=0.01)


def test_wind_speed_uses_the_vrx_coefficients():
    # 4 m/s of wind blowing towards +y on a boat heading +x: side force 0.5 * 4^2 = 8 N
    dist = Disturbance(wind_speed=4.0, wind_direction=math.pi / 2)
    d = state_derivative(np.zeros(6), (0.0, 0.0), WAMV20, dist)
    assert d[4] == pytest.approx(8.0 / 180.0)
    assert d[3] == pytest.approx(0.0, abs=1e-12) and d[5] == pytest.approx(0.0, abs=1e-12)
    # quartering wind adds the VRX yaw moment -2 * 0.33 * wx * wy
    dist = Disturbance(wind_speed=4.0, wind_direction=math.pi / 4)
    d = state_derivative(np.zeros(6), (0.0, 0.0), WAMV20, dist)
    assert d[5] == pytest.approx(-2.0 * 0.33 * 8.0 / 446.0)


def test_rk4_step_matches_open_loop_and_wraps_heading():
    s = np.array([0.0, 0.0, math.pi - 1e-3, 1.0, 0.0, 0.5])
    one = rk4_step(s, (100.0, 120.0), DT)
    assert -math.pi <= one[2] < math.pi
    assert one == pytest.approx(simulate_open_loop(s, (100.0, 120.0), DT, 1)[1])
