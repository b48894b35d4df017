"""A second reader of the nav2 maps the exports write, independent of planner.world.charts:
the YAML with PyYAML, the image with Pillow, and nav2's trinary rules restated here.

nav2 (nav2_map_server map_io.cpp), for a grey image: ``image`` is relative to the YAML's
folder; ``origin`` [x, y, yaw] is the lower-left pixel's corner; the top row is the highest y.
A pixel ``v`` has occupancy p = (255 - v) / 255 (v / 255 with ``negate``); in mode
``trinary`` p > occupied_thresh is occupied (100), p < free_thresh free (0), else unknown (-1).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import yaml
from PIL import Image


def read_trinary(yaml_path: Path) -> tuple[np.ndarray, dict]:
    """``(values, doc)``: the OccupancyGrid values (image order) and the YAML."""
    doc = yaml.safe_load(yaml_path.read_text())
    assert doc.get("mode", "trinary") == "trinary"
    pixels = np.asarray(Image.open(yaml_path.parent / doc["image"]).convert("L"), dtype=float)
    p = pixels / 255.0 if doc["negate"] else (255.0 - pixels) / 255.0
    values = np.full(pixels.shape, -1, dtype=int)
    values[p > doc["occupied_thresh"]] = 100
    values[p < doc["free_thresh"]] = 0
    return values, doc


def cell_values(values: np.ndarray, doc: dict, points: np.ndarray) -> np.ndarray:
    """The values under map-frame ``points (N, 2)`` metres (origin's yaw 0)."""
    x0, y0, yaw = doc["origin"]
    assert yaw == 0
    res = doc["resolution"]
    cols = np.floor((points[:, 0] - x0) / res).astype(int)
    rows = values.shape[0] - 1 - np.floor((points[:, 1] - y0) / res).astype(int)
    return values[rows, cols]
