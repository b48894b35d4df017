"""Occupancy-grid mazes: the world frame and the file formats (maze JSON, Moving AI .map, PNG).

World frame: origin at the south-west corner of the grid, x east, y north, metres. The cell
at text row ``r``, column ``c`` covers x in [c*res, (c+1)*res] and y in [(H-1-r)*res,
(H-r)*res]: text row 0 is the northmost, as printed.
"""

from __future__ import annotations

import contextlib
import json
import math
import numbers
import os
import stat
import struct
import sys
import tempfile
import warnings
import zlib
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import ClassVar

import numpy as np

from planner.core.brief import brief, one_line
from planner.core.params import MAX_RADIUS
from planner.world.georef import GeoError, GeoOrigin

FREE_CHARS = frozenset(".GS")
BLOCKED_CHARS = frozenset("@#OTW")
MAX_CELLS = 4_000_000
MIN_RESOLUTION = 1e-3  # m per cell; far smaller cells only over- or underflow the geometry
MAX_RESOLUTION = 1000.0  # m per cell
MAX_COORD = 1e7  # m, a start or goal coordinate
MAX_NAME_LENGTH = 200  # characters of a maze file's "name"


class MazeError(ValueError):
    """A maze file or grid is malformed; the message names the problem."""


@dataclass(frozen=True, eq=False)
class Maze:
    """An occupancy grid with a cell size, plus optional default problem.

    ``blocked`` is a read-only ``(H, W)`` bool array in text order (row 0 is north).
    """

    blocked: np.ndarray
    resolution: float = 1.0
    name: str = "maze"
    start: tuple[float, float] | None = None
    goal: tuple[float, float] | None = None
    robot_radius: float | None = None
    meta: dict = field(default_factory=dict)
    origin: GeoOrigin | None = None  # where (0, 0) is on the Earth (planner.world.georef)
    # the largest grid (cells) of this kind of maze (a chart's corridor window is larger)
    max_cells: ClassVar[int] = MAX_CELLS

    def __post_init__(self) -> None:
        if not isinstance(self.name, str):
            raise MazeError(f"name must be a string, got {brief(self.name)}")
        try:
            grid = np.asarray(self.blocked)
        except (TypeError, ValueError):  # a ragged nested list
            raise MazeError("maze grid must be a 2-D array of cells") from None
        if grid.ndim != 2 or grid.size == 0 or 0 in grid.shape:
            raise MazeError("maze grid is empty")
        if grid.size > self.max_cells:
            raise MazeError(f"maze has {grid.size} cells, over the limit of {self.max_cells}")
        res = _real(self.resolution, "resolution")
        if not math.isfinite(res) or res <= 0:
            raise MazeError(f"resolution must be a positive number, got {brief(self.resolution)}")
        if res < MIN_RESOLUTION:
            raise MazeError(f"resolution must be at least {MIN_RESOLUTION:g} m per cell, "
                            f"got {brief(self.resolution)}")
        if res > MAX_RESOLUTION:
            raise MazeError(f"resolution must be at most {MAX_RESOLUTION:g} m per cell, "
                            f"got {brief(self.resolution)}")
        try:
            grid = np.array(grid, dtype=bool)
        except (TypeError, ValueError):
            raise MazeError("maze grid must be a 2-D array of cells") from None
        grid.setflags(write=False)
        object.__setattr__(self, "blocked", grid)
        object.__setattr__(self, "resolution", res)
        for name in ("start", "goal"):
            value = getattr(self, name)
            if value is not None:
                object.__setattr__(self, name, _point(value, name))
        if self.robot_radius is not None:
            radius = _real(self.robot_radius, "robot_radius")
            if not math.isfinite(radius) or radius < 0:
                raise MazeError(f"robot_radius must be >= 0, got {brief(self.robot_radius)}")
            if radius > MAX_RADIUS:
                raise MazeError(f"robot_radius must be at most {MAX_RADIUS:g} m, got "
                                f"{brief(self.robot_radius)}")
            object.__setattr__(self, "robot_radius", radius)
        if self.origin is not None:
            try:
                object.__setattr__(self, "origin", GeoOrigin.from_value(self.origin))
            except GeoError as exc:
                raise MazeError(str(exc)) from None

    # ----------------------------------------------------------------- geometry
    @property
    def shape(self) -> tuple[int, int]:
        """``(H, W)`` in cells."""
        return self.blocked.shape  # type: ignore[return-value]

    @property
    def height(self) -> int:
        return self.blocked.shape[0]

    @property
    def width(self) -> int:
        return self.blocked.shape[1]

    @property
    def extent(self) -> tuple[float, float]:
        """``(width_m, height_m)`` of the map in metres."""
        return self.width * self.resolution, self.height * self.resolution

    @property
    def occupancy(self) -> np.ndarray:
        """``(W, H)`` bool array indexed ``[ix, iy]`` with iy = 0 the southmost row."""
        return self.blocked[::-1].T

    def contains(self, points: np.ndarray) -> np.ndarray:
        """Whether world points ``(N, 2)`` lie inside the map rectangle."""
        p = np.atleast_2d(np.asarray(points, dtype=float))
        w, h = self.extent
        return (p[:, 0] >= 0) & (p[:, 0] <= w) & (p[:, 1] >= 0) & (p[:, 1] <= h)

    def cell_of(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Text ``(row, col)`` of the cells holding world points ``(N, 2)``, clipped to the map."""
        p = np.atleast_2d(np.asarray(points, dtype=float))
        col = np.clip(np.floor(p[:, 0] / self.resolution).astype(int), 0, self.width - 1)
        iy = np.clip(np.floor(p[:, 1] / self.resolution).astype(int), 0, self.height - 1)
        return self.height - 1 - iy, col

    def cell_center(self, row: np.ndarray, col: np.ndarray) -> np.ndarray:
        """World centres ``(N, 2)`` of text cells ``(row, col)``."""
        row = np.asarray(row, dtype=float)
        col = np.asarray(col, dtype=float)
        x = (col + 0.5) * self.resolution
        y = (self.height - 1 - row + 0.5) * self.resolution
        return np.stack([x, y], axis=-1)

    def with_blocked(self, blocked: np.ndarray) -> Maze:
        """A copy with another grid (same resolution and defaults)."""
        return replace(self, blocked=blocked)

    # ----------------------------------------------------------------- formats
    def to_rows(self) -> list[str]:
        """Text rows ('@' wall, '.' free), built by numpy (fast for 500 x 500 and up)."""
        codes = np.where(self.blocked, ord("@"), ord(".")).astype(np.uint8)
        return [bytes(row).decode("ascii") for row in codes]

    def to_dict(self) -> dict:
        data: dict = {"name": self.name, "resolution": self.resolution, "rows": self.to_rows()}
        if self.start is not None:
            data["start"] = list(self.start)
        if self.goal is not None:
            data["goal"] = list(self.goal)
        if self.robot_radius is not None:
            data["robot_radius"] = self.robot_radius
        if self.origin is not None:
            data["origin"] = self.origin.to_dict()
        return data

    @classmethod
    def from_rows(cls, rows: list[str], resolution: float = 1.0, **kwargs) -> Maze:
        return cls(blocked=parse_rows(rows), resolution=resolution, **kwargs)

    @classmethod
    def from_dict(cls, data: dict, *, name: str | None = None) -> Maze:
        """Build from the maze JSON object ``{"resolution", "rows", ...}``.

        Every field is checked for its type and range; anything wrong is a ``MazeError``
        whose message names the field. Keys it does not know are ignored."""
        if not isinstance(data, dict):
            raise MazeError(f"maze JSON must be an object {{\"rows\": [...], ...}}, got "
                            f"{_kind(data)}")
        if "rows" not in data:
            raise MazeError("maze JSON has no 'rows'")
        label = data.get("name") if name is None or name == "" else name
        if label is None or label == "":
            label = "maze"
        if not isinstance(label, str):
            raise MazeError(f"name must be a string, got {brief(label)}")
        if len(label) > MAX_NAME_LENGTH:
            raise MazeError(f"name must be at most {MAX_NAME_LENGTH} characters, got "
                            f"{len(label)}")
        return cls(
            blocked=parse_rows(data["rows"]),
            resolution=data.get("resolution", 1.0),
            name=label,
            start=data.get("start"),
            goal=data.get("goal"),
            robot_radius=data.get("robot_radius"),
            origin=data.get("origin"),
        )

    def save(self, path: str | os.PathLike) -> None:
        """Write the maze JSON atomically (temp file in the same folder, then rename)."""
        write_atomic(Path(path), json.dumps(self.to_dict(), indent=1) + "\n")


def _kind(value: object) -> str:
    """What a JSON value is, in words: ``a list``, ``a number``, ``null``..."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, numbers.Number):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, (list, tuple)):
        return "a list"
    return f"a {type(value).__name__}"


def _real(value: object, name: str) -> float:
    """``value`` as a float, or a ``MazeError`` unless it is a real number (not a bool, not
    a string); an integer beyond any float is the largest float of its sign (finite, so the
    callers' range checks name the range it is out of)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise MazeError(f"{name} must be a number, got {brief(value)}")
    try:
        return float(value)
    except OverflowError:  # an int of hundreds of digits
        return sys.float_info.max if value > 0 else -sys.float_info.max


def _point(value: object, name: str) -> tuple[float, float]:
    """``[x, y]`` (a list, tuple or array of two real numbers), finite and within
    ``MAX_COORD``; else a ``MazeError`` naming ``name``."""
    if isinstance(value, np.ndarray):
        value = value.tolist() if value.ndim == 1 else value
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise MazeError(f"{name} must be a pair of numbers [x, y], got {brief(value)}")
    try:
        x, y = (_real(v, name) for v in value)
    except MazeError:
        raise MazeError(f"{name} must be a pair of numbers [x, y], got {brief(value)}") from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise MazeError(f"{name} must be finite, got {brief(value)}")
    if abs(x) > MAX_COORD or abs(y) > MAX_COORD:
        raise MazeError(f"{name} must be within +-{MAX_COORD:g} m, got {brief(value)}")
    return (x, y)


def parse_rows(rows: object) -> np.ndarray:
    """Text rows to an ``(H, W)`` bool grid; rejects ragged rows and unknown characters."""
    if rows is None or (isinstance(rows, (list, tuple)) and not rows):
        raise MazeError("maze grid is empty: 'rows' must be a non-empty list of strings")
    if not isinstance(rows, (list, tuple)):
        raise MazeError(f"rows must be a list of strings, got {_kind(rows)}")
    width = None
    for i, row in enumerate(rows):
        if not isinstance(row, str):
            raise MazeError(f"row {i} is not a string (rows must be a list of strings), got "
                            f"{_kind(row)}")
        if width is None:
            width = len(row)
            if width == 0:
                raise MazeError("maze grid is empty: row 0 has no cells")
            if width * len(rows) > MAX_CELLS:
                raise MazeError(
                    f"maze has {width * len(rows)} cells, over the limit of {MAX_CELLS}"
                )
        elif len(row) != width:
            raise MazeError(f"ragged rows: row {i} has {len(row)} cells, row 0 has {width}")
    text = "".join(rows)  # type: ignore[arg-type]
    try:
        codes = np.frombuffer(text.encode("utf-32-le"), dtype=np.uint32)
    except UnicodeEncodeError:
        raise MazeError("rows contain characters that are not valid text") from None
    blocked_lut = np.array([ord(c) for c in BLOCKED_CHARS], dtype=np.uint32)
    free_lut = np.array([ord(c) for c in FREE_CHARS], dtype=np.uint32)
    is_blocked = np.isin(codes, blocked_lut)
    known = is_blocked | np.isin(codes, free_lut)
    if not known.all():
        k = int(np.argmin(known))
        bad = text[k]
        raise MazeError(
            f"unknown character {bad!r} at row {k // width}, column {k % width}"  # type: ignore[operator]
            f" (free: {''.join(sorted(FREE_CHARS))}, blocked: {''.join(sorted(BLOCKED_CHARS))})"
        )
    return is_blocked.reshape(len(rows), width)  # type: ignore[arg-type]


def parse_movingai(text: str, *, resolution: float = 1.0, name: str = "map") -> Maze:
    """Parse a Moving AI ``.map`` (``type``, ``height``, ``width``, ``map``, then the rows)."""
    lines = text.splitlines()
    header: dict[str, str] = {}
    i = 0
    while i < len(lines):
        line = lines[i].strip()
        i += 1
        if not line:
            continue
        if line.lower() == "map":
            break
        key, _, value = line.partition(" ")
        header[key.lower()] = value.strip()
    else:
        raise MazeError("Moving AI map has no 'map' line")
    try:
        height, width = int(header["height"]), int(header["width"])
    except (KeyError, ValueError):
        raise MazeError("Moving AI map header needs integer 'height' and 'width'") from None
    if height <= 0 or width <= 0:
        raise MazeError("maze grid is empty")
    rows = [ln.rstrip("\r\n") for ln in lines[i : i + height]]
    if len(rows) != height:
        raise MazeError(f"Moving AI map declares height {height} but has {len(rows)} rows")
    for r, row in enumerate(rows):
        if len(row) != width:
            raise MazeError(f"ragged rows: row {r} has {len(row)} cells, header says {width}")
    return Maze(blocked=parse_rows(rows), resolution=resolution, name=name)


PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def png_problem(data: bytes) -> str | None:
    """Why ``data`` is not one whole PNG file, or ``None``: the signature, then every chunk
    (length, type, data, CRC) complete and with its checksum right, up to ``IEND``. Pillow
    itself stops quietly at the end of the pixel data, so a file cut after it (no ``IEND``,
    no checksum) would load."""
    if not data.startswith(PNG_SIGNATURE):
        return "not a PNG file (it lacks the PNG signature)"
    pos = len(PNG_SIGNATURE)
    view = memoryview(data)  # slices without copies (the pixel chunks may be megabytes)
    while True:
        if pos + 8 > len(data):
            return "the PNG file is truncated: it ends before its IEND chunk"
        length, kind = struct.unpack_from(">I4s", data, pos)
        name = kind.decode("latin-1")
        end = pos + 12 + length
        if end > len(data):
            return f"the PNG file is truncated: it ends inside its {name!r} chunk"
        (crc,) = struct.unpack_from(">I", data, end - 4)
        if zlib.crc32(view[pos + 4 : end - 4]) != crc:
            return f"the PNG file is corrupt: its {name!r} chunk fails its checksum"
        if kind == b"IEND":
            return None
        pos = end


def parse_png(data: bytes, *, resolution: float = 1.0, name: str = "image") -> Maze:
    """A black-and-white PNG image: dark pixels (< 50 % grey) are walls, light ones are free.

    Only PNG is decoded (never any other format Pillow knows, whatever the file is called);
    the file must be whole (:func:`png_problem`) and its pixels at most ``MAX_CELLS``, checked
    from the header before any decoding."""
    import io

    from PIL import Image, UnidentifiedImageError

    problem = png_problem(data)
    if problem is not None:
        raise MazeError(f"not a readable image: {problem}")
    try:
        with warnings.catch_warnings():  # DecompressionBombWarning: refused just below
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)
            image = Image.open(io.BytesIO(data), formats=["PNG"])
        # the header's size, checked before decoding: a 76 KB PNG can hold 20000 x 20000
        if image.width * image.height > MAX_CELLS:
            raise MazeError(f"maze has {image.width * image.height} cells, over the limit "
                            f"of {MAX_CELLS} (an image of {image.width} x {image.height})")
        image.load()  # truncated pixel data raises (ImageFile.LOAD_TRUNCATED_IMAGES is off)
        grey = np.asarray(image.convert("L"), dtype=np.uint8)
    except MazeError:
        raise
    except Image.DecompressionBombError as exc:  # raised by open() for the largest ones
        raise MazeError(f"image too large to be a maze: {exc}") from None
    except UnidentifiedImageError:  # its message shows the in-memory file object
        raise MazeError("not a readable image: not a PNG file Pillow can read") from None
    except (OSError, ValueError, SyntaxError, struct.error, EOFError) as exc:  # corrupt data
        raise MazeError(f"not a readable image: {one_line(str(exc))}") from None
    return Maze(blocked=grey < 128, resolution=resolution, name=name)


def to_png(maze: Maze) -> bytes:
    """Encode the grid as a black (wall) and white (free) PNG."""
    import io

    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(np.where(maze.blocked, 0, 255).astype(np.uint8)).save(buf, format="PNG")
    return buf.getvalue()


def parse_json(text: str | bytes, label: str) -> object:
    """JSON text or UTF-8 bytes; a ``MazeError`` naming ``label`` for anything unparseable
    (bad JSON, invalid UTF-8, nesting too deep for the parser)."""
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise MazeError(f"{label} is not valid JSON: {exc}") from None
    except UnicodeDecodeError as exc:
        raise MazeError(f"{label} is not valid UTF-8 text (at byte {exc.start})") from None
    except RecursionError:
        raise MazeError(f"{label} is not a maze file: its JSON nests too deeply") from None
    except ValueError:  # an integer of more digits than Python converts (int_max_str_digits)
        raise MazeError(f"{label} is not a maze file: it holds a number with too many "
                        "digits") from None


def load_maze(path: str | os.PathLike, *, resolution: float | None = None) -> Maze:
    """Load a maze file by extension: ``.json``, ``.map`` (Moving AI) or ``.png``.

    Every problem with the file is a ``MazeError`` (one line), ``FileNotFoundError`` aside
    (a file deleted while it is read), so callers need catch nothing else."""
    path = Path(path)
    suffix = path.suffix.lower()
    if not path.is_file():
        raise MazeError(f"no such maze file: {path}")
    if suffix not in (".json", ".map", ".png"):
        raise MazeError(f"unknown maze file type {suffix!r} of {path}: use .json, .map or .png")
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise
    except OSError as exc:
        raise MazeError(f"cannot read {path}: {exc.strerror or exc}") from None
    if suffix == ".json":
        data = parse_json(raw, path.name)
        maze = Maze.from_dict(data, name=data.get("name") if isinstance(data, dict) else None)
        if resolution is not None:
            maze = replace(maze, resolution=resolution)
        return maze
    res = 1.0 if resolution is None else resolution
    if suffix == ".map":
        return parse_movingai(raw.decode("utf-8", errors="replace"), resolution=res,
                              name=path.stem)
    return parse_png(raw, resolution=res, name=path.stem)


def write_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` so a crash leaves either the old file or the new one.

    The file keeps the mode of the one it replaces, else gets ``0o644`` like any saved file
    (the temporary file's own ``0o600`` would hide it from other users)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        mode = stat.S_IMODE(os.stat(path).st_mode)
    except FileNotFoundError:
        mode = 0o644
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            handle.write(text)
            handle.flush()
            os.fsync(handle.fileno())
        os.chmod(tmp, mode)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


BUNDLED_DIR = Path(__file__).resolve().parents[2] / "mazes"


def bundled_maze_path(name: str) -> Path:
    """Path of a maze shipped in ``mazes/``."""
    return BUNDLED_DIR / f"{name}.json"


def bundled_maze_names() -> list[str]:
    return sorted(p.stem for p in BUNDLED_DIR.glob("*.json"))


def load_maze_arg(value: str, option: str = "--maze") -> Maze:
    """A maze file (.json, Moving AI .map, .png; used as given), or the name of a bundled
    maze (``paper-1``): what a command line's ``option`` names.

    A value that is neither is a ``MazeError`` saying what was tried; a path never gets
    ``.json`` appended (``--maze /etc/x`` read ``/etc/x.json``)."""
    path = Path(value)
    if path.is_file() or value in bundled_maze_names():
        try:
            return load_maze(path if path.is_file() else bundled_maze_path(value))
        except MazeError as exc:  # the file's problem, after the option that named it
            raise MazeError(f"{option} {value}: {exc}") from None
        except FileNotFoundError:  # deleted while it was read
            raise MazeError(f"{option} {value}: no such file") from None
    if path.exists():
        raise MazeError(f"{option} {value}: not a regular file")
    names = ", ".join(bundled_maze_names())
    raise MazeError(f"{option} {value}: no such file, and no bundled maze of that name "
                    f"(bundled: {names})")
