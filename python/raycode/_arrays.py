"""Argument checks and conversions shared by the Python API: numpy in, the C++ core's exact
buffers out. A float32 C-order array of the right shape is passed on as it is (no copy); any
other real dtype or layout is converted once."""
from __future__ import annotations

import numbers
import operator
from typing import Any

import numpy as np

#: The hits .npy dtype of docs/formats.md; a miss is t = inf, prim = MISS.
HIT_DTYPE = np.dtype([("t", "<f4"), ("prim", "<u4"), ("u", "<f4"), ("v", "<f4")])
#: prim (and Open3D's ids) of a ray that hits nothing.
MISS = 0xFFFFFFFF
#: The per-ray counters of docs/metrics.md, in the core's order (struct RayCounters).
COUNTER_FIELDS = ("node_visits", "box_tests", "tri_tests", "parent_steps", "box_beside",
                  "box_behind", "box_beyond")


def shape_text(shape: tuple[int, ...]) -> str:
    return "(" + ", ".join(str(s) for s in shape) + ("," if len(shape) == 1 else "") + ")"


def as_array(a: Any) -> np.ndarray:
    """a as an ndarray: an ndarray itself; an Open3D tensor (``open3d.core.Tensor``) through
    its own ``.numpy()`` (no copy for a CPU tensor, a copy from another device), recognised by
    its type's module so that open3d is never imported here; anything else by np.asarray
    (lists, scalars, buffers such as Open3D's legacy Vector3dVector, torch CPU tensors)."""
    if type(a) is np.ndarray:
        return a
    if type(a).__module__.startswith("open3d") and hasattr(a, "numpy"):
        # np.asarray would make a 0-d object array of it; .numpy() works on CPU tensors only.
        return (a if str(a.device).startswith("CPU") else a.cpu()).numpy()
    return np.asarray(a)


def real_array(a: Any, name: str) -> np.ndarray:
    """a as an ndarray of a real (bool, integer or floating) dtype, else ValueError."""
    arr = as_array(a)
    if arr.dtype.kind not in "biuf":
        raise ValueError(f"{name}: expected a real-valued array, got dtype {arr.dtype}")
    return arr


def float32_rows(a: Any, width: int, name: str, *, leading: bool = False) -> np.ndarray:
    """a as a C-order float32 array of shape (N, width); leading: (..., width) flattened to
    (N, width). The array itself when it already is one."""
    arr = real_array(a, name)
    if not (arr.ndim >= 2 and arr.shape[-1] == width and (leading or arr.ndim == 2)):
        want = f"(..., {width})" if leading else f"(N, {width})"
        raise ValueError(f"{name}: expected shape {want}, got {shape_text(arr.shape)}")
    if arr.dtype != np.float32 or not arr.flags.c_contiguous or not arr.flags.aligned:
        arr = np.ascontiguousarray(arr, dtype=np.float32)
    return arr.reshape(-1, width) if arr.ndim != 2 else arr


def mesh_arrays(vertices: Any, faces: Any, names: tuple[str, str] = ("vertices", "faces"),
                rows: tuple[str, str] = ("V", "F")) -> tuple[np.ndarray, np.ndarray]:
    """An indexed mesh's arrays, checked for shape and dtype: vertices (V, 3) of a real dtype as
    C-order float32 (no copy when they are one), faces (F, 3) of an integer dtype as C-order
    int64 (a uint64 index past int64 is out of range). names and rows word the messages."""
    v = real_array(vertices, names[0])
    f = as_array(faces)
    if v.ndim != 2 or v.shape[1] != 3:
        raise ValueError(f"{names[0]}: expected shape ({rows[0]}, 3), got {shape_text(v.shape)}")
    if f.ndim != 2 or f.shape[1] != 3:
        raise ValueError(f"{names[1]}: expected shape ({rows[1]}, 3), got {shape_text(f.shape)}")
    if f.dtype.kind not in "iu":
        raise ValueError(f"{names[1]}: expected an integer dtype, got {f.dtype}")
    if f.dtype == np.uint64 and f.size and f.max() > np.iinfo(np.int64).max:
        raise ValueError(f"{names[1]}: vertex index {f.max()} is out of range ({len(v)} vertices)")
    return np.ascontiguousarray(v, dtype=np.float32), np.ascontiguousarray(f, dtype=np.int64)


def per_ray(value: Any, n: int, name: str) -> np.ndarray:
    """A scalar or an (N,) array of floats as (N,) float32."""
    arr = real_array(value, name)
    if arr.ndim == 0:
        return np.full(n, arr, dtype=np.float32)
    if arr.shape != (n,):
        raise ValueError(f"{name}: expected a scalar or shape ({n},), got {shape_text(arr.shape)}")
    return arr.astype(np.float32, copy=False)


def pack_rays(origins: Any, directions: Any, tmin: Any = 0.0, tmax: Any = np.inf) -> np.ndarray:
    """origins and directions (N, 3) with tmin and tmax (scalars or (N,)) as rays (N, 8)."""
    o = float32_rows(origins, 3, "origins")
    d = float32_rows(directions, 3, "directions")
    if o.shape != d.shape:
        raise ValueError(f"origins {shape_text(o.shape)} and directions {shape_text(d.shape)} "
                         "differ in shape")
    n = o.shape[0]
    rays = np.empty((n, 8), dtype=np.float32)
    rays[:, 0:3] = o
    rays[:, 3] = per_ray(tmin, n, "tmin")
    rays[:, 4:7] = d
    rays[:, 7] = per_ray(tmax, n, "tmax")
    return rays


def non_negative(value: Any, name: str) -> int:
    """A non-negative integer (threads, sizes), else ValueError."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ValueError(f"{name}: expected a non-negative integer, got {value!r}")
    v = operator.index(value)
    if v < 0:
        raise ValueError(f"{name}: expected a non-negative integer, got {v}")
    return v


def vec3(value: Any, name: str) -> tuple[float, float, float] | None:
    """None, or three finite numbers as a tuple."""
    if value is None:
        return None
    arr = real_array(value, name).astype(np.float64)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: expected three finite numbers, got {value!r}")
    return (float(arr[0]), float(arr[1]), float(arr[2]))
