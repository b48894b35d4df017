"""planner.world.charts.picture: the bundled cell drawn as a chart, checked at known points of
St Michaels harbour (land, deep water, shallow water) and by its legend."""

from __future__ import annotations

import numpy as np
import pytest
from charts_helpers import CELL, POPLAR_BBOX

from planner.charts_mission import chart_vessel
from planner.world.charts.frame import Window
from planner.world.charts.picture import (
    DEEP,
    DRYING,
    LAND,
    OUTSIDE,
    SHALLOW,
    UNSAFE,
    chart_picture,
    depth_bands,
    depth_colour,
    hatch_colour,
)
from planner.world.charts.s57 import read_s57

HARBOUR = (-76.24, 38.77, -76.20, 38.80)  # St Michaels
LAND_AT = (38.775, -76.235)  # lat, lon: on LNDARE
DEEP_AT = (38.795, -76.205)  # DEPARE 5.4 - 9.1 m
CHANNEL_AT = (38.79, -76.22)  # DEPARE 1.8 - 3.6 m
SHALLOW_AT = (38.77916, -76.20361)  # DEPARE 0 - 1.8 m: too shallow for the WAM-V + ukc


@pytest.fixture(scope="module")
def records():
    return read_s57(CELL).records


@pytest.fixture(scope="module")
def harbour(records):
    window = Window.of(HARBOUR, 5.0)
    return window, chart_picture(records, window, chart_vessel(), max_px=1024)


def _at(picture, window, lat_lon):
    return picture.colour_at(window.to_local(np.array([lat_lon]))[0])


def test_land_is_tan_and_deep_water_darker_than_the_channel(harbour) -> None:
    window, pic = harbour
    assert _at(pic, window, LAND_AT) == LAND
    deep, channel = _at(pic, window, DEEP_AT), _at(pic, window, CHANNEL_AT)
    assert deep == depth_colour(5.4) and channel == depth_colour(1.8)
    assert sum(deep) < sum(channel)  # darker
    assert deep[2] > deep[0] and channel[2] > channel[0]  # blue


def test_water_too_shallow_for_the_vessel_is_hatched(harbour) -> None:
    window, pic = harbour
    xy = window.to_local(np.array([SHALLOW_AT]))[0]
    col, row = int(xy[0] / pic.pixel), pic.image.shape[0] - 1 - int(xy[1] / pic.pixel)
    patch = pic.image[row - 8:row + 8, col - 8:col + 8].reshape(-1, 3)
    colours = {tuple(int(v) for v in c) for c in patch}
    shallow = depth_colour(0.0)
    assert shallow in colours  # the shallow band...
    stripe = tuple(int(v) for v in hatch_colour(np.array(shallow, np.uint8)))
    assert stripe in colours and stripe[0] > 150 > stripe[1]  # ...with red stripes over it
    # the channel (1.8 m and deeper) is not hatched for the WAM-V's 0.52 + 0.5 m
    xy = window.to_local(np.array([CHANNEL_AT]))[0]
    col, row = int(xy[0] / pic.pixel), pic.image.shape[0] - 1 - int(xy[1] / pic.pixel)
    patch = pic.image[row - 3:row + 3, col - 3:col + 3].reshape(-1, 3)
    assert {tuple(int(v) for v in c) for c in patch} == {depth_colour(1.8)}


def test_a_deeper_draft_hatches_the_channel(records) -> None:
    window = Window.of(HARBOUR, 5.0)
    pic = chart_picture(records, window, chart_vessel(draft=2.0), max_px=1024)
    xy = window.to_local(np.array([CHANNEL_AT]))[0]
    col, row = int(xy[0] / pic.pixel), pic.image.shape[0] - 1 - int(xy[1] / pic.pixel)
    patch = pic.image[row - 8:row + 8, col - 8:col + 8].reshape(-1, 3)
    stripe = hatch_colour(np.array(depth_colour(1.8), np.uint8))
    assert (patch == stripe).all(axis=1).any()
    assert any("under 2.5 m" in e.label for e in pic.legend)


def test_the_legend_lists_what_the_window_shows(harbour) -> None:
    _, pic = harbour
    labels = [e.label for e in pic.legend]
    for wanted in ("land", "drying (below 0 m)", "0 - 1.8 m", "1.8 - 3.6 m", "3.6 - 5.4 m",
                   "5.4 - 9.1 m", "shoreline construction", "wreck", "obstruction"):
        assert wanted in labels, wanted
    # the bands go from shallow (light) to deep (darker), in order
    bands = [e for e in pic.legend if e.label.endswith(" m") and e.label[0].isdigit()]
    assert [sum(e.colour) for e in bands] == sorted((sum(e.colour) for e in bands),
                                                    reverse=True)
    assert bands[0].colour == SHALLOW
    by_label = {e.label: e for e in pic.legend}
    assert by_label["land"].colour == LAND and by_label["drying (below 0 m)"].colour == DRYING
    hatch = [e for e in pic.legend if e.kind == "hatch"]
    assert len(hatch) == 1 and hatch[0].colour == UNSAFE and "1.02 m" in hatch[0].label
    # the harbour lies inside the coverage: no grey, no edge
    assert "outside the chart's coverage" not in labels and len(pic.edge) == 0


def test_hazard_points_and_display_size(harbour) -> None:
    window, pic = harbour
    assert max(pic.image.shape[:2]) == 1024 and pic.image.dtype == np.uint8
    assert pic.points.shape == (len(pic.point_classes), 2) == (len(pic.point_colours), 2)
    assert set(pic.point_classes) >= {"WRECKS", "OBSTRN"}
    w, h = window.extent
    assert ((pic.points >= 0) & (pic.points <= (w, h))).all()


def test_a_window_over_the_coverage_edge(records) -> None:
    window = Window.of((-76.45, 38.75, -76.20, 39.00), 20.0)
    pic = chart_picture(records, window, chart_vessel(), max_px=800)
    labels = [e.label for e in pic.legend]
    assert "coverage edge" in labels and "outside the chart's coverage" in labels
    assert "bridge, overhead cable" in labels and "pile" in labels
    assert (pic.image == OUTSIDE).all(axis=2).any()
    assert pic.edge.shape[1:] == (2, 2) and len(pic.edge) > 0


def test_depth_bands_and_colours() -> None:
    from shapely.geometry import box

    from planner.world.charts.records import Record

    recs = [Record("DEPARE", box(0, 0, 1, 1), {"DRVAL1": d, "DRVAL2": d + 2})
            for d in (5.0, 0.0, 2.0, -1.0)] + [Record("DRGARE", box(0, 0, 1, 1),
                                                      {"DRVAL1": 3.0})]
    bands = depth_bands(recs)
    assert [(b.lo, b.hi) for b in bands] == [(0.0, 2.0), (2.0, 5.0), (5.0, None)]
    assert bands[1].holds(recs[-1])  # a dredged 3 m falls in the 2 - 5 m band
    assert [b.label for b in bands] == ["0 - 2 m", "2 - 5 m", "over 5 m"]
    assert depth_colour(0.0) == SHALLOW and depth_colour(100.0) == DEEP


def test_poplar_window_draws_land_in_the_bay(records) -> None:
    window = Window.of(POPLAR_BBOX, 10.0)
    pic = chart_picture(records, window, chart_vessel(), max_px=600)
    land = (pic.image == LAND).all(axis=2).mean()
    assert 0.05 < land < 0.6  # Poplar Island and the shores, mostly water


def test_a_gis_layer_is_land_over_plain_water() -> None:
    from shapely.geometry import LineString, Point, box

    from planner.world.charts.picture import CONSTRUCTION, WATER, gis_picture
    from planner.world.charts.records import Record

    window = Window.of((-76.31, 38.79, -76.29, 38.81), 5.0)
    recs = [Record("island", box(-76.302, 38.798, -76.298, 38.802), {}),
            Record("island", LineString([(-76.308, 38.792), (-76.308, 38.808)]), {}),
            Record("island", Point(-76.295, 38.805), {})]
    pic = gis_picture(recs, window, max_px=400)
    centre = window.to_local(np.array([[38.80, -76.30]]))[0]
    assert pic.colour_at(centre) == LAND
    assert pic.colour_at(window.to_local(np.array([[38.795, -76.292]]))[0]) == WATER
    assert {tuple(c) for c in pic.image.reshape(-1, 3)} == {LAND, WATER, CONSTRUCTION}
    labels = [e.label for e in pic.legend]
    assert labels[0] == "water (no depths: a GIS layer has none)"
    assert "land (layer island)" in labels and "obstacle line" in labels
    assert not any(label[0].isdigit() or "coverage" in label for label in labels)
    assert len(pic.edge) == 0 and pic.points.shape == (1, 2)
    assert list(pic.point_classes) == ["island"]
