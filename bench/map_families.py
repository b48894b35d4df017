"""Open and organic map families the bundled and Moving AI sets lack, generated from a seed.

- ``islands``: open water with smooth, irregular islands (smoothed noise, thresholded);
- ``coastline``: a ragged coast along one side, with bays, piers and offshore rocks;
- ``streets``: a street grid of building blocks, some merged, some left open as squares;
- ``organic``: overlapping disks of many sizes, like boulders or mangroves.

Each returns a ``(H, W)`` bool grid in text order (row 0 north), walls True.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage


def islands(size: int, rng: np.random.Generator, cover: float = 0.22) -> np.ndarray:
    noise = ndimage.gaussian_filter(rng.standard_normal((size, size)), sigma=size / 40)
    return noise > np.quantile(noise, 1.0 - cover)


def coastline(size: int, rng: np.random.Generator) -> np.ndarray:
    coast = ndimage.gaussian_filter1d(rng.standard_normal(size), sigma=size / 30)
    coast = 0.3 * size + coast / (np.abs(coast).max() + 1e-9) * 0.12 * size
    rows = np.arange(size)[:, None]
    land = rows < coast[None, :]  # land in the north
    for _ in range(6):  # piers into the water
        c = int(rng.integers(10, size - 10))
        length = int(rng.integers(size // 20, size // 8))
        land[: int(coast[c]) + length, c : c + 3] = True
    rocks = ndimage.gaussian_filter(rng.standard_normal((size, size)), sigma=size / 100)
    land |= (rocks > np.quantile(rocks, 0.97)) & (rows > coast[None, :] + size * 0.05)
    return land


def streets(size: int, rng: np.random.Generator, block: int = 24,
            street: int = 6) -> np.ndarray:
    grid = np.zeros((size, size), bool)
    pitch = block + street
    for r0 in range(street, size, pitch):
        for c0 in range(street, size, pitch):
            if rng.random() < 0.12:
                continue  # an open square
            h = block + (street if rng.random() < 0.2 else 0)  # merged with the next block
            w = block + (street if rng.random() < 0.2 else 0)
            grid[r0 : r0 + h, c0 : c0 + w] = True
    return grid


def organic(size: int, rng: np.random.Generator, cover: float = 0.25) -> np.ndarray:
    grid = np.zeros((size, size), bool)
    yy, xx = np.mgrid[0:size, 0:size]
    while grid.mean() < cover:
        r = float(rng.uniform(2, size / 25))
        cy, cx = rng.uniform(0, size, 2)
        lo_y, hi_y = int(max(cy - r, 0)), int(min(cy + r + 1, size))
        lo_x, hi_x = int(max(cx - r, 0)), int(min(cx + r + 1, size))
        sub = (yy[lo_y:hi_y, lo_x:hi_x] - cy) ** 2 + (xx[lo_y:hi_y, lo_x:hi_x] - cx) ** 2
        grid[lo_y:hi_y, lo_x:hi_x] |= sub <= r * r
    return grid


FAMILIES = {"islands": islands, "coastline": coastline, "streets": streets,
            "organic": organic}


def far_endpoints(blocked: np.ndarray, radius: float, rng: np.random.Generator,
                  min_fraction: float = 0.6) -> tuple[tuple[float, float], tuple[float, float]]:
    """A start and goal (world metres, cells of 1 m) in the largest region free for the
    radius (with a cell to spare), at least ``min_fraction`` of the map's side apart."""
    occ = blocked[::-1]  # [iy, ix], iy = 0 south
    clear = ndimage.distance_transform_edt(~np.pad(occ, 1, constant_values=True))[1:-1, 1:-1]
    labels, count = ndimage.label(clear > radius + 1.5)
    if not count:
        raise ValueError("no free region")
    sizes = np.bincount(labels.ravel())
    sizes[0] = 0
    iy, ix = np.nonzero(labels == int(np.argmax(sizes)))
    side = min(blocked.shape)
    for _ in range(2000):
        a, b = rng.integers(len(iy), size=2)
        if np.hypot(iy[a] - iy[b], ix[a] - ix[b]) >= min_fraction * side:
            return ((ix[a] + 0.5, iy[a] + 0.5), (ix[b] + 0.5, iy[b] + 0.5))
    raise ValueError("no endpoints far enough apart")
