"""What a newcomer tripped on (issue 31), in the scene: heavy drawings capped and thinned,
the legend's entries toggling their layers, the paint mode shown over every tab, loads that
Undo takes back, the outer wall kept by Erase, a readable Sail tab, the export formats this
install writes, the RRT* time note and the page's loading cover. Structure and counts only,
no timing."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scene_helpers import FakeBrowser, plan_and_wait, wait_for
from viser import _messages

from app.scene import budget, download
from app.scene.editor import MazeEditor, outer_wall
from app.scene.layers import BY_KEY, PATH_ONLY
from app.scene.trace_player import build_steps
from planner.core.planners import PLANNERS, SPECS, TITLES
from planner.core.trace import FinalPath, RRTTree

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def planned(session):
    """narrow-door with the paper's straight init: collision parts, RRT trees, a splice."""
    session.set_form(init="straight")
    return session, plan_and_wait(session)


def big_tree(n: int = 50_001, part: int = -1, seed: int = 0) -> RRTTree:
    """A tree of ``n`` vertices (``n - 1`` edges), each joined to an earlier one."""
    rng = np.random.default_rng(seed)
    vertices = rng.uniform(1.0, 39.0, size=(n, 2))
    parents = np.r_[-1, [rng.integers(0, k) for k in range(1, n)]]
    return RRTTree(part, 0, (0.0, 0.0, 60.0, 40.0), vertices, parents, True)


def synced(session, browser: FakeBrowser) -> None:
    """Wait until everything sent to ``browser`` so far has arrived (a marker status after
    it)."""
    session.wait_idle()
    mark = f"sync {len(browser.messages)} {id(browser)}"
    session.ui.set_status(mark)
    wait_for(lambda: any(mark in str(m) for m in list(browser.messages)[-50:]),
             what="the marker")  # fmt: skip


def updates(browser: FakeBrowser, name: str, prop: str) -> int:
    """How many updates of ``prop`` of node ``name`` the browser was sent."""
    return sum(1 for m in list(browser.messages)
               if m.get("type") == "SceneNodeUpdateMessage" and m.get("name") == name
               and prop in m.get("updates", {}))  # fmt: skip


# ------------------------------------------------------------------------------ heavy drawings
def test_a_tree_of_50000_edges_is_drawn_thinned_with_the_count_noted(session, browser) -> None:
    tree, path = big_tree(), np.array([[2.0, 2.0], [30.0, 20.0]])
    events = [tree, FinalPath(path)]
    steps = build_steps(events)
    tree_steps = [s for s in steps if s.event == 0]
    assert len(tree_steps) <= budget.TREE_GROWTH_STEPS
    stride = int(np.ceil(50_000 / budget.MAX_TREE_SEGMENTS))  # 13
    assert tree_steps[0].label.endswith(
        f"; {int(np.ceil(50_000 / stride))} of its 50000 edges drawn (1 in {stride})")
    player = session.player
    sent = updates(browser, "/trace/trees/growing", "points")
    player.load(events, scale=60.0, autoplay=False, path=path)
    for k in range(player.n_steps):  # every step, as the replay sends them
        player.show(k)
        assert player.tree_segments_drawn() <= budget.MAX_TREE_SEGMENTS
    assert player.tree_edge_count(0) == int(np.ceil(50_000 / stride))
    # the legend says so
    wait_for(lambda: "RRT tree" in [e.layer.label for e in session.ui.legend.entries],
             what="the legend's tree entry")  # fmt: skip
    assert session.ui.legend.buttons["trees"].label == f"RRT tree · 1 in {stride} edges drawn"
    # one update a growth step at most (and one for the last frame, shown first)
    synced(session, browser)
    assert updates(browser, "/trace/trees/growing", "points") - sent <= len(tree_steps) + 1


def test_unthinned_the_whole_tree_is_drawn(session, monkeypatch) -> None:
    monkeypatch.setattr(budget, "THINNING", False)
    player = session.player
    player.load([big_tree(20_001)], scale=60.0, autoplay=False)
    assert player.tree_edge_count(0) == 20_000


def test_every_tree_is_drawn_in_two_line_sets_sharing_the_cap(session, browser) -> None:
    trees = [big_tree(9_001, part=p, seed=p) for p in range(3)]
    player = session.player
    player.load(trees, scale=60.0, autoplay=False)
    assert set(player.trees) == {0, 1, 2}  # the latest tree of each part
    assert player.tree_segments_drawn() <= budget.MAX_TREE_SEGMENTS
    assert all(player.tree_edge_count(i) > 0 for i in range(3))
    synced(session, browser)
    names = browser.names("LineSegmentsMessage")
    assert not [n for n in names if n.startswith("/trace/tree/")]  # no handle per tree
    assert {"/trace/trees/growing", "/trace/trees/done"} <= set(names)


def test_the_path_is_sent_before_the_trace(session, browser) -> None:
    path = np.array([[2.0, 2.0], [30.0, 20.0]])
    start = len(browser.messages)
    session.player.load([big_tree(2_001), FinalPath(path)], scale=60.0, autoplay=True,
                        path=path)  # fmt: skip
    session.player.pause()

    def first(prefix: str) -> int:
        for k, m in enumerate(list(browser.messages)[start:]):
            if m.get("type") == "SceneNodeUpdateMessage" and m["name"].startswith(prefix) \
                    and "points" in m.get("updates", {}):
                return k
        return 10**9

    wait_for(lambda: first("/trace/final/lines") < 10**9, what="the path")
    assert first("/trace/final/lines") < first("/trace/trees/")
    assert first("/trace/final/lines") < first("/trace/initial")


def test_the_compared_median_runs_are_drawn_in_full_the_others_thin(session) -> None:
    from app.scene.compare import CompareView
    from planner.core.result import PlanResult
    from planner.core.trace import Trace

    def run(seed: int, total: float) -> tuple[int, PlanResult]:
        path = np.array([[1.0, 1.0 + seed], [50.0, 1.0 + seed]])
        return seed, PlanResult("success", None, path, {"total_ms": total, "path_length_m": 49.0},
                                Trace(enabled=False))  # fmt: skip

    view: CompareView = session.compare_view
    runs = {"rrt": [run(s, 10.0 * (s + 1)) for s in range(5)]}
    view.show(runs)
    assert len(view.paths["rrt"].points) == 1  # the median run (seed 2)
    np.testing.assert_allclose(view.paths["rrt"].points[0, 0, :2], (1.0, 3.0))
    assert len(view.others["rrt"].points) == 4 and view.others["rrt"].visible
    assert view.others["rrt"].thickness < view.paths["rrt"].thickness


def test_the_wake_goes_out_in_pieces_sent_once(session, browser) -> None:
    from app.scene.boat import SailOptions, simulate

    path = np.array([[5.0, 20.0], [255.0, 20.0]])  # no maze: open water
    mission = simulate(path, None, SailOptions())
    n = len(mission.times)
    assert n > 3 * budget.WAKE_PIECE
    for k in range(n):
        session.boat.show_pose(mission, k)
    assert session.boat.wake_segments() == n - 1
    synced(session, browser)
    for j in range((n - 1) // budget.WAKE_PIECE):  # each piece: created once, never updated
        assert browser.names("LineSegmentsMessage").count(f"/sail/wake/{j}") == 1
        assert updates(browser, f"/sail/wake/{j}", "points") == 0


# ------------------------------------------------------------------------------ the legend
def test_a_legend_entry_hides_and_shows_its_layer(planned, browser) -> None:
    session, _ = planned
    wait_for(lambda: session.ui.legend.entries, what="the legend")
    keys = [e.layer.key for e in session.ui.legend.entries]
    assert "final" in keys and "initial" in keys
    button = session.ui.legend.buttons["initial"]
    browser.send(_messages.GuiUpdateMessage(button._impl.uuid, {"value": True}))  # a click
    wait_for(lambda: not session.layers.frames["initial"].visible, what="the layer hidden")
    wait_for(lambda: "(hidden)" in button.label, what="the entry greyed")
    assert button.color == "gray"
    assert session.player.layers["initial"].name.startswith(BY_KEY["initial"].group + "/")
    session.toggle_layer("initial")
    assert session.layers.frames["initial"].visible and button.color == BY_KEY["initial"].colour
    synced(session, browser)


def test_path_only_is_a_clean_last_frame_in_one_click(planned) -> None:
    session, _ = planned
    session.player.show(0)
    session.show_path_only()
    assert session.player.step == session.player.n_steps - 1
    for key, frame in session.layers.frames.items():
        assert frame.visible == (key in PATH_ONLY), key
    assert session.player.layers["final"].visible
    session.show_all_layers()
    assert all(frame.visible for frame in session.layers.frames.values())


# ------------------------------------------------------------------------------ paint mode
def test_the_paint_mode_shows_over_every_tab_and_its_buttons_show_the_choice(session,
                                                                           browser) -> None:
    draw = session.ui.draw
    assert 'data-mode="wall"' in session.ui.paint_mode.content  # the header, over the tabs
    assert draw.wall_button.color != draw.erase_button.color == "gray"
    browser.send(_messages.GuiUpdateMessage(draw.erase_button._impl.uuid, {"value": True}))
    wait_for(lambda: not session.wall_mode, what="erase chosen")
    session.wait_idle()
    assert 'data-mode="erase"' in session.ui.paint_mode.content
    assert "erases" in session.ui.paint_mode.content
    assert draw.wall_button.color == "gray" != draw.erase_button.color
    assert draw.erase_button.icon != draw.wall_button.icon  # the chosen one ticked


# ------------------------------------------------------------------------------ loads undoable
def test_a_load_over_unsaved_edits_is_undone_by_undo(session) -> None:
    loaded = session.grid.copy()
    xy = (20.5, 30.5)
    session.paint_at(xy, True, 3)
    assert session.edit_done("painted")
    edited = session.grid.copy()
    assert session.load_named("open-field") is not None
    assert session.maze_name == "open-field" and not session.edited
    assert not session.ui.draw.undo_button.disabled  # Undo can take the load back
    assert session.undo()
    assert session.maze_name == "narrow-door" and session.edited
    np.testing.assert_array_equal(session.grid, edited)
    assert session.undo()  # and then the edit, as before the load
    np.testing.assert_array_equal(session.grid, loaded)
    assert session.redo() and session.redo()  # the edit, then the load again
    assert session.maze_name == "open-field"
    assert session.undo() and session.maze_name == "narrow-door"
    session.paint_at((40.5, 30.5), True, 1)
    session.edit_done("painted")  # a new edit: the load undone can no longer be redone
    assert not session.redo() and session.maze_name == "narrow-door"


def test_generate_is_undoable_too(session) -> None:
    assert session.generate("perfect", 3, 40) is not None
    assert session.undo() and session.maze_name == "narrow-door"


# ------------------------------------------------------------------------------ outer wall
def test_erasing_leaves_the_outer_wall() -> None:
    grid = np.zeros((20, 30), dtype=bool)
    grid[:2, :] = grid[-2:, :] = grid[:, :2] = grid[:, -2:] = True  # a 2-cell outer wall
    grid[2:12, 15] = True  # an inner wall meeting it
    outer = outer_wall(grid)
    assert outer[:2].all() and outer[:, -2:].all() and not outer[2:12, 15].any()
    e = MazeEditor(grid, 1.0)
    e.wall_mode = False
    assert e.paint(slice(0, 6), slice(10, 20), False) == 4  # the inner wall's top only
    assert e.grid[:2].all()
    e.paint(slice(None), slice(None), False)  # Clear all
    np.testing.assert_array_equal(e.grid, outer)
    assert e.walls == e.outer_walls


def test_the_outer_wall_survives_an_erase_in_the_scene(session) -> None:
    before = session.grid.copy()
    session.wall_mode = False
    session.paint_at((0.5, 20.5), False, 5)  # on the west edge
    session.edit_done("erased")
    h = session.grid.shape[0]
    assert session.grid[:, 0].all() == before[:, 0].all() and session.grid[h // 2, 0]
    session.clear_all()
    assert session.grid[0].all() and session.grid[-1].all()
    assert session.walls == session.editor.outer_walls


# ------------------------------------------------------------------------------ sailing
def test_a_replan_line_gives_time_latency_and_why() -> None:
    from app.scene.sail_ctl import replan_line
    from planner.usv.replan import ReplanRecord

    rec = ReplanRecord(83.2, (0, 0, 1, 1), True, "replanned", None, 99.4, (1.0, 0.0),
                       np.zeros((2, 2))).switched(84.1, 0.0, 0.0)  # fmt: skip
    assert replan_line(rec) == ("t = 83 s: walls painted across the path ahead: re-planned in "
                                "99 ms, the boat on the new path at 84 s")  # fmt: skip
    clear = ReplanRecord(12.0, (0, 0, 1, 1), False, "path_clear", None, 4.0, (1.0, 0.0))
    assert replan_line(clear).startswith("t = 12 s: walls painted, clear of the path ahead: no")
    failed = ReplanRecord(5.0, (0, 0, 1, 1), True, "failed", "no path", 40.0, (1.0, 0.0))
    assert "failed after 40 ms (no path): the boat keeps its path" in replan_line(failed)


def test_a_replan_under_way_adds_a_line_and_fades_the_old_path(session, browser,
                                                              monkeypatch) -> None:
    from scene_helpers import paint_across_path

    from app.scene.boat import SailOptions

    session.load_named("open-field")
    plan_and_wait(session)
    session.boat.speedup = 2.0
    resails = []
    resail = session.sailing.resail
    monkeypatch.setattr(session.sailing, "resail", lambda: resails.append(1) or resail())
    mission = session.sail(SailOptions()).result(timeout=120)
    assert mission is not None and session.boat.sailing
    # a stroke of many pointer events: one re-plan, when the pointer goes up
    x, y = session.result.path[len(session.result.path) // 2]
    for k in range(12):
        session.post(session.stroke, "start" if k == 0 else "update", (float(x - 6 + k), float(y)))
    session.post(session.stroke, "end", (float(x + 6), float(y)))
    session.wait_idle()
    paint_across_path(session, session.result.path)
    session.wait_idle()
    assert len(resails) == 2  # one a gesture
    wait_for(lambda: "Re-plans under way" in session.ui.sail.sail_text.content, timeout=60,
             what="the re-plan's line")  # fmt: skip
    text = session.ui.sail.sail_text.content
    assert "- t = " in text and " ms" in text and "walls painted" in text
    assert session.player.stale  # the plan's path, through the new wall, faded
    assert not any(m.get("type") == "NotificationShowMessage" and "while sailing" in str(m)
                   for m in browser.messages)  # a line, not a toast  # fmt: skip
    session.boat.stop()


def test_the_boat_is_drawn_at_a_visible_size_with_a_label(session) -> None:
    from planner.usv import WAMV20

    session.boat.set_scale(500.0)
    length = session.boat._parts["port"][0].dimensions[0]
    assert length == pytest.approx(0.045 * 500.0) and length > 4 * WAMV20.length
    assert session.boat.label.text == "boat"
    session.boat.set_scale(20.0)  # a small map: never under the true size
    assert session.boat._parts["port"][0].dimensions[0] == pytest.approx(WAMV20.length)


# ------------------------------------------------------------------------------ toasts, loading
def test_the_loading_state_and_the_ready_signal(session, browser) -> None:
    from app.scene.tabs import READY_HTML

    html = [m for m in browser.messages if m.get("type") == "GuiHtmlMessage"]
    assert any("loading the maze" in str(m) for m in html)  # the panel's first status
    wait_for(lambda: any("rrt-gpmp2-scene-ready" in str(m) for m in browser.messages),
             what="the ready signal")  # fmt: skip
    page = (ROOT / "static" / "index.html").read_text(encoding="utf-8")
    assert "rrt-gpmp2-scene-ready" in page and "rrt-gpmp2-scene-ready" in READY_HTML
    assert 'id="loading"' in page


def test_downloads_save_at_once_instead_of_leaving_a_link_toast(session, monkeypatch) -> None:
    sent: list = []
    monkeypatch.setattr(session.client, "send_file_download",
                        lambda name, content, **kw: sent.append(kw))
    plan_and_wait(session)
    assert download.download_path(session, "mcap")
    assert sent == [{"save_immediately": True}]
    assert "downloaded narrow-door.mcap" in session.ui.status.content


# ------------------------------------------------------------------------------ formats, RRT*
def test_the_formats_offered_are_those_planner_export_writes_here(session, monkeypatch) -> None:
    from planner import export

    # the base install writes all, the nav2 world (a zip) too
    assert download.formats_here() == (*export.FORMATS, *export.BUNDLES)
    real = export.missing_modules
    monkeypatch.setattr(export, "missing_modules",
                        lambda fmt: ["rosbags"] if fmt.name == "mcap" else real(fmt))
    assert "mcap" not in download.formats_here()
    # a maze without an origin is offered only what needs none
    assert download.writable(False) == ("mcap", "nav2")
    assert set(download.writable(True)) == {*export.FORMATS, *export.BUNDLES}
    # narrow-door: no origin
    assert tuple(session.ui.plan.export_format.options) == ("mcap", "nav2")


def test_the_planner_selectors_show_the_shared_titles(session, browser) -> None:
    """The browser gets the Plan tab's dropdown and the Compare tab's boxes labelled with
    planner.core.planners' titles, in its order; the RRT* box's hint is its note."""
    synced(session, browser)
    messages = list(browser.messages)
    dropdown = next(m for m in messages if m.get("type") == "GuiDropdownMessage"
                    and m["props"]["label"] == "Planner")  # fmt: skip
    assert dropdown["props"]["options"] == [TITLES[name] for name in PLANNERS]
    assert "RRTConnect global (simplified)" in dropdown["props"]["options"]
    boxes = {m["props"]["label"]: m["props"] for m in messages
             if m.get("type") == "GuiCheckboxMessage"}  # fmt: skip
    assert set(TITLES.values()) <= set(boxes)
    assert boxes["RRT* global"]["hint"] == SPECS["rrtstar"].note
    assert not boxes["RRTConnect global (simplified)"]["hint"]


def test_rrtconnect_draws_its_raw_path_faint_under_the_simplified_one(session) -> None:
    from app.scene import style

    def colour(handle) -> tuple[int, ...]:
        return tuple(int(c) for c in np.asarray(handle.colors).reshape(-1, 3)[0])

    session.load_named("open-field")  # (RRTConnect finds no way through narrow-door's door)
    session.set_form(planner="rrtconnect", seed=1)
    result = plan_and_wait(session)
    assert result.ok and result.metrics["planner"] == "rrtconnect"
    assert result.metrics["raw_length_m"] >= result.metrics["path_length_m"]
    player = session.player
    wait_for(lambda: not player.playing, timeout=30, what="the replay's end")
    player.show(player.n_steps - 1)
    rrt, final = player.layers["rrt"], player.layers["final"]
    raw = result.trace.of_kind("rrt_path")[0].points
    assert rrt.visible and len(rrt.points) == len(raw) - 1  # the raw path, a segment a leg
    assert colour(rrt) == style.faded(style.RRT, 0.45)
    assert len(final.points) == len(result.path) - 1 and colour(final) == style.FINAL
    kinds = [e.kind for e in player.events]
    player.show(next(k for k, st in enumerate(player.steps)
                     if kinds[st.event] == "rrt_path"))  # before the simplifier: in full
    assert colour(rrt) == style.RRT
    wait_for(lambda: "rrt" in session.ui.legend.buttons, what="the legend's RRT entry")
    assert "as found, faint under the simplified path" in session.ui.legend.buttons["rrt"].label


def test_rrt_star_says_it_spends_the_whole_time_limit(session) -> None:
    plan = session.ui.plan
    assert not plan.planner_note.visible
    plan.planner.value = "RRT* global"
    note = SPECS["rrtstar"].note  # planner.core.planners: the CLI and the API say it too
    assert plan.planner_note.visible and f"{note}: **10 s**" in plan.planner_note.content
    plan.time_limit.value = 4.0
    assert f"{note}: **4 s**" in plan.planner_note.content
    plan.planner.value = "RRT-GPMP2"
    assert not plan.planner_note.visible
    session.set_form(planner="rrtstar", time_limit_s=1.0)
    future = session.plan()
    assert f"RRT* global: {note} (1 s)" in session.ui.status.content  # while it plans
    future.result(timeout=60)
    compare = session.ui.compare
    assert not compare.rrtstar_note.visible
    compare.compare_pick["rrtstar"].value = True
    assert compare.rrtstar_note.visible and "time limit" in compare.rrtstar_note.content.lower()
