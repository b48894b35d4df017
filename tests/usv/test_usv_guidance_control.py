"""LOS guidance along polylines, PID anti-windup and yaw-priority thruster mixing."""

import math

import numpy as np
import pytest

from planner.usv import (
    WAMV20,
    AutopilotGains,
    AutopilotState,
    LOSState,
    PIDGains,
    PolylinePath,
    autopilot_step,
    cross_track_error,
    los_step,
    mix_thrusters,
    pid_step,
)


def test_polyline_drops_repeated_points_and_measures_length():
    path = PolylinePath(np.array([[0, 0], [0, 0], [3, 4], [3, 4], [3, 10]]))
    assert path.points.tolist() == [[0, 0], [3, 4], [3, 10]]
    assert path.length == pytest.approx(11.0)
    assert path.point_at(7.0) == pytest.approx([3.0, 6.0])
    with pytest.raises(ValueError):
        PolylinePath(np.array([[1.0, 1.0], [1.0, 1.0]]))


def test_los_on_a_straight_line_is_the_lookahead_law():
    path = PolylinePath(np.array([[0.0, 0.0], [100.0, 0.0]]))
    out = los_step(path, LOSState(), (10.0, 2.0), lookahead=8.0)
    assert out.cross_track == pytest.approx(2.0)  # left of the path is positive
    assert out.heading == pytest.approx(math.atan2(-2.0, 8.0))  # steer back to the right
    assert out.state.progress == pytest.approx(10.0)
    right = los_step(path, LOSState(), (10.0, -3.0), lookahead=8.0)
    assert right.cross_track == pytest.approx(-3.0)
    assert right.heading == pytest.approx(math.atan2(3.0, 8.0))
    assert out.distance_to_goal == pytest.approx(math.hypot(90.0, 2.0))


def test_los_aims_around_a_corner_and_switches_segment():
    path = PolylinePath(np.array([[0.0, 0.0], [20.0, 0.0], [20.0, 20.0]]))
    before = los_step(path, LOSState(), (16.0, 0.0), lookahead=8.0)
    assert before.state.segment == 0
    assert before.heading == pytest.approx(math.atan2(4.0, 4.0))  # aim point at (20, 4)
    past = los_step(path, before.state, (21.0, 3.0), lookahead=8.0)
    assert past.state.segment == 1
    assert past.cross_track == pytest.approx(-1.0)  # right of the northbound leg
    assert past.state.progress == pytest.approx(23.0)


def test_progress_never_goes_back():
    path = PolylinePath(np.array([[0.0, 0.0], [20.0, 0.0], [20.0, 20.0]]))
    state = LOSState()
    for point in [(x, 0.0) for x in range(0, 20, 2)] + [(20.0, y) for y in range(0, 11, 2)]:
        state = los_step(path, state, point, lookahead=5.0).state
    assert state.segment == 1 and state.progress == pytest.approx(30.0)
    back = los_step(path, state, (5.0, 0.0), lookahead=5.0)  # pushed back near the start
    assert back.state.segment == 1
    assert back.state.progress == pytest.approx(30.0)


def test_projection_does_not_jump_across_a_wall_to_a_far_part_of_the_path():
    # a hairpin: out along y = 0, back along y = 6; 200 m of path separate the two legs here
    path = PolylinePath(np.array([[0.0, 0.0], [100.0, 0.0], [100.0, 6.0], [0.0, 6.0]]))
    out = los_step(path, LOSState(), (5.0, 4.0), lookahead=8.0)  # nearer the return leg
    assert out.state.segment == 0
    assert out.cross_track == pytest.approx(4.0)


def test_cross_track_error_to_the_whole_path():
    path = PolylinePath(np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]]))
    d = cross_track_error(path, np.array([[5.0, 2.0], [12.0, 5.0], [13.0, -4.0]]))
    assert d == pytest.approx([2.0, 2.0, 5.0])


def test_pid_saturates_and_does_not_wind_up():
    g = PIDGains(kp=10.0, ki=5.0)
    integral = 0.0
    for _ in range(1000):
        out, integral = pid_step(g, integral, error=100.0, error_rate=0.0, dt=0.1, low=-50, high=50)
        assert out == 50.0
    assert integral == 0.0  # frozen while saturated in the error's direction
    # once the error reverses, the output leaves saturation immediately
    out, integral = pid_step(g, integral, error=-1.0, error_rate=0.0, dt=0.1, low=-50, high=50)
    assert out == pytest.approx(-10.0)
    g = PIDGains(kp=0.0, ki=1.0, i_limit=3.0)
    integral = 0.0
    for _ in range(100):
        _, integral = pid_step(g, integral, 1.0, 0.0, 1.0, -100.0, 100.0)
    assert integral == 3.0


def test_mixer_respects_thruster_limits_and_gives_yaw_priority():
    rng = np.random.default_rng(1)
    f = WAMV20.max_forward_thrust  # 242.7 N
    for surge, yaw in rng.uniform([-800, -900], [800, 900], size=(500, 2)):
        left, right = mix_thrusters(surge, yaw)
        assert -100.0 - 1e-9 <= left <= f + 1e-9 and -100.0 - 1e-9 <= right <= f + 1e-9
        if abs(yaw) <= WAMV20.max_yaw_moment:
            assert 1.03 * (right - left) == pytest.approx(yaw)  # yaw met first
    assert mix_thrusters(400.0, 0.0) == (200.0, 200.0)
    assert mix_thrusters(900.0, 0.0) == (f, f)
    left, right = mix_thrusters(500.0, 103.0)  # 50 N of differential: common cut to f - 50 N
    assert (left, right) == pytest.approx((f - 100.0, f))


def test_autopilot_turns_towards_the_desired_heading():
    gains = AutopilotGains()
    left, right, state = autopilot_step(
        gains,
        WAMV20,
        AutopilotState(),
        0.0,
        0.0,
        2.0,
        desired_heading=0.5,
        desired_speed=2.0,
        dt=0.05,
    )
    assert right > left  # counter-clockwise turn
    left, right, _ = autopilot_step(gains, WAMV20, state, 0.0, 0.0, 2.0, -0.5, 2.0, 0.05)
    assert left > right
    # heading error wraps: from 3.1 rad to -3.1 rad is a short counter-clockwise turn
    left, right, _ = autopilot_step(gains, WAMV20, AutopilotState(), 3.1, 0.0, 1.0, -3.1, 1.0, 0.05)
    assert right > left


def test_nearest_ahead_joins_within_reach_only():
    from planner.usv.guidance import nearest_ahead

    # a hairpin: the far leg passes 4 m from the start, the near one 1 m
    p = PolylinePath(np.array([[0.0, 0.0], [50.0, 0.0], [50.0, 4.0], [0.0, 4.0]]))
    seg, s, d = nearest_ahead(p, (10.0, 3.0), reach=20.0)
    assert (seg, s, d) == (0, pytest.approx(10.0), pytest.approx(3.0))
    seg, s, d = nearest_ahead(p, (10.0, 3.0), reach=200.0)  # the far leg is nearer
    assert seg == 2 and s == pytest.approx(94.0) and d == pytest.approx(1.0)
