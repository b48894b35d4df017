"""Scene logic against a real viser server (port 0) with websocket clients standing in for
browser tabs: the maze texture, painting, start/goal refusal, planning and the trace player,
comparing, sailing, and per-tab sessions."""

from __future__ import annotations

from concurrent.futures import Future

import numpy as np
import pytest
from scene_helpers import FakeBrowser, cells, free_xy, session_of, wait_for
from viser import _messages

from app.scene import style
from app.scene.compare import Spread, spread_text
from app.scene.maze_view import texture_factor, tile_cells, tiles_for
from app.scene.trace_player import build_steps, frame_at
from planner.core.params import PlanParams
from planner.world.maze import Maze, MazeError, to_png


def _wall_xy(session) -> tuple[float, float]:
    rows, cols = np.nonzero(session.grid)
    return tuple(session.maze().cell_center(rows[:1], cols[:1])[0])


# ------------------------------------------------------------------------------------ texture
def test_texture_matches_the_grid(session, browser: FakeBrowser) -> None:
    h, w = session.grid.shape
    f = texture_factor((h, w))
    assert f == 8  # 40 x 60 cells: small mazes are upscaled to stay crisp
    tile = session.view.tiles["r0c0"]
    assert tile.image.shape == (h * f, w * f, 3)
    res = session.resolution
    assert (tile.render_width, tile.render_height) == (w * res, h * res)
    # viser draws image row 0 at -y: text row 0 (north) is the texture's last row
    expected = np.where(session.grid[::-1].repeat(f, 0).repeat(f, 1)[..., None],
                        np.array(style.WALL, np.uint8), np.array(style.FREE, np.uint8))
    np.testing.assert_array_equal(tile.image, expected)
    wait_for(lambda: "/maze/r0c0" in browser.names("ImageMessage"), what="tile sent")


def test_large_mazes_are_tiled(session) -> None:
    grid = np.zeros((600, 300), dtype=bool)
    grid[0] = grid[-1] = True
    session.load_maze(Maze(grid, name="tall"))
    assert texture_factor((600, 300)) == 3 and tile_cells((600, 300)) == 85  # 255 px
    assert len(session.view.tiles) == len(tiles_for((600, 300))) == 8 * 4
    assert texture_factor((1024, 1024)) == 2 and len(tiles_for((1024, 1024))) == 8 * 8
    assert session.view.tiles["r595c255"].image.shape == ((600 - 595) * 3, (300 - 255) * 3, 3)
    assert session.brush == 5


# ------------------------------------------------------------------------------------ painting
def test_click_paints_one_cell_and_updates_texture_and_count(session) -> None:
    assert session.brush == 1  # the default brush scales with the maze: 1 cell on 60 x 40
    xy = free_xy(session)
    walls = session.walls
    (row,), (col,) = session.maze_cell(xy)
    assert session.paint_at(xy) == 1
    assert session.grid[row, col]
    assert session.walls == walls + 1 == int(session.grid.sum())
    f, h = session.view.factor, session.grid.shape[0]
    pixel = session.view.tiles["r0c0"].image[(h - 1 - row) * f, col * f]
    assert tuple(pixel) == style.WALL
    assert f"walls: {walls + 1} cells" in session.ui.maze_info.content
    session.wall_mode = False
    assert session.paint_at(xy) == 1 and not session.grid[row, col]


def test_brush_and_drag_stroke(session) -> None:
    session.clear_all()
    outer = session.editor.outer_walls  # Clear all leaves the outer wall
    assert session.walls == outer > 0
    session.brush = 3
    assert session.paint_at((30.5, 20.5)) == 9
    session.brush = 1
    session.stroke("start", (5.5, 10.5))
    session.stroke("update", (15.5, 10.5))
    session.stroke("end", (15.5, 10.5))
    (row,), _ = session.maze_cell((5.5, 10.5))
    assert session.grid[row, 5:16].all()  # no gaps along the drag
    assert session.walls == outer + 9 + 11


def test_rectangle_fill_and_clear(session) -> None:
    session.clear_all()
    assert session.fill_rect((10.2, 5.2), (19.8, 14.8)) == 100
    session.wall_mode = False
    assert session.fill_rect((12.5, 7.5), (16.5, 11.5)) == 25
    assert session.walls == session.editor.outer_walls + 75


def test_posted_gestures_run_in_order(session) -> None:
    session.clear_all()
    session.post(session.stroke, "start", (5.5, 30.5))
    for x in range(6, 40):
        session.post(session.stroke, "update", (x + 0.5, 30.5))
    session.post(session.stroke, "end", (39.5, 30.5))
    assert session.wait_idle()
    (row,), _ = session.maze_cell((5.5, 30.5))
    assert session.grid[row, 5:40].all() and session.walls == session.editor.outer_walls + 35


# ------------------------------------------------------------------------------------ start/goal
def test_start_in_a_wall_is_refused_visibly(session, browser: FakeBrowser) -> None:
    before = session.start
    assert not session.move_endpoint("start", _wall_xy(session))
    assert session.start == before
    np.testing.assert_allclose(session.markers["start"].gizmo.position[:2], before)
    assert "refused" in session.ui.status.content and "inside a wall" in session.ui.status.content
    wait_for(lambda: any(m.get("type") == "NotificationShowMessage" for m in browser.messages),
             what="a notification")


def test_endpoint_closer_than_robot_radius_is_refused(session) -> None:
    session.set_form(robot_radius=3.0)
    assert session.endpoint_problem((1.5, 20.5)) is not None  # 0.5 m from the west wall
    assert not session.move_endpoint("goal", (1.5, 20.5))
    xy = free_xy(session)
    assert session.move_endpoint("goal", xy) and session.goal == xy


# ------------------------------------------------------------------------------------ planning
@pytest.fixture
def planned(session):
    """narrow-door with the paper's straight init: collision parts, RRT trees, a splice."""
    session.set_form(init="straight")
    future = session.plan()
    assert future is not None
    result = future.result(timeout=30)
    wait_for(lambda: session.result is result, what="the result in the session")
    session.player.pause()
    return session, result


def test_plan_goes_through_the_pool_and_reports(planned, pool) -> None:
    session, result = planned
    assert result.ok, result.reason
    assert len(pool.jobs) == 1 and pool.jobs[0].params.init == "straight"
    assert session.ui.status.content.count("success:")
    assert f"{result.metrics['path_length_m']:.0f} m" in session.ui.status.content


def test_the_result_panel_times_add_up_to_the_total(planned) -> None:
    session, result = planned
    line = next(x for x in session.ui.plan.result.content.split("\n\n") if x.startswith("total "))
    total, body = line.split(" · ")[0].removeprefix("total ").split(" ms = ")
    parts = dict(p.rsplit(" ", 1) for p in body.split(" + "))
    assert list(parts) == ["World/SDF", "route", "GPMP2", "RRT", "smoothing", "verify", "other"]
    assert sum(float(v) for v in parts.values()) == float(total)
    assert abs(float(total) - result.metrics["total_ms"]) <= 0.5
    engine = result.metrics["time_breakdown_ms"]
    labels = {"World/SDF": "world", "route": "route", "GPMP2": "gpmp2", "RRT": "rrt",
              "smoothing": "smoothing", "verify": "verify", "other": "other"}
    for label, key in labels.items():  # each shown part is the engine's, rounded
        assert abs(float(parts[label]) - engine[key]) < 1.0, label
    # the straight init's collision parts were re-planned (the engine's own number: an
    # RRT under half a millisecond shows 0 on screen)
    assert engine["rrt"] > 0


def test_trace_player_steps_through_gpmp2_iterates(planned) -> None:
    session, result = planned
    player = session.player
    events = result.trace.events
    iterates = [i for i, e in enumerate(events) if e.kind == "gpmp2_iterate"
                and e.stage == "global"]  # fmt: skip
    steps = [k for k, s in enumerate(player.steps) if s.event in iterates]
    assert len(steps) == len(iterates) >= 2
    for k, i in zip(steps, iterates, strict=True):
        player.show(k)
        drawn = np.asarray(player.layers["gpmp2"].points)[:, 0, :2]
        np.testing.assert_allclose(drawn, events[i].points[:-1], atol=1e-4)
        assert player.layers["gpmp2"].visible
        # the result's path, sent first, faint until the replay reaches it
        assert tuple(np.asarray(player.layers["final"].colors).reshape(-1)[:3]) == \
            style.faded(style.FINAL, 0.5)
    player.show(player.n_steps - 1)
    assert player.layers["final"].visible
    assert tuple(np.asarray(player.layers["final"].colors).reshape(-1)[:3]) == style.FINAL
    np.testing.assert_allclose(np.asarray(player.layers["final"].points)[-1, 1, :2],
                               result.path[-1], atol=1e-4)  # fmt: skip
    assert player.layers["parts"].visible and player.layers["rrt"].visible


def test_rrt_tree_grows_in_insertion_order(planned) -> None:
    session, result = planned
    player = session.player
    trees = [i for i, e in enumerate(result.trace.events) if e.kind == "rrt_tree"]
    assert trees
    i = max(trees, key=lambda j: len(result.trace.events[j].vertices))
    tree = result.trace.events[i]
    steps = [k for k, s in enumerate(player.steps) if s.event == i]
    counts = []
    for k in steps:
        player.show(k)
        seg = player.tree_points(i)
        n = player.tree_edge_count(i)
        counts.append(n)
        # the drawn edges are the first ones added, each child joined to its parent
        child = np.flatnonzero(tree.parents >= 0)[:n]
        np.testing.assert_allclose(seg[:n, 1, :2], tree.vertices[child], atol=1e-4)
        np.testing.assert_allclose(seg[:n, 0, :2], tree.vertices[tree.parents[child]], atol=1e-4)
    assert counts == sorted(counts) and counts[-1] == int((tree.parents >= 0).sum())
    player.show(steps[0] - 1)
    assert player.tree_edge_count(i) == 0  # stepping back hides a tree not yet grown


def test_frames_are_a_function_of_the_step(planned) -> None:
    _, result = planned
    steps = build_steps(result.trace.events)
    last = frame_at(result.trace.events, steps[-1])
    assert last.final is not None and last.spliced is not None and last.parts
    first = frame_at(result.trace.events, steps[0])
    assert first.final is None and not first.trees


def test_plan_button_over_the_wire(session, browser: FakeBrowser) -> None:
    uuid = session.ui.plan.plan_button._impl.uuid
    browser.send(_messages.GuiUpdateMessage(uuid, {"value": True}))
    wait_for(lambda: session.result is not None, timeout=30, what="a plan")
    assert "success:" in session.ui.status.content


def test_refuses_to_plan_from_a_walled_start(session) -> None:
    session.post(session.paint_at, session.start, True, 5)
    assert session.wait_idle()
    assert session.plan() is None
    assert "cannot plan" in session.ui.status.content


def test_compare_runs_each_planner_over_the_seeds(session, pool) -> None:
    session.set_form(seed=4)
    run = session.compare(("rrt-gpmp2", "rrtconnect", "gpmp2"), seeds=3)
    assert run is not None and run.total == 9
    assert run.finished.wait(60) and session.ui.compare.charts["total_ms"].visible
    assert {k: [s for s, _ in v] for k, v in session.compared.items()} == {
        "rrt-gpmp2": [4, 5, 6], "rrtconnect": [4, 5, 6], "gpmp2": [4, 5, 6]}
    jobs = [(j.params.planner, j.params.seed) for j in pool.jobs]
    assert ("rrtconnect", 5) in jobs and ("rrt-gpmp2", 6) in jobs
    rows = {r[0]: r for r in cells(session.ui.compare.table.content)}
    assert rows["RRTConnect"][1] == "3/3" and rows["GPMP2"][1] == "3/3"
    chart = session.ui.compare.charts["path_length_m"]
    assert len(chart.data) == 1 + 3 + 1  # x, a planner each, the medians
    lengths = sorted(r.metrics["path_length_m"] for _, r in session.compared["rrtconnect"])
    np.testing.assert_allclose(np.sort(chart.data[2][np.isfinite(chart.data[2])]), lengths)
    x = chart.data[0]  # RRTConnect is planner 1: its median ringed at x = 1, in its slot
    assert chart.data[4][x == 1.0] == pytest.approx([np.median(lengths)])
    assert np.isfinite(chart.data[4]).sum() == 3  # one median a planner, nothing else
    assert all(h.visible for k, h in session.compare_view.paths.items()
               if k in session.compared)  # fmt: skip
    assert not session.compare_view.paths["rrt"].visible
    # the banner quotes the table's medians
    total = np.median([r.metrics["total_ms"] for _, r in session.compared["gpmp2"]])
    shown = spread_text(Spread.of([total]))
    assert f"| GPMP2 3/3 paths, median {shown} ms" in session.ui.status.content
    assert rows["GPMP2"][2].split()[0] == shown  # the table's total-time median (bold)


class HeldPool:
    """Jobs whose futures the test completes itself."""

    def __init__(self) -> None:
        self.futures: list[Future] = []

    def submit_plan(self, job, timeout=None) -> Future:
        self.futures.append(Future())
        return self.futures[-1]


def test_cancel_stops_a_comparison(session, planned) -> None:
    _, result = planned
    session.pool = held = HeldPool()
    run = session.compare(("rrt-gpmp2", "rrt"), seeds=5)
    assert run is not None and len(held.futures) == 2  # two at a time, not all ten
    held.futures[0].set_result(result)
    assert len(held.futures) == 3 and run.done == 1  # one done: the next one starts
    session.cancel()
    assert "cancelled" in session.ui.status.content
    for f in held.futures[1:]:
        f.set_result(result)
    assert len(held.futures) == 3  # nothing more started
    assert not run.finished.is_set() and not session.ui.compare.charts["total_ms"].visible


def test_sail_animates_the_boat_along_the_path(session) -> None:
    session.load_named("open-field")  # the WAM-V (4.9 x 2.4 m) does not fit narrow-door's door
    future = session.plan()
    assert future is not None
    future.result(timeout=30)
    wait_for(lambda: session.result is not None, what="the result")
    mission = session.sail(animate=False).result(timeout=120)
    assert mission is not None and mission.reached_goal and not mission.hull_collision
    assert session.boat.frame.visible
    np.testing.assert_allclose(session.boat.frame.position[:2], mission.states[-1, :2])
    assert session.boat.wake_segments() == len(mission.times) - 1  # in pieces
    assert "cross-track" in session.ui.sail.sail_text.content


# ------------------------------------------------------------------------------------ mazes
def test_generate_upload_save_and_load(session) -> None:
    maze = session.generate("perfect", seed=3, size=32)
    assert maze is not None and session.grid.shape == (32, 32)
    text = "type octile\nheight 3\nwidth 4\nmap\n@@@@\n@..@\n@@@@\n"
    assert session.upload("tiny.map", text.encode()) is not None
    assert session.grid.shape == (3, 4) and session.maze_name == "tiny"
    grid = np.zeros((20, 30), dtype=bool)
    grid[:, 0] = True
    assert session.upload("img.png", to_png(Maze(grid))) is not None
    assert session.grid.shape == (20, 30) and session.grid[:, 0].all()
    assert session.upload("bad.json", b"{not json") is None
    assert session.grid.shape == (20, 30)
    assert session.save("my-room")
    assert "my-room" in session.library.names()
    session.load_named("narrow-door")
    assert session.grid.shape == (40, 60)
    session.load_named("my-room")
    assert session.grid.shape == (20, 30)


def rooms_map(side: int = 64, room: int = 16) -> str:
    """A Moving AI map of rooms joined by one-cell doors (like 16room_000.map)."""
    grid = np.zeros((side, side), dtype=bool)
    grid[::room, :] = grid[:, ::room] = True
    grid[-1, :] = grid[:, -1] = True
    for k in range(0, side - room, room):
        for j in range(room // 2, side, room):
            grid[k + room, j] = grid[j, k + room] = False  # a door in each wall
    rows = "\n".join("".join("@" if b else "." for b in r) for r in grid)
    return f"type octile\nheight {side}\nwidth {side}\nmap\n{rows}\n"


def test_an_uploaded_rooms_map_gets_its_start_and_goal_apart(session) -> None:
    session.set_form(robot_radius=2.5)  # too wide for a one-cell door
    assert session.upload("rooms.map", rooms_map().encode()) is not None
    (sx, sy), (gx, gy) = session.start, session.goal
    assert np.hypot(gx - sx, gy - sy) > 0.5 * 64  # opposite corners, not one room
    assert session.form.robot_radius < 0.5  # the radius that fits the doors, announced:
    assert session.ui.plan.radius.value == session.form.robot_radius
    assert session.endpoint_problem(session.start) is None
    assert session.endpoint_problem(session.goal) is None


BAD_UPLOADS = [  # issue 27: the first raised ValueError in the upload handler, unseen
    ("big.json", b'{"rows": ["..."], "robot_radius": "big"}', "robot_radius must be a number"),
    ("list.json", b"[1]", "maze JSON must be an object"),
    ("inf.json", b"1e400", "maze JSON must be an object"),
    ("deep.json", b"[" * 100_000, "nests too deeply"),
    ("huge.json", b'{"rows": ["..."], "goal": [' + b"9" * 400 + b", 1]}", "goal must be within"),
    ("x.png", b"%!PS-Adobe-3.0 EPSF-3.0\n%%BoundingBox: 0 0 9 9\n", "not a PNG file"),
    ("cut.png", to_png(Maze(np.zeros((50, 50), bool)))[:-10], "truncated"),
]


def test_a_bad_upload_is_a_red_notification_naming_the_problem(session, browser) -> None:
    before = session.grid.copy()
    for filename, content, words in BAD_UPLOADS:
        browser.messages.clear()
        session.post(session.upload, filename, content)  # as the upload button does
        assert session.wait_idle()

        def told(words=words) -> bool:
            return any(m.get("type") == "NotificationShowMessage" and words in str(m)
                       and "Cannot read the maze file" in str(m) for m in browser.messages)

        wait_for(told, what=f"the notification of {filename}")
        assert np.array_equal(session.grid, before)


def test_an_upload_parser_defect_is_still_a_notification(session, browser, monkeypatch) -> None:
    import app.scene.session as session_mod

    def broken(filename, content):
        raise RuntimeError("a defect")

    monkeypatch.setattr(session_mod, "parse_upload", broken)
    assert session.upload("m.json", b"{}") is None
    wait_for(lambda: any(m.get("type") == "NotificationShowMessage" and "logged" in str(m)
                         for m in browser.messages), what="the notification")


# ------------------------------------------------------------------------------------ sessions
def test_two_tabs_have_independent_sessions(scene_app, session, server) -> None:
    other = FakeBrowser(server.get_port())
    try:
        wait_for(lambda: len(scene_app.sessions) == 2, what="a second session")
        second = session_of(scene_app)
        assert second is not session and second.client.client_id != session.client.client_id
        session.clear_all()
        assert session.walls == session.editor.outer_walls < second.walls
        xy = free_xy(second)
        assert second.move_endpoint("start", xy)
        assert session.start != second.start
        assert session.view.tiles["r0c0"] is not second.view.tiles["r0c0"]
    finally:
        other.close()
    wait_for(lambda: len(scene_app.sessions) == 1, what="the disconnect")
    assert second.closed and not session.closed


# ------------------------------------------------------------------------------------ the wire
def _owner(browser: FakeBrowser, name: str) -> str:
    wait_for(lambda: name in browser.names("SetPositionMessage"), what=f"{name} sent")
    return next(m["owner"] for m in browser.messages if m.get("name") == name)


def _drag(browser: FakeBrowser, owner: str, a, b, modifier=None) -> None:
    for phase, end in (("start", a), ("update", b), ("end", b)):
        browser.send(_messages.SceneNodeDragMessage(
            phase=phase, name="/maze/r0c0", instance_index=None, start_position=(*a, 0.0),
            start_screen_pos=(0.5, 0.5), end_position=(*end, 0.0), end_screen_pos=(0.5, 0.5),
            button="left", modifier=modifier, owner=owner,
        ))  # fmt: skip


def test_click_on_the_canvas_paints_under_the_pointer(session, browser: FakeBrowser) -> None:
    session.clear_all()
    browser.send(_messages.ScenePointerMessage(
        event_type="click", ray_origin=(20.5, 30.5, 80.0), ray_direction=(0.0, 0.0, -1.0),
        screen_pos=((0.5, 0.5),), modifier=None,
    ))  # fmt: skip
    wait_for(lambda: session.walls == session.editor.outer_walls + 1, what="the painted cell")
    (row,), (col,) = session.maze_cell((20.5, 30.5))
    assert session.grid[row, col]


def test_drag_and_shift_drag_over_the_wire(session, browser: FakeBrowser) -> None:
    session.clear_all()
    outer = session.editor.outer_walls
    owner = _owner(browser, "/maze/r0c0")
    _drag(browser, owner, (5.5, 35.5), (25.5, 35.5))
    wait_for(lambda: session.walls == outer + 21, what="the stroke")
    _drag(browser, owner, (30.5, 5.5), (39.5, 14.5), modifier="shift")
    wait_for(lambda: session.walls == outer + 21 + 100, what="the rectangle")
    assert not session.view.rect_preview.visible


def test_gizmo_drop_in_a_wall_snaps_back(session, browser: FakeBrowser) -> None:
    owner = _owner(browser, "/start")
    before = session.start
    wall = _wall_xy(session)
    browser.send(_messages.TransformControlsDragStartMessage("/start", owner=owner))
    browser.send(_messages.TransformControlsUpdateMessage(
        "/start", (1.0, 0.0, 0.0, 0.0), (*wall, style.Z_MARKER), owner=owner))
    browser.send(_messages.TransformControlsDragEndMessage("/start", owner=owner))
    wait_for(lambda: "refused" in session.ui.status.content, what="the refusal")
    assert session.start == before
    np.testing.assert_allclose(session.markers["start"].gizmo.position[:2], before)
    good = free_xy(session)
    browser.send(_messages.TransformControlsDragStartMessage("/start", owner=owner))
    browser.send(_messages.TransformControlsUpdateMessage(
        "/start", (1.0, 0.0, 0.0, 0.0), (*good, style.Z_MARKER), owner=owner))
    browser.send(_messages.TransformControlsDragEndMessage("/start", owner=owner))
    wait_for(lambda: session.start == good, what="the accepted drop")


def test_plan_panel_settings_reach_the_job(session, browser: FakeBrowser, pool) -> None:
    ui = session.ui
    ui.plan.planner.value = "RRT global"
    ui.plan.init.value = "straight (paper)"
    ui.plan.step.value = 4.0
    ui.plan.seed.value = 7
    ui.plan.n_support.value = 33
    browser.send(_messages.GuiUpdateMessage(ui.plan.plan_button._impl.uuid, {"value": True}))
    wait_for(lambda: session.result is not None, timeout=30, what="a plan")
    params = pool.jobs[-1].params
    assert (params.planner, params.init, params.rrt.step, params.seed, params.n_support) == (
        "rrt", "straight", 4.0, 7, 33)
    assert params.robot_radius == pytest.approx(0.4)  # narrow-door's own radius
    assert session.player.n_steps > 1 and "rrt_tree" in {e.kind for e in session.player.events}
    assert params.turning_radius is None  # auto
    assert ui.plan.turn.value == pytest.approx(2.4) and ui.plan.turn.disabled  # min(6 x 0.4, 2.4) m


def test_turning_radius_from_the_plan_panel(session, browser: FakeBrowser, pool) -> None:
    ui = session.ui
    browser.send(_messages.GuiUpdateMessage(ui.plan.auto_turn._impl.uuid, {"value": False}))
    wait_for(lambda: not ui.plan.turn.disabled, what="the turning radius field to open")
    ui.plan.turn.value = 0.0
    browser.send(_messages.GuiUpdateMessage(ui.plan.plan_button._impl.uuid, {"value": True}))
    wait_for(lambda: session.result is not None and session.result.metrics.get(
        "turning_radius_m") == 0.0, timeout=30, what="a plan without curvature factors")
    assert pool.jobs[-1].params.turning_radius == 0.0


def test_saving_goes_to_the_api_store(session, tmp_path) -> None:
    from app.scene.library import StoreLibrary
    from app.store import MazeStore

    store = MazeStore(tmp_path / "mazes")
    session.library = StoreLibrary(store)
    session.paint_at(free_xy(session))
    assert session.save("door-edit")
    saved = store.get("door-edit")  # what GET /api/mazes/door-edit serves
    np.testing.assert_array_equal(saved.blocked, session.grid)
    assert saved.start == session.start and saved.robot_radius == pytest.approx(0.4)
    assert "door-edit" in session.library.names()
    assert not session.save("narrow-door")  # bundled names are read-only
    assert not session.save("../escape")


def test_the_store_library_refuses_a_start_in_a_wall(tmp_path) -> None:
    """As ``PUT /api/mazes/{name}`` does: a saved default problem must be plannable."""
    from app.scene.library import StoreLibrary
    from app.store import MazeStore

    library = StoreLibrary(MazeStore(tmp_path / "mazes"))
    walled = Maze.from_rows(["....", ".@@.", "...."], resolution=1.0, start=(1.5, 1.5),
                            goal=(3.5, 0.5), robot_radius=0.2)
    with pytest.raises(MazeError, match="start .* is inside an obstacle"):
        library.save(walled, "walled")
    assert "walled" not in library.names()
    fine = Maze.from_rows(["....", ".@@.", "...."], start=(0.5, 0.5), goal=(3.5, 0.5),
                          robot_radius=0.2)
    assert library.save(fine, "fine").startswith("saved")


def test_a_part_repaired_from_the_initial_path_is_drawn_as_its_local_path() -> None:
    from planner.core.trace import CollisionPartFound, FinalPath, RepairPath

    local = np.array([[1.0, 1.0], [2.0, 3.0], [4.0, 1.0]])
    events = [
        CollisionPartFound(0, (1.0, 1.0), (4.0, 1.0), np.array([[1.0, 1.0], [4.0, 1.0]])),
        RepairPath(0, "initial", local),
        FinalPath(local),
    ]
    steps = build_steps(events)
    assert [s.label for s in steps][1] == "part 0: the verified initial path put back in"
    frame = frame_at(events, steps[1])
    assert frame.solved_parts == {0}
    np.testing.assert_array_equal(frame.rrt_paths[0], local)
    assert frame.final is None


def test_a_second_global_run_clears_the_first_runs_parts() -> None:
    from planner.core.trace import CollisionPartFound, GPMP2Iterate, Note

    pts = np.array([[1.0, 1.0], [4.0, 1.0]])
    events = [
        GPMP2Iterate("global", 0, 10.0, pts),
        CollisionPartFound(0, (1.0, 1.0), (4.0, 1.0), pts),
        Note("GPMP2 again without the curvature factors"),
        GPMP2Iterate("global", 0, 9.0, pts + 1.0),
        GPMP2Iterate("global", 1, 5.0, pts + 2.0),
    ]
    steps = build_steps(events)
    assert len(frame_at(events, steps[1]).parts) == 1
    last = frame_at(events, steps[-1])
    assert last.parts == []
    np.testing.assert_array_equal(last.gpmp2, pts + 2.0)


def test_sharp_turns_show_as_red_dots_after_the_final_path(session) -> None:
    session.set_form(planner="rrt")  # RRT global keeps its corners
    future = session.plan()
    assert future is not None
    result = future.result(timeout=30)
    wait_for(lambda: session.result is result, what="the result in the session")
    session.player.pause()
    assert result.ok, result.reason
    rows = np.array(result.metrics["sharp_turn_points"])
    assert result.metrics["sharp_turns"] == len(rows) >= 1
    player = session.player
    label = player.steps[-1].label  # the final path and its sharp turns, as one step
    assert label.startswith("final path: ") and label.endswith("sharper than 30 deg/m (red dots)")
    player.show(player.n_steps - 2)  # the step before the final path: the result's, faint
    assert not player.sharp.visible
    assert tuple(np.asarray(player.layers["final"].colors).reshape(-1)[:3]) != style.FINAL
    player.show(player.n_steps - 1)
    assert player.layers["final"].visible and player.sharp.visible
    # viser keeps point clouds in float16: a few centimetres on a 60 m maze
    np.testing.assert_allclose(np.asarray(player.sharp.points)[:, :2], rows[:, :2], atol=0.05)
    assert "sharper than 30 deg/m" in session.ui.plan.result.content
    assert "red dots" in session.ui.plan.result.content
    player.show(0)
    assert not player.sharp.visible


def test_a_detour_round_starts_afresh_and_shows_what_it_avoids() -> None:
    from planner.core.trace import CollisionPartFound, Detour, FinalPath, InitialPath, RRTPath

    pts = np.array([[1.0, 1.0], [4.0, 1.0]])
    avoided = np.array([[2.0, 2.0], [3.0, 5.0]])
    events = [
        InitialPath("global", "geodesic", pts),
        CollisionPartFound(0, (1.0, 1.0), (4.0, 1.0), pts),
        RRTPath(0, pts),
        Detour(1, avoided, 1.0),
        InitialPath("global", "geodesic", pts + 1.0),
        FinalPath(pts + 1.0),
    ]
    steps = build_steps(events)
    assert steps[3].label == ("detour round 1: planning again on a route that keeps away from "
                              "2 sharp turns (brown disks)")
    before = frame_at(events, steps[2])
    assert len(before.parts) == 1 and len(before.rrt_paths) == 1 and before.avoided is None
    at = frame_at(events, steps[3])
    assert at.parts == [] and at.rrt_paths == [] and at.initial is None
    np.testing.assert_array_equal(at.avoided, avoided)
    assert at.avoided_radius == 1.0
    last = frame_at(events, steps[-1])
    np.testing.assert_array_equal(last.initial, pts + 1.0)
    np.testing.assert_array_equal(last.avoided, avoided)  # still shown with its round


def test_the_final_pass_starts_afresh_from_the_kept_path() -> None:
    from planner.core.trace import CollisionPartFound, FinalPass, FinalPath, GPMP2Iterate

    pts = np.array([[1.0, 1.0], [4.0, 1.0]])
    events = [
        GPMP2Iterate("global", 0, 10.0, pts),
        CollisionPartFound(0, (1.0, 1.0), (4.0, 1.0), pts),
        FinalPass(pts + 1.0, 3),
        GPMP2Iterate("smoothing", 0, 5.0, pts + 2.0),
        FinalPath(pts + 2.0),
    ]
    steps = build_steps(events)
    assert steps[2].label == ("final pass: one more smoothing pass from the kept path, which "
                              "turns sharply in 3 places")
    at = frame_at(events, steps[2])
    assert at.parts == [] and at.gpmp2 is None
    np.testing.assert_array_equal(at.spliced, pts + 1.0)
    last = frame_at(events, steps[-1])
    np.testing.assert_array_equal(last.smoothing, pts + 2.0)
    np.testing.assert_array_equal(last.final, pts + 2.0)


def test_detour_rounds_from_the_plan_panel(session, browser: FakeBrowser, pool) -> None:
    ui = session.ui
    assert ui.plan.detours.value == PlanParams().detour_rounds == 5
    ui.plan.detours.value = 0
    browser.send(_messages.GuiUpdateMessage(ui.plan.plan_button._impl.uuid, {"value": True}))
    wait_for(lambda: session.result is not None, timeout=30, what="a plan")
    assert pool.jobs[-1].params.detour_rounds == 0


def test_final_pass_from_the_plan_panel(session, browser: FakeBrowser, pool) -> None:
    ui = session.ui
    assert ui.plan.final_pass.value is PlanParams().final_pass is True
    ui.plan.final_pass.value = False
    browser.send(_messages.GuiUpdateMessage(ui.plan.plan_button._impl.uuid, {"value": True}))
    wait_for(lambda: session.result is not None, timeout=30, what="a plan")
    assert pool.jobs[-1].params.final_pass is False


def test_a_later_candidate_starts_the_drawing_afresh() -> None:
    from planner.core.trace import CandidateSpan, CandidateVerdict, InitialPath

    route = np.array([[0.0, 0.0], [1.0, 1.0]])
    events = [CandidateSpan(0, "geodesic", "the geodesic route"),
              InitialPath("global", "geodesic", route),
              CandidateVerdict(0, True, "10.0 m", 1.0),
              CandidateSpan(1, "margin", "a smaller margin")]
    steps = build_steps(events)
    assert "candidate 2: a smaller margin" in steps[-1].label
    assert frame_at(events, steps[2]).initial is not None
    assert frame_at(events, steps[-1]).initial is None  # the second candidate's own layers
