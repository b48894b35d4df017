"""Live re-planning in the scene (the default): a change marks the shown result stale (faded,
a banner) and plans again by itself after a debounce; a newer change drops an older plan's
result; undo / redo of maze edits; Cancel; a loaded maze's radius change announced."""

from __future__ import annotations

import time
from collections.abc import Iterator

import numpy as np
import pytest
from scene_helpers import FakeBrowser, ThreadPlanPool, plan_and_wait, session_of, wait_for

from app.scene import SceneApp, Session, style
from planner.world.maze import Maze


@pytest.fixture
def live_app(server, pool: ThreadPlanPool, narrow_door: Maze) -> Iterator[SceneApp]:
    app = SceneApp(server, pool, maze=narrow_door, plan_on_connect=False)  # live by default
    yield app
    app.close()


@pytest.fixture
def live(live_app: SceneApp, browser: FakeBrowser) -> Iterator[Session]:
    s = session_of(live_app)
    assert s.live and s.ui.plan.live.value
    yield s
    s.wait_idle()


def _new_result(session: Session, old, timeout: float = 60.0):
    wait_for(lambda: session.result is not old and session.result is not None
             and not session.stale, timeout=timeout, what="a new result")  # fmt: skip
    return session.result


def test_moving_the_goal_re_plans_without_pressing_plan(live: Session, pool) -> None:
    old = plan_and_wait(live)
    jobs = len(pool.jobs)
    goal = (45.5, 30.5)
    assert live.endpoint_problem(goal) is None
    assert live.move_endpoint("goal", goal)
    # at once, before any plan: the old path is faded and the banner says it is stale
    assert live.stale
    status = live.ui.status.content
    assert 'data-kind="stale"' in status and "STALE" in status
    final = np.asarray(live.player.layers["final"].colors)
    assert tuple(final.reshape(-1, 3)[0]) == style.faded(style.FINAL)
    new = _new_result(live, old)
    assert len(pool.jobs) > jobs and pool.jobs[-1].goal == goal
    np.testing.assert_allclose(new.path[-1], goal, atol=1e-6)
    assert 'data-kind="ok"' in live.ui.status.content and "re-planned" in live.ui.status.content
    final = np.asarray(live.player.layers["final"].colors)
    assert tuple(final.reshape(-1, 3)[0]) == style.FINAL
    assert live.player.step == live.player.n_steps - 1  # drawn at once, not replayed
    assert live.plans.live_latency_ms is not None and live.plans.live_latency_ms > 0


def test_a_newer_change_drops_an_older_plans_result(live: Session) -> None:
    old = plan_and_wait(live)
    first = live.plan()  # a plan for the current goal ...
    assert first is not None
    goal = (45.5, 12.5)
    assert live.move_endpoint("goal", goal)  # ... superseded before its result arrives
    if not first.cancelled():
        dropped = first.result(timeout=60)
        new = _new_result(live, old)
        assert new is not dropped
    else:
        new = _new_result(live, old)
    np.testing.assert_allclose(new.path[-1], goal, atol=1e-6)


def test_a_burst_of_drops_shows_the_last_ones_plan(live: Session, pool) -> None:
    old = plan_and_wait(live)
    jobs = len(pool.jobs)
    for y in (12.5, 14.5, 16.5):  # each drop plans at once; a newer one drops its result
        assert live.move_endpoint("goal", (45.5, y))
    new = _new_result(live, old)
    assert len(pool.jobs) > jobs and pool.jobs[-1].goal == (45.5, 16.5)
    np.testing.assert_allclose(new.path[-1], (45.5, 16.5), atol=1e-6)


def test_a_burst_of_setting_changes_plans_once_for_the_last(live: Session, pool) -> None:
    old = plan_and_wait(live)
    live.plans.debounce_s = 10.0  # the changes below come far closer together than this
    jobs = len(pool.jobs)
    for radius in (0.35, 0.3, 0.25):  # as the radius field's handler does
        live.ui.plan.radius.value = radius
        live.set_form(robot_radius=radius)
    new = _new_result(live, old)
    assert len(pool.jobs) == jobs + 1 and pool.jobs[-1].params.robot_radius == 0.25
    assert new.ok


def test_a_stroke_across_the_path_re_plans_at_its_end(live: Session, pool) -> None:
    old = plan_and_wait(live)
    jobs = len(pool.jobs)
    live.brush = 1
    # a wall across the east room, from its north wall down to 15 m: the path from the door
    # to the goal must go round its south end
    live.stroke("start", (40.5, 39.5))
    live.stroke("update", (40.5, 15.5))
    assert live.stale and len(pool.jobs) == jobs  # no plan while the stroke goes on
    live.stroke("end", (40.5, 15.5))
    new = _new_result(live, old)
    assert len(pool.jobs) == jobs + 1
    # the worker's World is updated, not rebuilt, by the stroke as one rectangle (not one
    # per brush square: each rectangle is a windowed update)
    assert pool.jobs[-1].edits is not None and len(pool.jobs[-1].edits[1]) == 1
    assert new.ok, new.reason
    assert np.min(new.path[:, 1][np.abs(new.path[:, 0] - 40.5) < 1.0]) < 15.0  # round the end
    from planner.world.collision import ClearanceChecker

    checker = ClearanceChecker(live.maze(), live.form.robot_radius)
    assert checker.path_free(new.path)


def test_undo_and_redo_of_a_stroke(live: Session) -> None:
    live.set_live(False)
    before = live.grid.copy()
    assert live.ui.draw.undo_button.disabled
    live.brush = 1
    live.stroke("start", (20.5, 5.5))
    live.stroke("update", (20.5, 15.5))
    live.stroke("end", (20.5, 15.5))
    painted = live.grid.copy()
    assert int((painted & ~before).sum()) == 11
    live.click((40.5, 5.5))
    assert len(live.editor.history.undo) == 2 and not live.ui.draw.undo_button.disabled
    assert live.undo() and live.undo()
    np.testing.assert_array_equal(live.grid, before)
    assert live.walls == int(before.sum()) and live.ui.draw.undo_button.disabled
    assert not live.edited and "(edited)" not in live.ui.maze_info.content
    assert not live.undo()
    assert live.redo()
    np.testing.assert_array_equal(live.grid, painted)
    assert not live.ui.draw.redo_button.disabled
    live.click((40.5, 7.5))  # a new edit: what was undone can no longer be redone
    assert not live.editor.history.redo and live.ui.draw.redo_button.disabled
    # the texture follows
    f, h = live.view.factor, live.grid.shape[0]
    (row,), (col,) = live.maze_cell((20.5, 10.5))
    assert tuple(live.view.tiles["r0c0"].image[(h - 1 - row) * f, col * f]) == style.WALL


def test_undo_of_clear_all_puts_the_walls_back_and_re_plans(live: Session, pool) -> None:
    old = plan_and_wait(live)
    before = live.grid.copy()
    live.clear_all()
    assert live.walls == live.editor.outer_walls  # all but the outer wall
    cleared = _new_result(live, old)
    assert live.undo()
    np.testing.assert_array_equal(live.grid, before)
    _new_result(live, cleared)
    np.testing.assert_array_equal(pool.jobs[-1].maze.blocked, before)


def test_with_live_off_a_change_only_marks_the_result_stale(live: Session, pool) -> None:
    plan_and_wait(live)
    live.set_live(False)
    jobs = len(pool.jobs)
    assert live.move_endpoint("goal", (45.5, 30.5))
    assert live.stale and "press Plan" in live.ui.status.content
    time.sleep(3 * live.plans.debounce_s)
    assert len(pool.jobs) == jobs
    old = live.result
    live.set_live(True)  # turned back on: the stale result is re-planned
    new = _new_result(live, old)
    np.testing.assert_allclose(new.path[-1], (45.5, 30.5), atol=1e-6)


def test_cancel_drops_the_running_plans_result(live: Session) -> None:
    future = live.plan()
    assert future is not None and not live.ui.plan.cancel_button.disabled
    live.cancel()
    assert live.ui.plan.cancel_button.disabled and not live.ui.plan.plan_button.disabled
    if not future.cancelled():
        future.result(timeout=60)
    live.wait_idle()
    # the done callback runs on the pool's thread: wait for it, however loaded the machine
    wait_for(lambda: "cancelled" in live.ui.status.content, what="the cancelled status")
    assert live.result is None


def test_loading_a_maze_with_another_radius_says_so(live: Session, browser: FakeBrowser) -> None:
    live.set_live(False)
    assert live.form.robot_radius == pytest.approx(0.4)
    live.load_named("open-field")
    assert live.form.robot_radius == pytest.approx(1.0)

    def announced() -> bool:
        return any(m.get("type") == "NotificationShowMessage"
                   and "Robot radius changed" in str(m) for m in browser.messages)  # fmt: skip

    wait_for(announced, what="the radius notification")
    assert live.ui.plan.plan_maze.value == "open-field"


def test_walls_painted_while_sailing_leave_the_re_plan_to_the_boat(live: Session, pool) -> None:
    from app.scene.boat import SailOptions
    from planner.usv import PolylinePath

    live.load_named("open-field")  # live: the load plans by itself
    wait_for(lambda: live.result is not None, timeout=60, what="the loaded maze's plan")
    live.boat.speedup = 2.0
    mission = live.sail(SailOptions()).result(timeout=120)
    assert mission is not None and live.boat.sailing
    jobs = len(pool.jobs)
    poly = PolylinePath(live.result.path)  # the path sailed: planned for the hull
    ahead = poly.point_at(0.6 * poly.length)
    live.rect_gesture("end", (float(ahead[0] - 6), float(ahead[1] - 6)),
                      (float(ahead[0] + 6), float(ahead[1] + 6)))  # fmt: skip
    live.wait_idle()
    wait_for(lambda: live.mission is not mission, what="the re-simulated mission")
    assert live.boat.sailing or live.mission.replans
    assert len(pool.jobs) == jobs and not live.stale  # no scene re-plan under the boat
    live.boat.stop()


def test_a_finished_gesture_plans_at_once_a_setting_after_the_debounce(live: Session,
                                                                      pool) -> None:
    plan_and_wait(live)
    live.plans.debounce_s = 3600.0  # a debounce that never ends within the test
    jobs = len(pool.jobs)
    live.set_form(robot_radius=live.form.robot_radius * 0.9)  # a setting: debounced
    assert live.wait_idle()
    assert len(pool.jobs) == jobs and live.stale
    walls = int(live.grid.sum())
    live.post(live.paint_at, (3.0, 3.0), True, 1)
    live.post(live.edit_done, "painted")  # the pointer went up: no debounce to wait for
    assert live.wait_idle()
    assert len(pool.jobs) == jobs + 1
    assert live.grid.sum() > walls  # the paint added walls
    np.testing.assert_array_equal(live.pool.jobs[-1].maze.blocked, live.grid)  # the painted maze
