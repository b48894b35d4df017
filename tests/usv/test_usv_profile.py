"""Guidance profiles: curvature, adaptive look-ahead, speed before turns, wall offset."""

import math

import numpy as np
import pytest

from planner.usv import PolylinePath
from planner.usv.profile import guidance_profile, path_curvature, wall_offset


def arc(radius: float, degrees: float, n: int = 400) -> np.ndarray:
    a = np.linspace(0.0, math.radians(degrees), n)
    return np.column_stack([radius * np.sin(a), radius * (1.0 - np.cos(a))])


def l_turn(radius: float = 10.0) -> PolylinePath:
    """100 m east, a left quarter circle of ``radius``, 100 m north."""
    a = arc(radius, 90.0) + [100.0, 0.0]
    pts = np.vstack([[0.0, 0.0], a, a[-1] + [0.0, 100.0]])
    return PolylinePath(pts)


def test_curvature_of_a_circle_is_one_over_r_and_signed():
    left = path_curvature(PolylinePath(arc(20.0, 180.0)), ds=0.5, window=6.0)
    assert np.median(left) == pytest.approx(1.0 / 20.0, rel=0.02)
    right = path_curvature(PolylinePath(arc(20.0, 180.0) * [1.0, -1.0]), ds=0.5, window=6.0)
    assert np.median(right) == pytest.approx(-1.0 / 20.0, rel=0.02)
    straight = path_curvature(PolylinePath(np.array([[0.0, 0.0], [50.0, 0.0]])), 0.5, 6.0)
    assert np.abs(straight).max() == 0.0


def test_speed_drops_before_the_turn_and_lookahead_shrinks_in_it():
    path = l_turn(10.0)
    prof = guidance_profile(path, cruise_speed=2.0, lookahead_max=8.0, lookahead_min=4.0,
                            lateral_accel=0.1, decel=0.05, min_speed=0.5)
    s = np.arange(len(prof.speed)) * prof.ds
    turn_start, turn_end = 100.0, 100.0 + 0.5 * math.pi * 10.0
    in_turn = (s > turn_start + 3) & (s < turn_end - 3)
    # u^2 kappa <= a_lat in the turn: u <= sqrt(0.1 * 10) = 1 m/s
    assert prof.speed[in_turn].max() == pytest.approx(1.0, abs=0.05)
    # reached by a 0.05 m/s^2 deceleration: 2^2 - 1^2 = 2 a d -> slowing starts ~30 m before
    assert prof.speed[s < turn_start - 35].min() == 2.0
    assert prof.speed[(s > turn_start - 20) & (s < turn_start - 5)].max() < 2.0
    assert np.all(np.diff(prof.speed[(s > 50) & (s < turn_start)]) <= 1e-12)
    assert prof.speed[s > turn_end + 40].min() == 2.0  # back to cruise after it
    assert prof.lookahead[s < 80].min() == 8.0
    # lo + (hi - lo) / (1 + hi kappa) = 4 + 4 / 1.8 in a turn of radius 10 m
    assert prof.lookahead[in_turn].max() == pytest.approx(4.0 + 4.0 / 1.8, abs=0.02)
    assert prof.lookahead.min() >= 4.0


def test_wall_offset_moves_away_from_a_near_wall_only():
    path = PolylinePath(np.array([[0.0, 0.0], [100.0, 0.0]]))

    def clearance(p: np.ndarray) -> np.ndarray:  # a wall along y = -3 for 40 < x < 60
        near = (p[:, 0] > 40) & (p[:, 0] < 60)
        return np.where(near, p[:, 1] + 3.0, 50.0)

    off = wall_offset(path, clearance, ds=0.5, wanted=4.5, max_offset=1.5, smooth=8.0)
    s = np.arange(len(off)) * 0.5
    assert off[(s > 45) & (s < 55)].min() == pytest.approx(1.5)  # to the left, away
    assert np.abs(off[(s < 25) | (s > 75)]).max() == 0.0
    assert off[(s > 30) & (s < 40)].max() > 0.0  # moves over before the wall

    def gap(p: np.ndarray) -> np.ndarray:  # walls at y = -3 and y = +4: a 7 m gap
        return np.minimum(p[:, 1] + 3.0, 4.0 - p[:, 1])

    centred = wall_offset(path, gap, ds=0.5, wanted=4.5, max_offset=1.5, smooth=8.0)
    assert np.allclose(centred[20:-20], 0.5)  # the middle of the gap, not into the far wall


def test_wall_offset_never_brings_the_boat_nearer_a_wall_than_the_path():
    """The spread of an offset (a running maximum over the look-ahead) must not carry it into
    a narrow gap next door, towards the gap's far wall: on usv-demo that put the aim 1 m
    towards the north wall of an 8 m gap just past a block corner, and the hull touched it."""
    path = PolylinePath(np.array([[0.0, 0.0], [100.0, 0.0]]))

    def clearance(p: np.ndarray) -> np.ndarray:
        x, y = p[:, 0], p[:, 1]
        block = np.where((x > 40) & (x < 50), y + 3.0, 50.0)  # a wall to the right only
        gap = np.where((x >= 50) & (x < 70), np.minimum(y + 3.5, 3.5 - y), 50.0)  # 7 m gap
        return np.minimum(block, gap)

    off = wall_offset(path, clearance, ds=0.5, wanted=4.5, max_offset=1.5, smooth=8.0)
    s = np.arange(len(off)) * 0.5
    assert off[(s > 42) & (s < 48)].min() == pytest.approx(1.5)  # away from the block
    pts = path.point_at(s)
    sailed = pts + off[:, None] * np.array([0.0, 1.0])  # + = left = +y on this path
    assert np.all(clearance(sailed) >= np.minimum(clearance(pts), 4.5) - 1e-9)
    assert np.abs(off[(s > 50) & (s < 70)]).max() == 0.0  # the gap is sailed in its middle
