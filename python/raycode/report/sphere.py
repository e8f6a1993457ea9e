"""Direction maps as images: the equal-area Mollweide projection of the sphere of directions
(longitude atan2(x, z), latitude asin(y); y up), rasterised once per process. A map is then one
matrix product (kernel weights of the pixels' directions against the sampled ones) and one
imshow, instead of a projected mesh per method."""
from __future__ import annotations

from functools import lru_cache

import numpy as np

#: Pixels of a map; the projection's ellipse is twice as wide as high.
MAP_WIDTH, MAP_HEIGHT = 240, 120
#: Angular width (radians) of the Gaussian kernel that spreads the samples over the sphere.
KERNEL_WIDTH = 0.25
SQRT2 = np.sqrt(2.0)


@lru_cache(maxsize=1)
def grid():
    """(mask of the pixels inside the ellipse, their unit directions): row 0 is the north."""
    x = np.linspace(-2 * SQRT2, 2 * SQRT2, MAP_WIDTH)
    y = np.linspace(SQRT2, -SQRT2, MAP_HEIGHT)
    X, Y = np.meshgrid(x, y)
    inside = (X / (2 * SQRT2)) ** 2 + (Y / SQRT2) ** 2 <= 1.0
    theta = np.arcsin(np.clip(Y[inside] / SQRT2, -1, 1))
    lat = np.arcsin(np.clip((2 * theta + np.sin(2 * theta)) / np.pi, -1, 1))
    lon = np.pi * X[inside] / (2 * SQRT2 * np.maximum(np.cos(theta), 1e-12))
    d = np.stack([np.cos(lat) * np.sin(lon), np.sin(lat), np.cos(lat) * np.cos(lon)], axis=-1)
    return inside, d


def project(dirs):
    """Map coordinates (x, y) of directions, on the axes of `grid` (x in ±2√2, y in ±√2)."""
    d = np.asarray(dirs, dtype=float).reshape(-1, 3)
    d = d / np.linalg.norm(d, axis=1, keepdims=True)
    lon, lat = np.arctan2(d[:, 0], d[:, 2]), np.arcsin(np.clip(d[:, 1], -1, 1))
    theta = lat.copy()
    for _ in range(30):  # Newton on 2θ + sin 2θ = π sin(lat); converges in a few steps off the poles
        f = 2 * theta + np.sin(2 * theta) - np.pi * np.sin(lat)
        theta -= f / np.maximum(2 + 2 * np.cos(2 * theta), 1e-9)
    return 2 * SQRT2 / np.pi * lon * np.cos(theta), SQRT2 * np.sin(theta)


@lru_cache(maxsize=8)
def _weights(dirs_key: bytes):
    d = np.frombuffer(dirs_key, dtype=float).reshape(-1, 3)
    d = d / np.linalg.norm(d, axis=1, keepdims=True)
    _, g = grid()
    w = np.exp((g @ d.T - 1.0) / (KERNEL_WIDTH * KERNEL_WIDTH))
    return w


def field(dirs, values):
    """The map image (MAP_HEIGHT × MAP_WIDTH, NaN outside the ellipse) of values at directions: a
    kernel-weighted mean, so it stays within the values' range. Samples without a value (None)
    are left out."""
    d = np.asarray(dirs, dtype=float)
    v = np.asarray([np.nan if x is None else x for x in values], dtype=float)
    w = _weights(d.tobytes())
    keep = np.isfinite(v)
    # A missing sample weighs 0 in both sums (no copy of the weight matrix without its column).
    # einsum, not @: a matrix-vector product this small loses to the BLAS threads' start-up,
    # and on a busy machine by a factor of ten.
    num = np.einsum("ij,j->i", w, np.where(keep, v, 0.0))
    den = np.einsum("ij,j->i", w, keep.astype(float))
    inside, _ = grid()
    img = np.full(inside.shape, np.nan)
    with np.errstate(invalid="ignore", divide="ignore"):
        img[inside] = num / den
    return img


@lru_cache(maxsize=1)
def graticule():
    """Lines [(x, y)] of the meridians every 60° and the parallels every 30°, and the outline."""
    lines = []
    t = np.linspace(-np.pi / 2, np.pi / 2, 61)
    for lon in np.radians(np.arange(-120, 121, 60)):
        d = np.stack([np.cos(t) * np.sin(lon), np.sin(t), np.cos(t) * np.cos(lon)], axis=-1)
        lines.append(project(d))
    s = np.linspace(-np.pi, np.pi, 121)
    for lat in np.radians(np.arange(-60, 61, 30)):
        x, y = project(np.stack([np.cos(lat) * np.sin(s), np.full_like(s, np.sin(lat)), np.cos(lat) * np.cos(s)], -1))
        lines.append((x * (1 - 1e-9), y))
    a = np.linspace(0, 2 * np.pi, 181)
    outline = (2 * SQRT2 * np.cos(a), SQRT2 * np.sin(a))
    return lines, outline
