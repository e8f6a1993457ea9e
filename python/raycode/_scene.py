"""raycode.Scene: a triangle array from a file, a procedural generator or numpy arrays."""
from __future__ import annotations

import os
from typing import Any

import numpy as np

from . import _raycode
from ._arrays import as_array, real_array, shape_text


class Scene:
    """A triangle array in load order: the prim id of a hit is the index of its triangle.

    Make one with :meth:`Scene.load` or :meth:`Scene.from_arrays`.
    """

    __slots__ = ("_core",)

    def __init__(self, core: _raycode.Scene) -> None:
        self._core = core

    @staticmethod
    def load(path_or_spec: str | os.PathLike[str],
             cache_dir: str | os.PathLike[str] | None = None) -> Scene:
        """Load a file assimp reads (.obj, .ply, .gltf, .glb, .fbx, ...; gzip-compressed when it
        ends in .gz) or make a procedural scene, ``"proc:NAME"`` or ``"proc:NAME:SIZE"``.

        cache_dir: when given, a binary copy of a file scene's triangles is kept there (the
        CLI's scene cache) and read instead of the file while the file is unchanged.

        Raises FileNotFoundError for a missing file, RuntimeError past a size limit and
        ValueError for any other bad input (garbage or truncated files, NaN vertices, unknown
        procedural names), each with the library's message. Releases the GIL while loading.
        """
        spec = os.fspath(path_or_spec)
        cache = "" if cache_dir is None else os.fspath(cache_dir)
        return Scene(_raycode.Scene.load(spec, cache))

    @staticmethod
    def from_arrays(vertices: Any, faces: Any, name: str = "arrays") -> Scene:
        """A scene of the triangles ``vertices[faces]``: vertices (V, 3) of any real dtype
        (float32 kept, others converted), faces (F, 3) of an integer dtype, as trimesh
        (``mesh.vertices``, ``mesh.faces``) and Open3D (``np.asarray(mesh.vertices)``,
        ``np.asarray(mesh.triangles)``) hold meshes.

        Raises ValueError for other shapes or dtypes, indices out of range and NaN, infinite or
        too large vertices.
        """
        v = real_array(vertices, "vertices")
        f = as_array(faces)
        if v.ndim != 2 or v.shape[1] != 3:
            raise ValueError(f"vertices: expected shape (V, 3), got {shape_text(v.shape)}")
        if f.ndim != 2 or f.shape[1] != 3:
            raise ValueError(f"faces: expected shape (F, 3), got {shape_text(f.shape)}")
        if f.dtype.kind not in "iu":
            raise ValueError(f"faces: expected an integer dtype, got {f.dtype}")
        if f.dtype == np.uint64 and f.size and f.max() > np.iinfo(np.int64).max:
            raise ValueError(f"faces: vertex index {f.max()} is out of range ({len(v)} vertices)")
        v = np.ascontiguousarray(v, dtype=np.float32)
        f = np.ascontiguousarray(f, dtype=np.int64)
        return Scene(_raycode.Scene.from_arrays(v, f, str(name)))

    @property
    def name(self) -> str:
        """The spec or name it was made from."""
        return self._core.name

    @property
    def triangle_count(self) -> int:
        return self._core.triangle_count

    @property
    def bounds(self) -> np.ndarray:
        """The bounding box as a (2, 3) float32 array: ``[[xmin, ymin, zmin], [xmax, ymax, zmax]]``
        (trimesh's ``mesh.bounds`` layout); +inf / -inf for an empty scene."""
        return np.array(self._core.bounds, dtype=np.float32)

    @property
    def triangles(self) -> np.ndarray:
        """The triangles, a read-only (F, 3, 3) float32 view: triangle, corner, xyz."""
        return self._core.triangles

    def __len__(self) -> int:
        return self.triangle_count

    def __repr__(self) -> str:
        return f"raycode.Scene({self.name!r}, {self.triangle_count} triangles)"
