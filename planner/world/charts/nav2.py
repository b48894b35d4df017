"""ROS nav2 ``map_server`` maps (a YAML file plus a PGM or PNG image), read and written with
nav2's semantics (``nav2_map_server/src/map_io.cpp``):

- ``image`` is relative to the YAML's folder (here it must stay inside that folder);
  ``resolution`` is metres per pixel; ``origin`` ``[x, y, yaw]`` is the pose of the lower-left
  pixel's corner in the map frame; the image's top row is the map's highest y.
- A pixel's shade is the mean of its colour channels over their full scale (in ``trinary``
  mode with the image's alpha averaged in); its occupancy is ``p = 1 - shade``
  (``(255 - v) / 255`` for 8 bits), or ``shade`` with ``negate``.
- ``trinary`` (the default): above ``occupied_thresh`` occupied (100), below ``free_thresh``
  free (0), in between unknown (-1). ``scale``: a pixel not fully opaque is unknown, then the
  same thresholds, and in between ``rint((p - free) / (occupied - free) * 100)``. ``raw``: the
  value ``round(shade * 255)`` itself where it is 0..100, else unknown.

The planner's grid blocks every cell whose nav2 value is not 0 (occupied, unknown and any
value in between): unknown is not traversable.

The writer writes ``trinary`` maps as nav2's map_saver does: occupied 0, free 254, unknown
205, thresholds 0.65 / 0.25. One exception keeps unknown not traversable: with a free
threshold of 0.25, nav2 reads the unknown value 205 back as free (``p = 50 / 255 = 0.196 <
0.25``), so a map with unknown cells gets 0.196 (ROS 1 map_server's default), which keeps it
unknown, and a free threshold given that would read 205 as free is refused for it. A map of
occupied and free cells only (every maze and chart world) is written with 0.65 / 0.25.
"""

from __future__ import annotations

import contextlib
import io
import math
import os
import tempfile
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from planner.core.brief import brief, one_line
from planner.world.charts.errors import ChartError
from planner.world.maze import MAX_CELLS, Maze, write_atomic

MODES = ("trinary", "scale", "raw")
OCCUPIED, FREE, UNKNOWN = 100, 0, -1  # nav_msgs/OccupancyGrid values
WRITE_OCCUPIED, WRITE_FREE, WRITE_UNKNOWN = 0, 254, 205  # map_saver's trinary pixels
WRITE_OCCUPIED_THRESH = 0.65
WRITE_FREE_THRESH = 0.25  # map_saver's
UNKNOWN_FREE_THRESH = 0.196  # below p(205) = 50 / 255: 205 stays unknown (module doc)
IMAGE_SUFFIXES = (".pgm", ".png")


@dataclass(frozen=True, eq=False)
class Nav2Map:
    """A read map: ``values`` the ``(H, W)`` int8 OccupancyGrid values in image order (row 0
    is the top, the map's highest y), and the YAML's fields."""

    values: np.ndarray
    resolution: float
    origin: tuple[float, float, float]  # x, y (m), yaw (rad) of the lower-left corner
    mode: str
    negate: bool
    occupied_thresh: float
    free_thresh: float
    image: Path
    yaml: Path

    @property
    def blocked(self) -> np.ndarray:
        """Cells the planner may not enter: every value but free (0)."""
        return self.values != FREE

    @property
    def unknown(self) -> np.ndarray:
        return self.values == UNKNOWN

    def to_maze(self, name: str | None = None, **kwargs) -> Maze:
        """The map as a :class:`Maze` (its ``(0, 0)`` the lower-left corner; the nav2 origin
        pose and the source in ``meta['nav2']``)."""
        return Maze(blocked=self.blocked, resolution=self.resolution,
                    name=name or self.yaml.stem, meta={"nav2": self.meta}, **kwargs)

    @property
    def meta(self) -> dict:
        return {"yaml": self.yaml.name, "image": self.image.name, "mode": self.mode,
                "negate": self.negate, "occupied_thresh": self.occupied_thresh,
                "free_thresh": self.free_thresh, "origin": list(self.origin),
                "resolution": self.resolution}

    def to_map_frame(self, points: np.ndarray) -> np.ndarray:
        """Grid-local ``(N, 2)`` metres (from the lower-left corner) to the map frame."""
        return to_map_frame(points, self.origin)

    def from_map_frame(self, points: np.ndarray) -> np.ndarray:
        return from_map_frame(points, self.origin)


def to_map_frame(points: np.ndarray, origin: tuple[float, float, float]) -> np.ndarray:
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    x0, y0, yaw = origin
    c, s = math.cos(yaw), math.sin(yaw)
    return np.stack([x0 + c * p[:, 0] - s * p[:, 1], y0 + s * p[:, 0] + c * p[:, 1]], axis=1)


def from_map_frame(points: np.ndarray, origin: tuple[float, float, float]) -> np.ndarray:
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    x0, y0, yaw = origin
    c, s = math.cos(yaw), math.sin(yaw)
    dx, dy = p[:, 0] - x0, p[:, 1] - y0
    return np.stack([c * dx + s * dy, -s * dx + c * dy], axis=1)


def _number(doc: dict, key: str, label: str) -> float:
    if key not in doc:
        raise ChartError(f"{label} has no '{key}'")
    value = doc[key]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ChartError(f"{label}: '{key}' must be a finite number, got {brief(value)}")
    return float(value)


def _image_path(doc: dict, yaml_path: Path) -> Path:
    label = yaml_path.name
    if "image" not in doc:
        raise ChartError(f"{label} has no 'image'")
    image = doc["image"]
    if not isinstance(image, str) or not image.strip():
        raise ChartError(f"{label}: 'image' must be a file name, got {brief(image)}")
    folder = yaml_path.parent.resolve()
    target = (folder / image).resolve()
    if not target.is_relative_to(folder):
        raise ChartError(f"{label}: image {image!r} points outside the map's folder")
    if not target.is_file():
        raise ChartError(f"{label}: image {image!r} does not exist beside it")
    if target.suffix.lower() not in IMAGE_SUFFIXES:
        raise ChartError(f"{label}: image {image!r} must be a .pgm or .png file")
    return target


def _shade(image, mode: str) -> tuple[np.ndarray, np.ndarray | None]:
    """The pixel shade in [0, 1] as nav2 computes it, and the alpha (0..1) if any."""
    kind = image.mode
    alpha = None
    if kind in ("1", "L", "P", "RGB", "RGBA", "LA", "PA", "La", "RGBa"):
        if kind in ("1", "L"):
            grey = np.asarray(image.convert("L"), dtype=float) / 255.0
            channels = [grey] * 3
        else:
            rgba = np.asarray(image.convert("RGBA"), dtype=float) / 255.0
            channels = [rgba[..., 0], rgba[..., 1], rgba[..., 2]]
            if "A" in kind or "a" in kind or (kind == "P" and "transparency" in image.info):
                alpha = rgba[..., 3]
    elif kind.startswith("I;16") or kind == "I":
        grey = np.asarray(image, dtype=float) / 65535.0
        channels = [grey] * 3
    else:
        raise ChartError(f"image mode {kind!r} is not a grey or colour image nav2 reads")
    if mode == "trinary" and alpha is not None:
        channels = channels + [alpha]
    return sum(channels) / len(channels), alpha


def occupancy_values(shade: np.ndarray, alpha: np.ndarray | None, *, mode: str, negate: bool,
                     occupied_thresh: float, free_thresh: float) -> np.ndarray:
    """nav2's OccupancyGrid values (int8) for pixel shades, per ``mode``."""
    occ = shade if negate else 1.0 - shade
    out = np.full(shade.shape, UNKNOWN, dtype=np.int8)
    if mode == "raw":
        percent = np.round(shade * 255.0)
        ok = (percent >= 0) & (percent <= 100)
        out[ok] = percent[ok].astype(np.int8)
        return out
    occupied = occupied_thresh < occ
    free = occ < free_thresh
    out[occupied] = OCCUPIED
    out[free & ~occupied] = FREE
    if mode == "scale":
        between = ~occupied & ~free
        scaled = np.rint((occ - free_thresh) / (occupied_thresh - free_thresh) * 100.0)
        out[between] = scaled[between].astype(np.int8)
        if alpha is not None:
            out[alpha < 1.0] = UNKNOWN
    return out


def read_nav2(path: str | os.PathLike) -> Nav2Map:
    """Read a nav2 map YAML and its image; one ``ChartError`` for anything wrong with either."""
    import yaml
    from PIL import Image, UnidentifiedImageError

    path = Path(path)
    label = path.name
    if not path.is_file():
        raise ChartError(f"no such nav2 map file: {path}")
    try:
        doc = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (yaml.YAMLError, UnicodeDecodeError) as exc:
        raise ChartError(f"{label} is not valid YAML: {one_line(str(exc), 100)}") from None
    if not isinstance(doc, dict):
        raise ChartError(f"{label} is not a nav2 map: its YAML is not a mapping")
    image_path = _image_path(doc, path)
    resolution = _number(doc, "resolution", label)
    if not resolution > 0:
        raise ChartError(f"{label}: 'resolution' must be > 0 metres per pixel, got "
                         f"{resolution:g}")
    origin = doc.get("origin")
    if "origin" not in doc:
        raise ChartError(f"{label} has no 'origin'")
    if not isinstance(origin, (list, tuple)) or len(origin) != 3 or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
            for v in origin):
        raise ChartError(f"{label}: 'origin' must be [x, y, yaw], three finite numbers, got "
                         f"{brief(origin)}")
    if "negate" not in doc:
        raise ChartError(f"{label} has no 'negate'")
    negate = doc["negate"]
    if isinstance(negate, bool):
        negate = int(negate)
    if negate not in (0, 1) or isinstance(negate, float):
        raise ChartError(f"{label}: 'negate' must be 0 or 1, got {brief(doc['negate'])}")
    occupied_thresh = _number(doc, "occupied_thresh", label)
    free_thresh = _number(doc, "free_thresh", label)
    if not 0.0 <= free_thresh < occupied_thresh <= 1.0:
        raise ChartError(f"{label}: thresholds must satisfy 0 <= free_thresh < "
                         f"occupied_thresh <= 1, got {free_thresh:g} and {occupied_thresh:g}")
    mode = doc.get("mode", "trinary")
    if mode not in MODES:
        raise ChartError(f"{label}: unknown mode {brief(mode)}; one of {', '.join(MODES)}")
    try:
        data = image_path.read_bytes()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)
            image = Image.open(io.BytesIO(data), formats=["PPM", "PNG"])
        if image.width * image.height > MAX_CELLS:
            raise ChartError(f"{label}: the image has {image.width * image.height} pixels, "
                             f"over the limit of {MAX_CELLS}")
        image.load()
        shade, alpha = _shade(image, mode)
    except ChartError:
        raise
    except Image.DecompressionBombError:
        raise ChartError(f"{label}: the image is too large to be a map") from None
    except UnidentifiedImageError:
        raise ChartError(f"{label}: {image_path.name} is not a PGM or PNG image") from None
    except (OSError, ValueError, SyntaxError, EOFError) as exc:
        raise ChartError(f"{label}: {image_path.name} cannot be read: "
                         f"{one_line(str(exc), 100)}") from None
    values = occupancy_values(shade, alpha, mode=mode, negate=bool(negate),
                              occupied_thresh=occupied_thresh, free_thresh=free_thresh)
    values.setflags(write=False)
    return Nav2Map(values, resolution, (float(origin[0]), float(origin[1]), float(origin[2])),
                   mode, bool(negate), occupied_thresh, free_thresh, image_path, path)


def write_nav2(path: str | os.PathLike, blocked: np.ndarray | Maze, *,
               resolution: float | None = None,
               origin: tuple[float, float, float] = (0.0, 0.0, 0.0),
               unknown: np.ndarray | None = None, image_format: str = "pgm",
               free_thresh: float | None = None,
               occupied_thresh: float = WRITE_OCCUPIED_THRESH,
               comment: str | None = None) -> Path:
    """Write a trinary nav2 map: ``path`` the YAML, the image beside it (same stem,
    ``.pgm`` or ``.png``). ``blocked`` a text-order bool grid (row 0 the highest y) or a
    :class:`Maze` (its resolution then the default); ``unknown`` cells are written unknown.
    ``free_thresh`` defaults to 0.25, or 0.196 when there are unknown cells (module doc);
    ``comment``: a line put at the YAML's top as a comment (e.g. "not for navigation").
    Returns the image's path. Both files are written atomically, the image first."""
    from PIL import Image

    path = Path(path)
    if isinstance(blocked, Maze):
        resolution = blocked.resolution if resolution is None else resolution
        blocked = blocked.blocked
    grid = np.asarray(blocked, dtype=bool)
    if grid.ndim != 2 or not grid.size:
        raise ValueError("blocked must be a non-empty 2-D grid")
    if resolution is None or not (isinstance(resolution, (int, float))
                                  and math.isfinite(resolution) and resolution > 0):
        raise ValueError(f"resolution must be a positive number of metres, got {resolution!r}")
    if image_format not in ("pgm", "png"):
        raise ValueError(f"image_format must be 'pgm' or 'png', got {image_format!r}")
    unknown = np.asarray(np.zeros(grid.shape) if unknown is None else unknown, dtype=bool)
    if unknown.shape != grid.shape:
        raise ValueError("unknown must have the shape of blocked")
    if free_thresh is None:
        free_thresh = UNKNOWN_FREE_THRESH if unknown.any() else WRITE_FREE_THRESH
    if not 0.0 <= free_thresh < occupied_thresh <= 1.0:
        raise ValueError("thresholds must satisfy 0 <= free_thresh < occupied_thresh <= 1")
    pixels = np.where(grid, WRITE_OCCUPIED, WRITE_FREE).astype(np.uint8)
    if unknown.any():
        if not free_thresh <= (1.0 - WRITE_UNKNOWN / 255.0):
            raise ValueError(f"free_thresh {free_thresh:g} would read the unknown value "
                             f"{WRITE_UNKNOWN} back as free")
        pixels[unknown] = WRITE_UNKNOWN
    image_path = path.with_suffix(f".{image_format}")
    buf = io.BytesIO()
    Image.fromarray(pixels, mode="L").save(buf, format="PPM" if image_format == "pgm"
                                           else "PNG")
    _write_bytes_atomic(image_path, buf.getvalue())
    x, y, yaw = (float(v) for v in origin)
    header = "" if comment is None else f"# {one_line(comment, 200)}\n"
    text = (f"{header}image: {image_path.name}\n"
            "mode: trinary\n"
            f"resolution: {float(resolution)!r}\n"
            f"origin: [{x!r}, {y!r}, {yaw!r}]\n"
            "negate: 0\n"
            f"occupied_thresh: {occupied_thresh!r}\n"
            f"free_thresh: {free_thresh!r}\n")
    write_atomic(path, text)
    return image_path


def _write_bytes_atomic(path: Path, data: bytes) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise
