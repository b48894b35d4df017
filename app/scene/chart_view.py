"""A chart in the scene (not for navigation): its picture on the ground plane (one image in
the world's metric frame), its hazard points as one point cloud, its coverage edge as line
segments and the "NOT FOR NAVIGATION" label over its north edge, each under its legend
layer's group (``app.scene.layers``), within the caps of ``app.scene.budget``."""

from __future__ import annotations

import numpy as np
import viser

from planner.world.charts import NOT_FOR_NAVIGATION
from planner.world.charts.picture import ChartPicture

from . import budget, style


def thinned(items: np.ndarray, cap: int) -> np.ndarray:
    """Every k-th of ``items`` so at most ``cap`` are left (all when they fit)."""
    if len(items) <= cap:
        return items
    return items[:: int(np.ceil(len(items) / cap))]


class ChartView:
    """Draws one chart picture at a time; :meth:`hide` takes it away."""

    def __init__(self, scene: viser.SceneApi) -> None:
        self.scene = scene
        self.image: viser.ImageHandle | None = None
        self.points: viser.PointCloudHandle | None = None
        self.edge: viser.LineSegmentsHandle | None = None
        self.notice: viser.LabelHandle | None = None
        self.clicked: viser.LabelHandle | None = None

    @property
    def shown(self) -> bool:
        return self.image is not None

    def show(self, picture: ChartPicture, name: str) -> tuple[str, ...]:
        """Draw ``picture`` (of the chart ``name``) in place of the one shown; returns the
        legend layers it drew."""
        self.hide()
        w, h = picture.extent
        self.image = self.scene.add_image(
            "/chart/map/picture", picture.image, w, h, format="png", cast_shadow=False,
            receive_shadow=False, position=(w / 2, h / 2, style.Z_CHART))
        self.notice = self.scene.add_label(
            "/chart/map/notice", f"{NOT_FOR_NAVIGATION} · {name}",
            position=(w / 2, h, style.Z_MARKER), anchor="bottom-center")
        layers = ["chart"]
        keep = thinned(np.arange(len(picture.points)), budget.CHART_MAX_POINTS)
        if len(keep):
            xyz = np.zeros((len(keep), 3), dtype=np.float32)
            xyz[:, :2] = picture.points[keep]
            xyz[:, 2] = style.Z_CHART_POINTS
            self.points = self.scene.add_point_cloud(
                "/chart/hazards/points", xyz, picture.point_colours[keep],
                point_size=max(w, h) / 160, point_shape="circle", precision="float32")
            layers.append("chart_hazards")
        edge = thinned(picture.edge, budget.CHART_MAX_EDGE_SEGMENTS)
        if len(edge):
            seg = np.zeros((len(edge), 2, 3), dtype=np.float32)
            seg[:, :, :2] = edge
            seg[:, :, 2] = style.Z_CHART_EDGE
            self.edge = self.scene.add_line_segments(
                "/chart/edge/segments", seg, style.CHART_EDGE, thickness=2.5,
                thickness_units="screen")
            layers.append("chart_edge")
        return tuple(layers)

    def show_click(self, xy: tuple[float, float], text: str) -> None:
        """A label at the point last clicked: its latitude and longitude."""
        if self.image is None:
            return
        position = (float(xy[0]), float(xy[1]), style.Z_MARKER)
        if self.clicked is None:
            self.clicked = self.scene.add_label("/chart/map/clicked", text, position=position,
                                                anchor="bottom-left")
        else:
            self.clicked.text, self.clicked.position = text, position

    def hide(self) -> None:
        for handle in (self.image, self.points, self.edge, self.notice, self.clicked):
            if handle is not None:
                handle.remove()
        self.image = self.points = self.edge = self.notice = self.clicked = None
