"""The world's window and its local metric frame.

A window is a bbox ``(lon_min, lat_min, lon_max, lat_max)`` (the GIS order, WGS84 degrees)
cut at a resolution in metres. Its local frame is the one :mod:`planner.world.georef` uses
for every maze: pyproj's azimuthal equidistant projection centred on the origin, here the
bbox's south-west corner, x east and y north in metres (heading 0). The grid is the bbox's
projected bounding rectangle from ``(0, 0)``, in whole cells: it holds the whole bbox (and a
sliver beyond its east and north edges, where the meridians converge and the cells round up).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely

from planner.world.charts.errors import ChartError
from planner.world.georef import GeoOrigin, to_lat_lon, to_local
from planner.world.maze import MAX_RESOLUTION, MIN_RESOLUTION

DEFAULT_RESOLUTION = 5.0  # m per cell


def check_bbox(bbox: object) -> tuple[float, float, float, float]:
    """``(lon_min, lat_min, lon_max, lat_max)`` as floats, or a ``ChartError`` saying what is
    wrong with it."""
    try:
        values = [float(v) for v in bbox]  # type: ignore[union-attr]
    except (TypeError, ValueError):
        raise ChartError(f"bbox must be four numbers LON_MIN LAT_MIN LON_MAX LAT_MAX, got "
                         f"{bbox!r}") from None
    if len(values) != 4 or not all(map(math.isfinite, values)):
        raise ChartError(f"bbox must be four finite numbers LON_MIN LAT_MIN LON_MAX LAT_MAX, "
                         f"got {bbox!r}")
    lon0, lat0, lon1, lat1 = values
    if not (-180 <= lon0 < lon1 <= 180):
        raise ChartError(f"bbox longitudes must satisfy -180 <= LON_MIN < LON_MAX <= 180, got "
                         f"{lon0:g} and {lon1:g}")
    if not (-90 < lat0 < lat1 < 90):
        raise ChartError(f"bbox latitudes must satisfy -90 < LAT_MIN < LAT_MAX < 90, got "
                         f"{lat0:g} and {lat1:g}")
    return lon0, lat0, lon1, lat1


def _densified_ring(x0: float, y0: float, x1: float, y1: float, n: int = 32) -> np.ndarray:
    t = np.linspace(0.0, 1.0, n, endpoint=False)
    xs = np.concatenate([x0 + (x1 - x0) * t, np.full(n, x1), x1 - (x1 - x0) * t, np.full(n, x0)])
    ys = np.concatenate([np.full(n, y0), y0 + (y1 - y0) * t, np.full(n, y1), y1 - (y1 - y0) * t])
    return np.stack([xs, ys], axis=1)


@dataclass(frozen=True)
class Window:
    """A bbox cut at ``resolution``: ``width`` x ``height`` cells from the origin."""

    bbox: tuple[float, float, float, float]
    resolution: float
    origin: GeoOrigin
    width: int
    height: int

    @classmethod
    def of(cls, bbox: object, resolution: float = DEFAULT_RESOLUTION) -> Window:
        lon0, lat0, lon1, lat1 = check_bbox(bbox)
        if isinstance(resolution, bool) or not isinstance(resolution, (int, float)) \
                or not math.isfinite(resolution) \
                or not MIN_RESOLUTION <= resolution <= MAX_RESOLUTION:
            raise ChartError(f"resolution must be a number of metres per cell in "
                             f"[{MIN_RESOLUTION:g}, {MAX_RESOLUTION:g}], got {resolution!r}")
        res = float(resolution)
        origin = GeoOrigin(lat0, lon0)
        ring = _densified_ring(lon0, lat0, lon1, lat1)
        xy = to_local(origin, ring[:, ::-1])
        w_m, h_m = float(xy[:, 0].max()), float(xy[:, 1].max())
        width = max(1, math.ceil(w_m / res - 1e-9))
        height = max(1, math.ceil(h_m / res - 1e-9))
        return cls((lon0, lat0, lon1, lat1), res, origin, width, height)

    @property
    def cells(self) -> int:
        return self.width * self.height

    def sub(self, x0: float, y0: float, x1: float, y1: float) -> Window:
        """The window (a frame of its own) whose bbox holds the local rectangle ``x0, y0,
        x1, y1`` (m) of this one, at the same resolution."""
        return Window.of(self.rect_bounds(x0, y0, x1, y1), self.resolution)

    @property
    def extent(self) -> tuple[float, float]:
        """``(width_m, height_m)`` of the grid."""
        return self.width * self.resolution, self.height * self.resolution

    def clip_rect(self, margin: float) -> shapely.Polygon:
        """The grid's rectangle grown by ``margin`` metres (local frame)."""
        w, h = self.extent
        return shapely.box(-margin, -margin, w + margin, h + margin)

    def geo_bounds(self, margin: float) -> tuple[float, float, float, float]:
        """WGS84 ``(lon_min, lat_min, lon_max, lat_max)`` holding :meth:`clip_rect`."""
        w, h = self.extent
        return self.rect_bounds(-margin, -margin, w + margin, h + margin)

    def rect_bounds(self, x0: float, y0: float, x1: float, y1: float
                    ) -> tuple[float, float, float, float]:
        """WGS84 ``(lon_min, lat_min, lon_max, lat_max)`` holding the local rectangle."""
        ll = to_lat_lon(self.origin, _densified_ring(x0, y0, x1, y1))
        return (float(ll[:, 1].min()), float(ll[:, 0].min()), float(ll[:, 1].max()),
                float(ll[:, 0].max()))

    def project(self, geoms: np.ndarray) -> np.ndarray:
        """WGS84 (lon, lat) geometries to the local frame (metres)."""
        origin = self.origin

        def forward(coords: np.ndarray) -> np.ndarray:
            return to_local(origin, coords[:, ::-1])

        return shapely.transform(np.asarray(geoms, dtype=object), forward)

    def unproject(self, geoms: np.ndarray) -> np.ndarray:
        """Local geometries back to WGS84 (lon, lat)."""
        origin = self.origin

        def inverse(coords: np.ndarray) -> np.ndarray:
            return to_lat_lon(origin, coords)[:, ::-1]

        return shapely.transform(np.asarray(geoms, dtype=object), inverse)

    def to_local(self, lat_lon: np.ndarray) -> np.ndarray:
        """``(N, 2)`` ``[lat, lon]`` to local ``(N, 2)`` metres."""
        return to_local(self.origin, lat_lon)

    def to_lat_lon(self, points: np.ndarray) -> np.ndarray:
        """Local ``(N, 2)`` metres to ``(N, 2)`` ``[lat, lon]``."""
        return to_lat_lon(self.origin, points)
