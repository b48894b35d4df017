"""Obstacles that appear while sailing: painting, the blocked-path check, re-planning."""

import numpy as np
import pytest

from planner.collision import ClearanceChecker
from planner.maze import Maze
from planner.problem import PlanParams, PlanResult
from planner.usv import SimSettings, simulate_mission
from planner.usv.replan import (
    FAILED,
    PATH_CLEAR,
    REPLANNED,
    START_BLOCKED,
    ObstacleEvent,
    Replanner,
    paint_rectangle,
)


def water(width: int = 120, height: int = 60) -> Maze:
    return Maze(blocked=np.zeros((height, width), dtype=bool), resolution=1.0)


STRAIGHT = np.array([[10.0, 30.0], [110.0, 30.0]])
DETOUR = np.array([[0.0, 0.0], [15.0, 8.0], [40.0, 8.0], [55.0, 0.0], [70.0, 0.0]])


def fake_plan(calls):
    """A planner stand-in: a detour north of the wall, from wherever the boat is."""

    def plan(maze, start, goal, params, **kw):
        calls.append((np.asarray(start).copy(), np.asarray(goal).copy(), params, kw))
        pts = np.array([start, [60.0, 50.0], [85.0, 50.0], goal], dtype=float)
        return PlanResult("success", None, pts, {}, None)

    return plan


def test_paint_rectangle_blocks_the_overlapped_cells_only():
    m = paint_rectangle(water(), (10.2, 5.0, 12.0, 7.5))
    occ = m.occupancy  # [ix, iy]
    assert occ[10:12, 5:8].all() and occ.sum() == 2 * 3
    assert paint_rectangle(water(), (500.0, 500.0, 600.0, 600.0)).occupancy.sum() == 0
    with pytest.raises(ValueError):
        ObstacleEvent(1.0, 5.0, 5.0, 5.0, 9.0)
    with pytest.raises(ValueError):
        ObstacleEvent(-1.0, 0.0, 0.0, 1.0, 1.0)


def test_a_wall_across_the_path_makes_the_boat_replan_without_stopping():
    calls: list = []
    rp = Replanner(PlanParams(robot_radius=2.5), plan=fake_plan(calls))
    wall = ObstacleEvent(10.0, 70.0, 10.0, 74.0, 40.0)
    r = simulate_mission(STRAIGHT, maze=water(), obstacles=[wall], replanner=rp)
    assert len(r.replans) == 1
    rec = r.replans[0]
    assert rec.status == REPLANNED and rec.blocked and rec.t == 10.0
    assert rec.latency_ms >= 0.0 and rec.path is not None
    # re-planned from where the boat was at t = 10 s, to the same goal
    k = int(np.searchsorted(r.times, 10.0))
    assert np.allclose(calls[0][0], r.states[k, :2], atol=0.2)
    assert np.allclose(calls[0][1], STRAIGHT[-1])
    # the boat kept moving through the switch, reached the goal, and never touched the wall
    assert r.states[k, 3] > 1.0 and r.states[k + 1, 3] > 1.0
    assert r.reached_goal and not r.hull_collision
    assert r.real_path[:, 1].max() > 45.0  # it took the detour
    d = r.to_dict()["replans"][0]
    assert {"t", "latency_ms", "status"} <= set(d) and d["status"] == REPLANNED


def test_an_obstacle_off_the_path_needs_no_replan():
    calls: list = []
    rp = Replanner(PlanParams(robot_radius=2.5), plan=fake_plan(calls))
    side = ObstacleEvent(10.0, 60.0, 45.0, 64.0, 55.0)
    r = simulate_mission(STRAIGHT, maze=water(), obstacles=[side], replanner=rp)
    assert [rec.status for rec in r.replans] == [PATH_CLEAR] and not calls
    assert r.reached_goal and not r.hull_collision


def test_a_wall_painted_under_the_boat_is_reported_not_a_crash():
    calls: list = []
    rp = Replanner(PlanParams(robot_radius=2.5), plan=fake_plan(calls))
    # at t = 10 s the boat is near x = 25: a wall right next to it
    wall = ObstacleEvent(10.0, 20.0, 31.0, 40.0, 40.0)
    r = simulate_mission(STRAIGHT, maze=water(), obstacles=[wall], replanner=rp)
    rec = r.replans[0]
    assert rec.status == START_BLOCKED and "closer than the robot radius" in rec.reason
    assert not calls


def test_a_failed_plan_keeps_the_old_path():
    def no_path(maze, start, goal, params, **kw):
        return PlanResult("failure", "no route", np.zeros((0, 2)), {}, None)

    rp = Replanner(PlanParams(robot_radius=2.5), plan=no_path)
    wall = ObstacleEvent(20.0, 60.0, 0.0, 64.0, 60.0)  # cuts the water in two
    r = simulate_mission(STRAIGHT, maze=water(), obstacles=[wall], replanner=rp)
    assert r.replans[0].status == FAILED and r.replans[0].reason == "no route"
    assert r.hull_collision  # it sails on into the new wall, and says so


def test_replan_with_the_real_planner_on_a_small_maze():
    maze = water(90, 50)
    path = np.array([[8.0, 25.0], [82.0, 25.0]])
    wall = ObstacleEvent(5.0, 50.0, 12.0, 54.0, 38.0)
    rp = Replanner(PlanParams(robot_radius=2.5, time_limit_s=5.0))
    r = simulate_mission(path, maze=maze, obstacles=[wall], replanner=rp,
                         settings=SimSettings(max_time=300.0))
    rec = r.replans[0]
    assert rec.status == REPLANNED, rec.reason
    changed = paint_rectangle(maze, wall.rect)
    assert ClearanceChecker(changed, 2.5).path_free(rec.path)  # independent check
    assert r.reached_goal and not r.hull_collision


def test_a_painted_change_is_an_event_too():
    from planner.usv.replan import MazeChange

    maze = water()
    grid = np.zeros_like(maze.blocked)
    grid[20:51, 70:75] = True  # text rows 20..50 = y 9..40, x 70..75: across the lane
    change = MazeChange(10.0, grid)
    assert change.rect == (70.0, 9.0, 75.0, 40.0)
    assert change.apply(maze).blocked.sum() == grid.sum()
    calls: list = []
    rp = Replanner(PlanParams(robot_radius=2.5), plan=fake_plan(calls))
    r = simulate_mission(STRAIGHT, maze=maze, obstacles=[change], replanner=rp)
    assert r.replans[0].status == REPLANNED and r.reached_goal and not r.hull_collision
    with pytest.raises(ValueError, match="does not match"):
        MazeChange(1.0, np.zeros((3, 3), dtype=bool)).apply(maze)
