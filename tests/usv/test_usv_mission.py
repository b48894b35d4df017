"""Closed-loop missions: tracking bounds, hull-vs-maze collisions, wayfinding score, JSON."""

import json
import math

import numpy as np
import pytest

from planner.usv import (
    WAMV20,
    Disturbance,
    PolylinePath,
    SimSettings,
    hull_collisions,
    hull_footprint,
    score_waypoints,
    simulate_mission,
    wayfinding_errors,
)
from planner.world.maze import Maze

L_TURN = np.array([[0.0, 0.0], [150.0, 0.0], [150.0, 150.0]])


def open_water(width: int = 60, height: int = 30, res: float = 1.0) -> Maze:
    return Maze(blocked=np.zeros((height, width), dtype=bool), resolution=res)


def test_straight_line_is_tracked_exactly_in_calm_water():
    r = simulate_mission(np.array([[0.0, 0.0], [300.0, 0.0]]))
    assert r.reached_goal
    assert r.cross_track_max < 1e-9
    assert np.abs(r.states[:, [1, 2, 4, 5]]).max() < 1e-9
    # cruise 2 m/s from rest: 297 m (goal tolerance 3 m) in about 150 s plus the start-up
    assert 148.0 < r.time_to_goal < 156.0
    assert r.states[-1, 3] == pytest.approx(2.0, abs=0.02)


def test_straight_line_in_a_cross_current_settles_within_1_m():
    r = simulate_mission(
        np.array([[0.0, 0.0], [300.0, 0.0]]), disturbance=Disturbance(current=(0.0, 0.2))
    )
    assert r.reached_goal
    settled = r.times > 60.0
    assert r.cross_track[settled].max() < 1.0  # bound: 1 m after 60 s (measured ~0.4 m)
    assert r.cross_track_max < 1.5


LOS = SimSettings(guidance="los")


def test_ninety_degree_turn_is_followed_within_bounds():
    r = simulate_mission(L_TURN, settings=LOS)
    assert r.reached_goal
    assert r.cross_track_max < 2.5  # bound: 2.5 m at the corner (measured ~1.6 m)
    assert r.cross_track_mean < 0.3
    assert r.time_to_goal < 180.0  # 297 m at 2 m/s plus start-up and the corner
    # the mirrored path gives the mirrored run
    mirrored = simulate_mission(L_TURN * [1.0, -1.0], settings=LOS)
    assert mirrored.time_to_goal == pytest.approx(r.time_to_goal)
    assert mirrored.cross_track == pytest.approx(r.cross_track, abs=1e-6)
    assert mirrored.states[:, 1] == pytest.approx(-r.states[:, 1], abs=1e-6)


def test_zig_zag_with_current_reaches_goal():
    path = np.array([[0, 0], [100, 0], [100, 100], [200, 100], [200, 0], [300, 0]], float)
    r = simulate_mission(path, settings=LOS, disturbance=Disturbance(current=(0.2, 0.2)))
    assert r.reached_goal
    assert r.cross_track_max < 5.0  # bound: 5 m with a 0.28 m/s diagonal current
    assert r.cross_track_mean < 1.0


def test_max_time_without_reaching_the_goal():
    r = simulate_mission(L_TURN, settings=SimSettings(max_time=30.0))
    assert not r.reached_goal and r.time_to_goal is None
    assert r.mission_time == pytest.approx(30.0)


def test_mission_is_deterministic_and_decimated():
    s = SimSettings(record_every=10)
    a = simulate_mission(L_TURN, settings=s)
    b = simulate_mission(L_TURN, settings=s)
    assert np.array_equal(a.states, b.states)
    steps = round(a.mission_time / s.dt) + 1
    assert len(a.times) == math.ceil(steps / 10) + (1 if (steps - 1) % 10 else 0)
    assert a.times[-1] == pytest.approx(a.mission_time)
    assert a.states.shape == (len(a.times), 6) and a.thrusts.shape == (len(a.times), 2)
    assert np.all((a.thrusts >= -100.0) & (a.thrusts <= WAMV20.max_forward_thrust))


# ------------------------------------------------------------------ hull vs maze
def test_running_into_a_wall_is_a_collision():
    grid = np.zeros((30, 60), dtype=bool)
    grid[:, 40:43] = True  # a wall from x = 40 m to 43 m, across the whole map
    maze = Maze(blocked=grid, resolution=1.0)
    settings = SimSettings(record_every=1)
    r = simulate_mission(np.array([[10.0, 15.0], [55.0, 15.0]]), maze=maze, settings=settings)
    assert r.hull_collision  # (the model has no contact forces: the boat sails on through)
    k = np.searchsorted(r.times, r.collision_time)
    bow = r.states[k, 0] + WAMV20.length / 2
    assert 40.0 < bow < 40.0 + 0.15  # the bow has just entered the wall face (0.1 m/step)
    assert 10.0 < r.collision_time < 25.0


def test_open_water_has_no_collision():
    r = simulate_mission(np.array([[10.0, 15.0], [50.0, 15.0]]), maze=open_water())
    assert r.reached_goal and not r.hull_collision and r.collision_time is None


def test_the_footprint_matters_not_just_the_centre():
    grid = np.zeros((30, 60), dtype=bool)
    grid[30 - 1 - 11, 12] = True  # the cell x in [12, 13], y in [11, 12]
    maze = Maze(blocked=grid, resolution=1.0)
    pose = np.array([10.0, 10.0, 0.0])  # corners at x = 10 +/- 2.45, y = 10 +/- 1.2
    assert not maze.blocked[maze.cell_of(pose[None, :2])].any()  # the centre is clear
    assert hull_footprint(pose)[1] == pytest.approx([12.45, 11.2])  # port bow corner
    assert hull_collisions(maze, pose[None])[0]
    # a disc of the half-beam around the centre would miss the cell (2.24 m away)
    assert math.hypot(12.0 - 10.0, 11.0 - 10.0) > WAMV20.beam / 2
    # turned north, the same boat is clear of it; shifted back 0.5 m too
    assert not hull_collisions(maze, np.array([[10.0, 10.0, math.pi / 2]]))[0]
    assert not hull_collisions(maze, np.array([[9.5, 10.0, 0.0]]))[0]


def test_north_is_text_row_zero():
    grid = np.zeros((30, 60), dtype=bool)
    grid[:5] = True  # the five northmost text rows: y in [25, 30]
    maze = Maze(blocked=grid, resolution=1.0)
    assert hull_collisions(maze, np.array([[30.0, 24.0, 0.0]]))[0]
    assert not hull_collisions(maze, np.array([[30.0, 6.0, 0.0]]))[0]


def test_leaving_the_map_counts_as_blocked():
    maze = open_water()
    poses = np.array([[1.0, 15.0, 0.0], [30.0, 29.0, 0.0], [30.0, 15.0, 0.0], [-50, -50, 0]])
    assert hull_collisions(maze, poses).tolist() == [True, True, False, True]


@pytest.mark.parametrize("res", [1.0, 0.4])
def test_exact_hull_test_agrees_with_dense_sampling(res):
    rng = np.random.default_rng(7)
    grid = rng.random((int(30 / res), int(40 / res))) < 0.02
    maze = Maze(blocked=grid, resolution=res)
    poses = np.column_stack(
        [rng.uniform(3, 37, 400), rng.uniform(3, 27, 400), rng.uniform(-math.pi, math.pi, 400)]
    )
    exact = hull_collisions(maze, poses)
    # reference: the rectangle sampled every 2 cm; outside the map is blocked
    a = np.linspace(-WAMV20.length / 2, WAMV20.length / 2, 246)
    b = np.linspace(-WAMV20.beam / 2, WAMV20.beam / 2, 121)
    ga, gb = (g.ravel() for g in np.meshgrid(a, b))
    sampled = np.empty(len(poses), dtype=bool)
    for i, (x, y, psi) in enumerate(poses):
        px = x + ga * math.cos(psi) - gb * math.sin(psi)
        py = y + ga * math.sin(psi) + gb * math.cos(psi)
        row, col = maze.cell_of(np.column_stack([px, py]))
        sampled[i] = maze.blocked[row, col].any()
    assert exact.sum() > 20  # the case is not trivial
    # sampling can only miss overlaps thinner than its 2 cm spacing
    disagree = np.flatnonzero(exact != sampled)
    assert np.all(exact[disagree]) and len(disagree) <= 2


# ------------------------------------------------------------------ score and export
def test_wayfinding_score_is_zero_for_a_perfect_run():
    path = PolylinePath(np.array([[0.0, 0.0], [100.0, 0.0], [100.0, 50.0]]))
    wp = score_waypoints(path, 10.0)
    assert len(wp) == 16 and wp[-1].tolist() == pytest.approx([100.0, 50.0, math.pi / 2])
    # a trajectory through every waypoint with its heading: all errors 0
    assert wayfinding_errors(wp, wp).max() == pytest.approx(0.0, abs=1e-12)
    # 1 m off to the side everywhere and 0.1 rad off: error 1.1 per waypoint
    offset = wp + np.column_stack([-np.sin(wp[:, 2]), np.cos(wp[:, 2]), np.full(len(wp), 0.1)])
    assert wayfinding_errors(wp[1:-1], offset).tolist() == pytest.approx([1.1] * 14)


def test_wayfinding_score_grows_with_drift():
    path = np.array([[0.0, 0.0], [300.0, 0.0]])
    settings = SimSettings(goal_tolerance=0.5, guidance="los")  # ILOS would cancel the drift
    scores = [
        simulate_mission(path, settings=settings, disturbance=Disturbance(current=(0.0, c))).score
        for c in (0.0, 0.1, 0.2, 0.4)
    ]
    assert scores[0] < 0.05  # perfectly followed; only the 0.5 m arrival radius is left
    assert all(b > a + 0.1 for a, b in zip(scores, scores[1:], strict=False))
    assert scores[-1] > 0.5


def test_to_dict_is_json():
    grid = np.zeros((30, 60), dtype=bool)
    grid[:, 15:18] = True
    r = simulate_mission(
        np.array([[10.0, 15.0], [55.0, 15.0]]),
        maze=Maze(blocked=grid),
        disturbance=Disturbance(wind_speed=5.0, wind_direction=1.0),
        settings=SimSettings(max_time=10.0),
    )
    data = json.loads(json.dumps(r.to_dict(), allow_nan=False))
    assert data["hull_collision"] is True and isinstance(data["collision_time"], float)
    assert data["reached_goal"] is False and data["time_to_goal"] is None
    n = len(data["times"])
    assert len(data["states"]) == n and len(data["states"][0]) == 6
    assert len(data["thrusts"]) == n and len(data["real_path"]) == n
    assert len(data["cross_track"]) == n
    assert data["desired_path"] == [[10.0, 15.0], [55.0, 15.0]]
    assert isinstance(data["score"], float) and isinstance(data["cross_track_max"], float)


def test_a_ten_minute_mission_sails_to_the_goal():
    """A 1.43 km mission of eight legs (about 12 min at 2 m/s) reaches its goal; its speed
    (1 s of wall time per 10 simulated minutes at most) is bench/bench_usv.py's to measure,
    not a test's."""
    legs = [[0, 0], [250, 0], [250, 60], [0, 60], [0, 120], [250, 120], [250, 180], [0, 180]]
    path = np.array(legs, dtype=float)
    r = simulate_mission(path, maze=open_water(270, 200), settings=SimSettings(max_time=900))
    assert r.reached_goal and r.mission_time > 600.0
