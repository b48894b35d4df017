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
