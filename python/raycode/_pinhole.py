"""Open3D's ``RaycastingScene.create_rays_pinhole``, both signatures, in numpy.

The arithmetic is Open3D 0.20's (t/geometry/RaycastingScene.cpp), step for step: the camera
matrices in float64, the product R^T K^-1 rounded to float32 once, and each pixel's direction
(x + 0.5, y + 0.5, 1) multiplied by it in float32 in Eigen's order, so that the rays are
Open3D's to the bit.
"""
from __future__ import annotations

import numbers
from typing import Any

import numpy as np

from ._arrays import as_array, real_array, shape_text


def _matrix(value: Any, shape: tuple[int, ...], name: str) -> np.ndarray:
    arr = real_array(value, name)
    if arr.shape != shape:
        raise ValueError(f"{name}: expected shape {shape_text(shape)}, got {shape_text(arr.shape)}")
    arr = arr.astype(np.float64)
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: expected finite numbers, got {value!r}")
    return arr


def _pixels(value: Any, name: str) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < 0:
        raise ValueError(f"{name}: expected a non-negative integer, got {value!r}")
    return int(value)


def _inverse3(k: np.ndarray) -> np.ndarray:
    """The inverse of a 3x3 matrix by cofactors (as Eigen's fixed-size inverse), ValueError
    when it is singular."""
    c = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            rows = [r for r in range(3) if r != i]
            cols = [q for q in range(3) if q != j]
            m = k[np.ix_(rows, cols)]
            c[j, i] = (-1) ** (i + j) * (m[0, 0] * m[1, 1] - m[0, 1] * m[1, 0])
    det = k[0] @ c[:, 0]
    if det == 0 or not np.isfinite(det):
        raise ValueError("intrinsic_matrix: the matrix is singular")
    return c / det


def rays_from_matrices(intrinsic_matrix: Any, extrinsic_matrix: Any, width_px: Any,
                       height_px: Any) -> np.ndarray:
    """Rays (height_px, width_px, 6) float32 of a pinhole camera: intrinsic_matrix K (3, 3),
    extrinsic_matrix (4, 4) the world-to-camera transform [R t; 0 1]. Pixel (x, y) looks
    through (x + 0.5, y + 0.5); the origin is the camera centre -R^T t, the direction
    R^T K^-1 (x + 0.5, y + 0.5, 1) (not normalised: its camera-space z is 1)."""
    k = _matrix(intrinsic_matrix, (3, 3), "intrinsic_matrix")
    e = _matrix(extrinsic_matrix, (4, 4), "extrinsic_matrix")
    w, h = _pixels(width_px, "width_px"), _pixels(height_px, "height_px")
    rt = e[:3, :3].T
    centre = (-rt @ e[:3, 3]).astype(np.float32)
    m = (rt @ _inverse3(k)).astype(np.float32)
    px = np.arange(w, dtype=np.float32) + np.float32(0.5)
    py = np.arange(h, dtype=np.float32) + np.float32(0.5)
    rays = np.empty((h, w, 6), dtype=np.float32)
    rays[:, :, 0:3] = centre
    for i in range(3):
        # m[i,0] x + (m[i,1] y + m[i,2]): the order in which Eigen sums the float product
        # (any other order differs from Open3D in the last bit of about a third of the rays).
        rays[:, :, 3 + i] = m[i, 0] * px[None, :] + (m[i, 1] * py[:, None] + m[i, 2])
    return rays


def rays_from_view(fov_deg: Any, center: Any, eye: Any, up: Any, width_px: Any,
                   height_px: Any) -> np.ndarray:
    """Rays (height_px, width_px, 6) float32 of a pinhole camera at ``eye`` looking at
    ``center`` with ``up`` up and a horizontal field of view of ``fov_deg`` degrees."""
    fov = real_array(fov_deg, "fov_deg")
    if fov.shape != () or not (0 < float(fov) < 180):
        raise ValueError(f"fov_deg: expected a number of degrees in (0, 180), got {fov_deg!r}")
    c = _matrix(center, (3,), "center")
    o = _matrix(eye, (3,), "eye")
    u = _matrix(up, (3,), "up")
    w, h = _pixels(width_px, "width_px"), _pixels(height_px, "height_px")
    if w == 0 or h == 0:  # no pixels (and a focal length of 0): Open3D's empty array
        return np.empty((h, w, 6), dtype=np.float32)
    focal = 0.5 * w / np.tan(0.5 * (np.pi / 180) * float(fov))
    k = np.array([[focal, 0, 0.5 * w], [0, focal, 0.5 * h], [0, 0, 1]])
    if not np.linalg.norm(u) > 0:
        raise ValueError("up: expected a non-zero vector")
    if not np.linalg.norm(c - o) > 0:
        raise ValueError("center and eye: expected two different points")
    r = np.eye(3)
    r[1] = u / np.linalg.norm(u)
    r[2] = (c - o) / np.linalg.norm(c - o)
    r[0] = np.cross(r[1], r[2])
    if not np.linalg.norm(r[0]) > 0:
        raise ValueError("up: expected a vector not parallel to the view direction center - eye")
    r[0] /= np.linalg.norm(r[0])
    r[1] = np.cross(r[2], r[0])
    e = np.eye(4)
    e[:3, :3] = r
    e[:3, 3] = -r @ o
    return rays_from_matrices(k, e, w, h)


def create_rays_pinhole(*args: Any, **kwargs: Any) -> np.ndarray:
    """Either signature of Open3D's ``create_rays_pinhole``, told apart as Open3D's overloads
    are: by keyword names, else by whether the first argument is a number (fov_deg) or a
    matrix (intrinsic_matrix)."""
    view = ("fov_deg", "center", "eye", "up", "width_px", "height_px")
    matrices = ("intrinsic_matrix", "extrinsic_matrix", "width_px", "height_px")
    if "fov_deg" in kwargs or "center" in kwargs or "eye" in kwargs or "up" in kwargs:
        names = view
    elif "intrinsic_matrix" in kwargs or "extrinsic_matrix" in kwargs:
        names = matrices
    elif args:
        names = view if as_array(args[0]).ndim == 0 else matrices
    else:
        raise ValueError("create_rays_pinhole: expected (fov_deg, center, eye, up, width_px, "
                         "height_px) or (intrinsic_matrix, extrinsic_matrix, width_px, height_px)")
    if len(args) > len(names):
        raise ValueError(f"create_rays_pinhole: expected at most {len(names)} arguments "
                         f"({', '.join(names)}), got {len(args)}")
    bound = dict(zip(names, args))
    for key, value in kwargs.items():
        if key not in names:
            raise ValueError(f"create_rays_pinhole: unexpected argument {key!r} "
                             f"(expected {', '.join(names)})")
        if key in bound:
            raise ValueError(f"create_rays_pinhole: {key} given twice")
        bound[key] = value
    missing = [n for n in names if n not in bound]
    if missing:
        raise ValueError(f"create_rays_pinhole: missing {', '.join(missing)}")
    make = rays_from_view if names is view else rays_from_matrices
    return make(**bound)
