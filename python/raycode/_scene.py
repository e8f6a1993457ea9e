"""raycode.Scene: a triangle array from a file, a procedural generator or numpy arrays."""
from __future__ import annotations

import os
from typing import Any

import numpy as np

from . import _raycode
from ._arrays import mesh_arrays


class Scene:
    """A triangle array in load order: the prim id of a hit is the index of its triangle.

    Make one with :meth:`Scene.load` or :meth:`Scene.from_arrays`.
    """

    __slots__ = ("_core", "_faces")

    def __init__(self, core: _raycode.Scene) -> None:
        self._core = core
        self._faces: np.ndarray | None = None

    def __reduce__(self) -> tuple[Any, tuple[bytes]]:
        # Compact bytes (the scene cache's format): the indexed mesh, or a soup's triangles.
        return _scene_from_bytes, (self._core.to_bytes(),)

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
        v, f = mesh_arrays(vertices, faces)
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

    @property
    def vertices(self) -> np.ndarray:
        """The indexed mesh's vertices, a read-only (V, 3) float32 view: those of the file (its
        meshes one after the other, node transforms applied) or of :meth:`from_arrays`; for a
        procedural scene (a triangle soup) its corners, bit-identical ones welded (made on first
        use). ``vertices[faces]`` is :attr:`triangles` exactly."""
        return self._core.vertices

    @property
    def faces(self) -> np.ndarray:
        """The indexed mesh's faces, a read-only (F, 3) int64 array of indices into
        :attr:`vertices`, in load order (face i is triangle i)."""
        if self._faces is None:
            f = self._core.faces_u32.astype(np.int64)
            f.flags.writeable = False
            self._faces = f
        return self._faces

    def __len__(self) -> int:
        return self.triangle_count

    def __repr__(self) -> str:
        return f"raycode.Scene({self.name!r}, {self.triangle_count} triangles)"


def _scene_from_bytes(data: bytes) -> Scene:
    """Unpickles a Scene (ValueError for bytes of another format or version, or damaged)."""
    return Scene(_raycode.Scene.from_bytes(data))
