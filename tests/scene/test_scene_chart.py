"""A real chart in the scene (issue 29's Scene part): the bundled ENC cell opened as the world
(its picture sent, the raster planned on), the chart's words for a start on land, a click's
latitude and longitude, a plan drawn and checked against the vectors, the draft re-planning
live, sailing and exporting on it, and a maze picked afterwards closing the chart."""

from __future__ import annotations

import numpy as np
import pytest
from scene_helpers import FakeBrowser, plan_and_wait, session_of, wait_for

from app.scene import SceneApp, charts
from app.scene.charts import HARBOURS, bbox_text, list_charts, parse_bbox
from planner.charts_mission import chart_vessel
from planner.world.charts import ChartError

CELL = "US4MD81M"
LAND_AT = (38.775, -76.235)  # lat, lon: on LNDARE in St Michaels harbour
CHANNEL_AT = (38.79, -76.22)  # DEPARE 1.8 - 3.6 m


@pytest.fixture
def chart_session(server, pool, narrow_door, browser: FakeBrowser):
    app = SceneApp(server, pool, maze=narrow_door, plan_on_connect=False, live=False)
    s = session_of(app)
    s.charts.open(CELL)
    yield s
    s.wait_idle()
    app.close()


def _local(session, lat_lon) -> tuple[float, float]:
    x, y = session.charts.opened.world.to_local(np.array([lat_lon]))[0]
    return float(x), float(y)


def test_the_bundled_cells_are_listed() -> None:
    entries = list_charts()
    assert [e.id for e in entries] == [CELL]
    assert entries[0].kind == "s57" and entries[0].source == "bundled"
    assert entries[0].path.name == f"{CELL}.000" and entries[0].path.is_file()
    assert parse_bbox(bbox_text(HARBOURS[CELL].bbox)) == HARBOURS[CELL].bbox
    with pytest.raises(ChartError, match="four numbers"):
        parse_bbox("-76.2 38.7 nope")


def test_opening_the_chart_sends_its_picture(chart_session, browser: FakeBrowser) -> None:
    s = chart_session
    world = s.charts.opened.world
    assert s.charts.active and s.maze_name == CELL
    np.testing.assert_array_equal(s.grid, world.maze.blocked)  # the planner's raster
    assert s.origin == world.maze.origin  # so the geographic exports work
    assert s.form.robot_radius == pytest.approx(world.radius)
    wait_for(lambda: "/chart/map/picture" in browser.names("ImageMessage"), what="picture")
    image = s.charts.view.image
    assert image is not None and max(image.image.shape[:2]) <= 2048
    assert (image.render_width, image.render_height) == pytest.approx(world.maze.extent)
    assert "/chart/hazards/points" in browser.names("PointCloudMessage")
    assert all(not t.visible for t in s.view.tiles.values())  # the picture covers them
    keys = [e.layer.key for e in s.layers.entries()]
    assert "chart" in keys and "chart_hazards" in keys
    # NOT FOR NAVIGATION: on the map, over the panel's tabs, and in the Chart tab
    assert "NOT FOR NAVIGATION" in s.charts.view.notice.text
    assert s.ui.chart_notice.visible and "NOT FOR NAVIGATION" in s.ui.chart_notice.content
    assert s.ui.chart.legend.content.count("<span>") >= 8  # land, bands, hatch, points...
    assert "edition" in s.ui.chart.provenance.content
    # the harbour's mission: start and goal in navigable water
    assert s.problem_error() is None


def test_a_start_on_land_is_refused_in_the_charts_words(chart_session, browser) -> None:
    s = chart_session
    before = s.start
    land = _local(s, LAND_AT)
    assert "on land (LNDARE)" in s.endpoint_problem(land)
    assert not s.move_endpoint("start", land)
    assert s.start == before
    wait_for(lambda: any(m.get("type") == "NotificationShowMessage"
                         and "nearest navigable water" in str(m)
                         and "on land (LNDARE)" in str(m) for m in browser.messages),
             what="the library's message in a notification")


def test_a_click_reads_latitude_and_longitude_and_paints_nothing(chart_session) -> None:
    s = chart_session
    walls = s.walls
    xy = _local(s, CHANNEL_AT)
    assert s.click(xy) == 0 and s.walls == walls
    text = s.ui.chart.readout.content
    assert "38.79000 N, 76.22000 W" in text and "navigable for this vessel" in text
    label = s.charts.view.clicked  # and on the map, at the point
    assert "38.79000 N" in label.text and tuple(label.position[:2]) == pytest.approx(xy)
    assert s.stroke("start", xy) == 0 and s.walls == walls
    s.click(_local(s, LAND_AT))
    assert "on land" in s.ui.chart.readout.content
    assert "**start** (38.79" in s.ui.chart.readout.content  # the markers' too


def test_a_plan_on_the_chart_is_drawn_and_checked(chart_session, pool) -> None:
    s = chart_session
    result = plan_and_wait(s)
    job = pool.jobs[-1]
    np.testing.assert_array_equal(job.maze.blocked, s.charts.opened.world.maze.blocked)
    s.player.show(s.player.n_steps - 1)
    final = s.player.layers["final"]
    assert final.visible
    drawn = np.asarray(final.points).reshape(-1, 3)[:, :2]
    np.testing.assert_allclose(drawn[0], result.path[0], atol=1e-2)  # the path, drawn
    np.testing.assert_allclose(drawn[-1], result.path[-1], atol=1e-2)
    assert "final" in [e.layer.key for e in s.layers.entries()]
    check = s.charts.opened.world.check_path(result.path)
    assert check.clear
    assert "clear of the chart's hazards" in s.ui.status.content


def test_changing_the_draft_re_plans(server, pool, narrow_door, browser) -> None:
    app = SceneApp(server, pool, maze=narrow_door, plan_on_connect=False, live=True)
    try:
        s = session_of(app)
        s.wait_idle()
        s.charts.open(CELL)
        wait_for(lambda: s.result is not None, timeout=60, what="the chart's first plan")
        # start and goal in the 5.4 - 9.1 m off the harbour, where a 2 m draft still sails
        for name, lat_lon in (("start", (38.795, -76.205)), ("goal", (38.785, -76.205))):
            assert s.move_endpoint(name, _local(s, lat_lon))
        s.wait_idle()
        first, jobs = s.charts.opened, len(pool.jobs)
        assert s.charts.set_vessel(draft=2.0, ukc=0.5, air_draft=1.8)
        assert s.charts.opened is not first and s.charts.opened.world.vessel.draft == 2.0
        wait_for(lambda: len(pool.jobs) > jobs, what="a re-plan sent")
        # the raster is the deeper vessel's: more of the harbour is blocked
        assert pool.jobs[-1].maze.blocked.sum() > first.world.maze.blocked.sum()
        wait_for(lambda: s.result is not None and s.plans.future is None, timeout=60,
                 what="the re-plan's result")
        assert s.result.ok and "under 2.5 m" in s.ui.chart.legend.content
        # back to the WAM-V's draft: the window opened before is reused
        assert s.charts.set_vessel(draft=first.world.vessel.draft, ukc=0.5, air_draft=1.8)
        assert s.charts.opened is first
    finally:
        s.wait_idle()
        app.close()


def test_a_draft_the_start_cannot_take_is_a_notification(chart_session, browser) -> None:
    s = chart_session
    assert s.charts.set_vessel(draft=6.0, ukc=0.5, air_draft=1.8)  # the harbour is 2-3 m
    wait_for(lambda: any(m.get("type") == "NotificationShowMessage"
                         and "too shallow for the draft" in str(m)
                         for m in browser.messages), what="the notification")
    assert "too shallow" in s.problem_error()
    assert s.plan() is None


def test_sail_and_export_on_the_chart(chart_session) -> None:
    s = chart_session
    plan_and_wait(s)
    mission = s.sail(animate=False).result(timeout=120)
    assert mission is not None and len(mission.real_path) > 10
    sent = []
    s.client.send_file_download = lambda name, content, **kw: sent.append((name, content))
    assert s.download("gpx") is None  # posted
    s.wait_idle()
    assert sent and sent[0][0] == f"{CELL}.gpx" and b"<gpx" in sent[0][1]
    assert b'lat="38.7' in sent[0][1]  # geo-referenced at the harbour


def test_loading_a_maze_closes_the_chart(chart_session) -> None:
    s = chart_session
    s.load_named("paper-1", plan=False)
    assert not s.charts.active and s.charts.view.image is None
    assert all(t.visible for t in s.view.tiles.values())
    assert not s.ui.chart_notice.visible
    assert "chart" not in [e.layer.key for e in s.layers.entries()]


def test_a_window_is_cached() -> None:
    entry = list_charts()[0]
    home = HARBOURS[CELL]
    vessel = chart_vessel()
    a = charts.open_chart(entry, home.bbox, home.resolution, vessel)
    assert charts.open_chart(entry, home.bbox, home.resolution, vessel) is a


def test_the_session_and_panel_meet_the_chart_interfaces(chart_session) -> None:
    import subprocess
    import sys

    from app.scene.chart_ctl import ChartHost, ChartPanel

    for owner, protocol in ((chart_session, ChartHost), (chart_session.ui, ChartPanel)):
        names = {n for n in vars(protocol) if not n.startswith("_")}
        names |= set(protocol.__annotations__)
        assert all(hasattr(owner, n) for n in names), protocol.__name__
    # the listing and its cache know nothing of viser
    code = "import sys, app.scene.charts; assert 'viser' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)


def test_a_chart_in_the_store_is_listed_and_opens(server, pool, narrow_door, browser,
                                                   tmp_path) -> None:
    """The scene lists the REST API's chart store (``serve`` wires ``store_charts``): a cell
    stored under its own id (as ``PUT /api/charts/{id}`` leaves it) opens on its cell's
    harbour; a nav2 map of the store is listed (it opens as a maze), and one whose image is
    missing says so and opens nothing."""
    import shutil

    from app.chart_store import ChartStore
    from app.scene.charts import CHARTS_DIR, store_charts

    root = tmp_path / "charts"
    shutil.copytree(CHARTS_DIR / CELL, root / "my-copy")
    (root / "a-map").mkdir()
    (root / "a-map" / "map.yaml").write_text("image: map.pgm\nresolution: 1.0\n")
    listing = store_charts(ChartStore(root, CHARTS_DIR))
    assert [(e.id, e.source) for e in listing()] == [(CELL, "bundled"), ("a-map", "stored"),
                                                     ("my-copy", "stored")]
    app = SceneApp(server, pool, maze=narrow_door, plan_on_connect=False, live=False,
                   charts=listing)
    try:
        s = session_of(app)
        assert s.charts.open("my-copy") is not None and s.charts.active
        assert s.charts.opened.world.window is not None
        bbox = HARBOURS[CELL].bbox
        lat, lon = s.charts.opened.world.to_lat_lon(np.array([[0.0, 0.0]]))[0]
        assert bbox[0] - 0.01 <= lon <= bbox[2] + 0.01 and bbox[1] - 0.01 <= lat <= bbox[3] + 0.01
        notes = []
        s.notify = lambda title, body, error=False: notes.append((title, body))
        assert s.charts.open("a-map") is None  # its image is missing: said, nothing opened
        assert notes and notes[-1][0] == "Cannot open the chart" and s.charts.active
        s.wait_idle()
    finally:
        app.close()


# ------------------------------------------------------------------ reload, undo, radius, nav2
def _connect(app: SceneApp, port: int, storage: dict):
    """A new tab of the browser whose localStorage is ``storage``, and its session."""
    before = set(app.sessions)
    tab = FakeBrowser(port, storage=storage)
    wait_for(lambda: set(app.sessions) - before, what="a new session")
    s = app.sessions[max(set(app.sessions) - before)]
    assert s.wait_idle(30)
    return tab, s


def test_a_reload_opens_the_chart_again_with_its_picture(server, pool, narrow_door, tmp_path,
                                                          monkeypatch) -> None:
    from app.scene import drafts as drafts_module
    from app.scene.drafts import BROWSER_KEY, DraftStore

    monkeypatch.setattr(drafts_module, "DRAFT_ID_TIMEOUT_S", 60.0)  # a loaded machine
    store = DraftStore(tmp_path / "drafts")
    app = SceneApp(server, pool, maze=narrow_door, plan_on_connect=False, live=False,
                   drafts=store)
    storage: dict[str, str] = {}
    try:
        first, s1 = _connect(app, server.get_port(), storage)
        s1.charts.open(CELL)
        assert s1.charts.set_vessel(draft=1.2, ukc=0.4, air_draft=1.8)
        assert s1.move_endpoint("goal", _local(s1, CHANNEL_AT))
        s1.wait_idle()
        ref, goal = s1.charts.ref(), s1.goal
        wait_for(lambda: (d := store.load(storage.get(BROWSER_KEY, "0" * 32))) is not None
                 and d.chart == ref and d.maze.goal == pytest.approx(goal),
                 what="the draft with its chart")
        first.close()  # the reload
        wait_for(lambda: not app.sessions, what="the old session closed")
        again, s2 = _connect(app, server.get_port(), storage)
        try:
            assert s2.charts.active and s2.charts.ref() == ref  # window, cell and vessel
            assert s2.charts.opened.world.vessel.draft == 1.2
            wait_for(lambda: "/chart/map/picture" in again.names("ImageMessage"),
                     what="the picture sent to the new tab")
            assert all(not t.visible for t in s2.view.tiles.values())  # not a walled maze
            assert s2.goal == pytest.approx(goal) and s2.maze_name == CELL
            assert s2.ui.chart.draft.value == 1.2 and s2.ui.chart.ukc.value == 0.4
            assert "restored: your draft" in s2.ui.maze_info.content
            assert s2.origin == s2.charts.opened.world.maze.origin
        finally:
            s2.wait_idle()
            again.close()
    finally:
        app.close()


def test_a_draft_keeps_the_chart_it_is_the_raster_of() -> None:
    from app.scene.charts import ChartRef
    from app.scene.drafts import Draft
    from planner.world.maze import Maze

    ref = ChartRef(CELL, HARBOURS[CELL].bbox, 5.0, chart_vessel(draft=1.5, air_draft=None))
    maze = Maze(np.eye(4, dtype=bool), start=(0.5, 3.5), goal=(3.5, 0.5), robot_radius=3.0)
    back = Draft.from_json(Draft(maze, False, 1.0, ref).to_json())
    assert back.chart == ref and back.chart.vessel.air_draft is None
    assert Draft.from_json(Draft(maze, True, 1.0).to_json()).chart is None
    with pytest.raises(ChartError):
        ChartRef.from_dict({**ref.to_dict(), "bbox": [1, 2, 0, 3]})


def test_undo_and_redo_of_a_chart_open_it_again(chart_session) -> None:
    s = chart_session
    first = s.charts.opened
    assert s.undo()  # the maze before it
    assert not s.charts.active and s.maze_name == "narrow-door"
    assert all(t.visible for t in s.view.tiles.values())
    assert s.redo()  # the chart again, picture and all
    assert s.charts.active and s.charts.opened is first and s.maze_name == CELL
    assert s.charts.view.image is not None
    assert all(not t.visible for t in s.view.tiles.values())
    assert s.problem_error() is None


def test_the_plan_tabs_radius_is_the_vessels_on_a_chart(chart_session) -> None:
    s = chart_session
    first = s.charts.opened
    near = _near_a_hazard(first.world, 4.5, 7.0)
    assert s.endpoint_problem(near) is None  # clear for the WAM-V's 3.23 m
    s.set_form(robot_radius=8.0)  # as the Plan tab's field sends it
    world = s.charts.opened.world
    assert s.charts.opened is not first and world.radius == 8.0 == world.vessel.radius
    assert s.form.robot_radius == 8.0 and s.ui.plan.radius.value == 8.0
    assert "8 m" in s.ui.chart.radius.content
    # the start and goal checks and the vector check read the same radius
    assert "robot radius 8 m" in s.endpoint_problem(near)
    assert world.verifier.radius == 8.0 and s.charts.ref().vessel.radius == 8.0
    np.testing.assert_array_equal(s.grid, world.maze.blocked)
    s.set_form(robot_radius=first.world.radius)
    assert s.charts.opened is first  # the window opened before, reused


def _near_a_hazard(world, lo: float, hi: float) -> tuple[float, float]:
    """A point of the harbour channel ``lo`` to ``hi`` m from the nearest hazard."""
    a, b = world.to_local(np.array([CHANNEL_AT, LAND_AT]))
    for t in np.linspace(0.0, 1.0, 2000):
        p = a + t * (b - a)
        _, dist, _ = world.verifier.nearest_class(p)
        if lo < dist < hi and world.why_not_navigable(p) is None:
            return float(p[0]), float(p[1])
    raise AssertionError("no such point")


def test_download_the_nav2_world_of_a_chart(chart_session, tmp_path) -> None:
    import zipfile

    from app.scene.download import download_path
    from planner.world.charts import read_nav2

    s = chart_session
    assert "nav2" in s.ui.plan.export_format.options
    plan_and_wait(s)
    sent = []
    s.client.send_file_download = lambda name, content, **kw: sent.append((name, content))
    assert download_path(s, "nav2")
    name, content = sent[-1]
    assert name == f"{CELL}.zip" and f"downloaded {CELL}.zip" in s.ui.status.content
    (tmp_path / name).write_bytes(content)
    with zipfile.ZipFile(tmp_path / name) as archive:
        assert sorted(archive.namelist()) == [f"{CELL}.pgm", f"{CELL}.yaml"]
        archive.extractall(tmp_path / "world")
    back = read_nav2(tmp_path / "world" / f"{CELL}.yaml")
    np.testing.assert_array_equal(back.blocked, s.grid)  # the raster planned on
    assert back.resolution == s.resolution


def test_clear_all_leaves_a_charts_raster(chart_session) -> None:
    s = chart_session
    walls = s.walls
    assert s.clear_all() == 0 and s.walls == walls  # the raster stays the chart's
    np.testing.assert_array_equal(s.grid, s.charts.opened.world.maze.blocked)
