"""raycode.RaycastingScene: Open3D 0.20's ``open3d.t.geometry.RaycastingScene`` on raycode's
BVHs — the same calls, arguments, result keys, shapes, dtypes and miss values, on numpy arrays
(or Open3D tensors), returning numpy arrays. docs/python.md maps every Open3D call to it.
"""
from __future__ import annotations

import functools
import numbers
import threading
from typing import Any

import numpy as np

from . import _raycode
from ._accel import Accel, build
from ._arrays import MISS, as_array, float32_rows, mesh_arrays
from ._pinhole import create_rays_pinhole as _create_rays_pinhole
from ._scene import Scene

#: Open3D's RaycastingScene.INVALID_ID: the geometry and primitive id of a miss.
INVALID_ID = MISS

# The layouts a scene is built with, by the methods that traverse them: auto's (cast_rays,
# test_occlusions), bvh32 (closest-stack, and the all-hits queries where auto's is no wide
# layout), raycode-geo (closest-trail). The closest-point auto picks between the last two.
_LAYOUTS = ("auto", "stack-dist", "raycode-geo")

# The pickled state's layout; __setstate__ refuses any other.
_STATE_VERSION = 1


class InputError(ValueError, RuntimeError):
    """A bad argument. A ValueError, as raycode raises for bad input, and a RuntimeError, as
    Open3D raises for the same (so that code catching Open3D's errors catches these)."""


def _threads(nthreads: Any) -> int:
    # Open3D: 0 (and any count below 1) = all cores.
    if isinstance(nthreads, bool) or not isinstance(nthreads, numbers.Integral):
        raise InputError(f"nthreads: expected an integer, got {nthreads!r}")
    return max(int(nthreads), 0)


def _rows(a: Any, width: int, name: str) -> tuple[np.ndarray, tuple[int, ...]]:
    """a (..., width) as C-order float32 rows (N, width) and the leading shape (...)."""
    arr = as_array(a)
    try:
        rows = float32_rows(arr, width, name, leading=True)
    except ValueError as e:
        raise InputError(str(e)) from None
    return rows, arr.shape[:-1]


def _scalar(value: Any, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise InputError(f"{name}: expected a number, got {value!r}")
    return float(value)


def _mesh_arrays(mesh: Any) -> tuple[Any, Any]:
    """(vertices, triangles) of a mesh object: Open3D's tensor TriangleMesh, its legacy
    TriangleMesh, a trimesh.Trimesh or a raycode.Scene (recognised by their attributes, so
    that neither library is imported here)."""
    if isinstance(mesh, Scene):
        tris = mesh.triangles.reshape(-1, 3)
        return tris, np.arange(len(tris), dtype=np.int64).reshape(-1, 3)
    if hasattr(mesh, "vertex") and hasattr(mesh, "triangle"):  # open3d.t.geometry.TriangleMesh
        if "positions" not in mesh.vertex or "indices" not in mesh.triangle:
            raise InputError("mesh: an Open3D TriangleMesh without vertex positions or "
                             "triangle indices")
        return mesh.vertex["positions"], mesh.triangle["indices"]
    if hasattr(mesh, "vertices") and hasattr(mesh, "faces"):  # trimesh.Trimesh
        # (before the next test: a Trimesh's .triangles is its triangle soup)
        return mesh.vertices, mesh.faces
    if hasattr(mesh, "vertices") and hasattr(mesh, "triangles"):  # open3d.geometry.TriangleMesh
        return mesh.vertices, mesh.triangles
    raise InputError(f"add_triangles: expected (vertex_positions, triangle_indices) or a "
                     f"triangle mesh, got {type(mesh).__name__}")


def _mesh(vertex_positions: Any, triangle_indices: Any) -> tuple[np.ndarray, np.ndarray]:
    """The checked mesh: vertices (V, 3) float32, triangles (F, 3) int64 in [0, V)."""
    v, f = mesh_arrays(vertex_positions, triangle_indices,
                       ("vertex_positions", "triangle_indices"), ("N", "M"))
    v = v.copy()  # the scene keeps its own copy, whatever the caller does with theirs
    if not np.all(np.isfinite(v)):
        row = int(np.argmin(np.isfinite(v).all(axis=1)))
        raise InputError(f"vertex_positions: vertex {row} is not finite ({v[row].tolist()})")
    if f.size and (f.min() < 0 or f.max() >= len(v)):
        bad = f.min() if f.min() < 0 else f.max()
        raise InputError(f"triangle_indices: vertex index {bad} is out of range "
                         f"({len(v)} vertices)")
    return v, f.copy()


class RaycastingScene:
    """Open3D's ``RaycastingScene`` (0.20) on raycode: triangle meshes added with
    :meth:`add_triangles`, queried with rays (..., 6) ``ox oy oz dx dy dz`` or points (..., 3)
    of any leading shape, as numpy arrays of any real dtype, lists or Open3D tensors.

    The BVH is built at the first query after an :meth:`add_triangles` (Open3D commits its scene
    the same way), over all meshes at once; ``nthreads`` here is the build's thread count
    (0 = all cores). ``device`` is accepted for Open3D's signature and must be the CPU.

    The ray and point queries take a keyword ``method``: ``"auto"`` (the default, the fastest
    method of this machine) or a method id (``raycode.METHODS`` for rays, the closest-point
    methods for points).
    """

    INVALID_ID: int = INVALID_ID

    def __init__(self, nthreads: int = 0, device: Any = None) -> None:
        if device is not None and not str(device).upper().startswith("CPU"):
            raise InputError(f"device: raycode.RaycastingScene runs on the CPU, got {device}")
        self._build_threads = _threads(nthreads)
        self._vertices: list[np.ndarray] = []
        self._triangles: list[np.ndarray] = []
        self._accel: Accel | None = None
        self._commit_lock = threading.Lock()  # one build when threads query a new scene at once
        self._geometry_of_prim = np.zeros(0, dtype=np.uint32)
        self._first_prim_of_geometry = np.zeros(0, dtype=np.uint32)
        self._face_normals = np.zeros((0, 3), dtype=np.float32)

    # --- the meshes -------------------------------------------------------------------------
    def add_triangles(self, vertex_positions: Any, triangle_indices: Any = None) -> int:
        """Adds a triangle mesh and returns its geometry id (0, 1, 2, … in the order added),
        the ``geometry_ids`` of its hits. Either ``(vertex_positions (N, 3), triangle_indices
        (M, 3))`` — any real dtype and any integer dtype, numpy arrays, lists or Open3D tensors
        — or one mesh: an ``open3d.t.geometry.TriangleMesh``, an ``open3d.geometry.TriangleMesh``,
        a ``trimesh.Trimesh`` or a ``raycode.Scene``. A ``primitive_ids`` is the index of a
        triangle in its mesh. The arrays are copied.

        Raises ValueError (also a RuntimeError) for other shapes or dtypes, non-finite vertices
        and indices out of range.
        """
        if triangle_indices is None:
            vertex_positions, triangle_indices = _mesh_arrays(vertex_positions)
        try:
            v, f = _mesh(vertex_positions, triangle_indices)
        except InputError:
            raise
        except ValueError as e:
            raise InputError(str(e)) from None
        if len(self._vertices) >= MISS:
            raise InputError("add_triangles: the scene holds the most geometries there can be")
        self._vertices.append(v)
        self._triangles.append(f)
        self._accel = None
        return len(self._vertices) - 1

    @property
    def geometry_count(self) -> int:
        """The meshes added."""
        return len(self._vertices)

    @property
    def triangle_count(self) -> int:
        """The triangles of all meshes."""
        return sum(len(f) for f in self._triangles)

    @property
    def accel(self) -> Accel:
        """The raycode.Accel of all meshes (their triangles concatenated in the order added),
        built now if a mesh was added since the last build."""
        return self._commit()

    @classmethod
    def _of_accel(cls, accel: Accel) -> RaycastingScene:
        """The scene of Accel.cast_rays and Accel.test_occlusions: an accel already built as its
        one geometry (id 0). Internal: it holds no meshes to add to."""
        rc = cls()
        rc._set_tables(accel, np.array([accel.triangle_count], dtype=np.int64))
        return rc

    def _commit(self) -> Accel:
        accel = self._accel
        if accel is not None:
            return accel
        with self._commit_lock:
            if self._accel is None:
                self._build()
            return self._accel

    def _build(self) -> None:
        counts = np.array([len(f) for f in self._triangles], dtype=np.int64)
        if counts.sum() >= MISS:
            raise InputError(f"add_triangles: {counts.sum()} triangles in all, past the "
                             f"{MISS - 1} a scene can hold")
        offsets = np.cumsum([0] + [len(v) for v in self._vertices])[:-1]
        if self._vertices:
            vertices = np.concatenate(self._vertices)
            faces = np.concatenate([f + o for f, o in zip(self._triangles, offsets)])
        else:
            vertices, faces = np.zeros((0, 3), np.float32), np.zeros((0, 3), np.int64)
        scene = Scene.from_arrays(vertices, faces, name="RaycastingScene")
        self._set_tables(build(scene, threads=self._build_threads, methods=_LAYOUTS), counts)

    def _set_tables(self, accel: Accel, counts: np.ndarray) -> None:
        """The per-triangle and per-geometry tables the queries map raycode's scene triangle
        index (load order) through."""
        self._geometry_of_prim = np.repeat(np.arange(len(counts), dtype=np.uint32), counts)
        self._first_prim_of_geometry = (np.cumsum(counts) - counts).astype(np.uint32)
        t = accel.scene.triangles
        n = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
        with np.errstate(invalid="ignore", divide="ignore"):
            # Open3D's normal: the unit (v1 - v0) x (v2 - v0) (Embree's Ng, normalised); NaN for
            # a degenerate triangle, as Open3D gives for the closest point on one.
            self._face_normals = (n / np.linalg.norm(n, axis=1, keepdims=True)).astype(np.float32)
        self._accel = accel

    # --- rays ---------------------------------------------------------------------------------
    def cast_rays(self, rays: Any, nthreads: int = 0, *,
                  method: str = "auto") -> dict[str, np.ndarray]:
        """The closest hit of each ray (..., 6), t from 0 to inf. Returns a dict of
        ``t_hit`` (...) float32 (inf on a miss), ``geometry_ids`` (...) uint32, ``primitive_ids``
        (...) uint32 (both INVALID_ID on a miss), ``primitive_uvs`` (..., 2) float32 (u weights
        the second corner, v the third; 0 on a miss) and ``primitive_normals`` (..., 3) float32
        (the unit (v1 - v0) x (v2 - v0); 0 on a miss). As in Open3D a ray that cannot be traced
        (a zero, NaN or infinite direction, a NaN origin) is a miss, not an error."""
        r6, lead = _rows(rays, 6, "rays")
        accel = self._commit()
        n = len(r6)
        t = np.empty(n, dtype=np.float32)
        geom = np.empty(n, dtype=np.uint32)
        prim = np.empty(n, dtype=np.uint32)
        uv = np.empty((n, 2), dtype=np.float32)
        normal = np.empty((n, 3), dtype=np.float32)
        self._cast(accel, r6, 0.0, np.inf, "closest", method, nthreads, t, geom, prim, uv, normal)
        return {"t_hit": t.reshape(lead), "geometry_ids": geom.reshape(lead),
                "primitive_ids": prim.reshape(lead), "primitive_uvs": uv.reshape(lead + (2,)),
                "primitive_normals": normal.reshape(lead + (3,))}

    def test_occlusions(self, rays: Any, tnear: float = 0.0, tfar: float = np.inf,
                        nthreads: int = 0, *, method: str = "auto") -> np.ndarray:
        """Whether each ray (..., 6) hits anything with t in [tnear, tfar]: a bool array (...).
        A negative tnear counts as 0 (Open3D's Embree finds some hits behind the origin then,
        not all); as in Open3D, tnear > tfar or a NaN bound occludes nothing."""
        r6, lead = _rows(rays, 6, "rays")
        near, far = _scalar(tnear, "tnear"), _scalar(tfar, "tfar")
        accel = self._commit()
        n = len(r6)
        if not near <= far:
            return np.zeros(lead, dtype=bool)
        # Embree wants tnear >= 0 (given less, Open3D finds some hits behind the origin and
        # misses others): raycode takes a negative tnear as 0.
        near = max(near, 0.0)
        t = np.empty(n, dtype=np.float32)
        geom = np.empty(n, dtype=np.uint32)
        prim = np.empty(n, dtype=np.uint32)
        uv = np.empty((n, 2), dtype=np.float32)
        normal = np.empty((n, 3), dtype=np.float32)
        self._cast(accel, r6, near, far, "any", method, nthreads, t, geom, prim, uv, normal)
        return (prim != np.uint32(MISS)).reshape(lead)

    def _cast(self, accel: Accel, r6: np.ndarray, tnear: float, tfar: float, mode: str,
              method: str, nthreads: int, t: np.ndarray, geom: np.ndarray, prim: np.ndarray,
              uv: np.ndarray, normal: np.ndarray) -> None:
        method = str(method)
        if method != "auto":
            method = accel.prepare(method)  # a layout _LAYOUTS left out is made on first use
        _raycode.cast_open3d_into(accel._core, r6, tnear, tfar, mode, method,
                                  _threads(nthreads), self._geometry_of_prim,
                                  self._first_prim_of_geometry, self._face_normals, t, geom,
                                  prim, uv, normal)

    def count_intersections(self, rays: Any, nthreads: int = 0) -> np.ndarray:
        """The number of triangles each ray (..., 6) hits with t in [0, inf]: an int32 array
        (...). A triangle counts once per ray; where a ray crosses an edge or a vertex shared
        by several triangles, each counts (Open3D counts a shared edge of one mesh once)."""
        r6, lead = _rows(rays, 6, "rays")
        accel = self._commit()
        out = np.empty(len(r6), dtype=np.int32)
        _raycode.count_hits_into(accel._core, _rays8(r6, 0.0, np.inf), out.view(np.uint32),
                                 _threads(nthreads))
        return out.reshape(lead)

    def list_intersections(self, rays: Any, nthreads: int = 0) -> dict[str, np.ndarray]:
        """Every hit of each ray (..., 6) with t in [0, inf], in order of t along each ray.
        Returns a dict of ``ray_splits`` (N + 1) uint32 (ray i's hits are
        ``ray_splits[i]:ray_splits[i+1]``; N = rays), ``ray_ids`` (M) uint32 (the index of the
        ray in the flattened rays), ``geometry_ids`` (M) uint32, ``primitive_ids`` (M) uint32,
        ``primitive_uvs`` (M, 2) float32 and ``t_hit`` (M) float32."""
        r6, _ = _rows(rays, 6, "rays")
        accel = self._commit()
        counts, prim, t, u, v = _raycode.list_hits(accel._core, _rays8(r6, 0.0, np.inf),
                                                   _threads(nthreads))
        splits = np.zeros(len(r6) + 1, dtype=np.uint32)
        np.cumsum(counts, out=splits[1:])
        geom = self._geometry_of_prim[prim]
        return {"ray_splits": splits,
                "ray_ids": np.repeat(np.arange(len(r6), dtype=np.uint32), counts),
                "geometry_ids": geom,
                "primitive_ids": prim - self._first_prim_of_geometry[geom],
                "primitive_uvs": np.stack([u, v], axis=1),
                "t_hit": t}

    # --- points -------------------------------------------------------------------------------
    def compute_closest_points(self, query_points: Any, nthreads: int = 0, *,
                               method: str = "auto") -> dict[str, np.ndarray]:
        """The closest point of the scene's surface to each point (..., 3). Returns a dict of
        ``points`` (..., 3) float32, ``geometry_ids`` (...) uint32, ``primitive_ids`` (...)
        uint32, ``primitive_uvs`` (..., 2) float32 (the point's barycentrics in its triangle)
        and ``primitive_normals`` (..., 3) float32 (the triangle's unit normal). In an empty
        scene the points are inf, the ids INVALID_ID, uvs and normals 0. Raises ValueError for
        a NaN or infinite query point (Open3D returns undefined values)."""
        q, lead = _rows(query_points, 3, "query_points")
        points, geom, prim, uv, normal = self._closest(q, nthreads, method)
        return {"points": points.reshape(lead + (3,)), "geometry_ids": geom.reshape(lead),
                "primitive_ids": prim.reshape(lead), "primitive_uvs": uv.reshape(lead + (2,)),
                "primitive_normals": normal.reshape(lead + (3,))}

    def _closest(self, q: np.ndarray, nthreads: int,
                 method: str) -> tuple[np.ndarray, ...]:
        accel = self._commit()
        n = len(q)
        points = np.empty((n, 3), dtype=np.float32)
        prim = np.empty(n, dtype=np.uint32)
        uv = np.empty((n, 2), dtype=np.float32)
        _raycode.closest_points_into(accel._core, q, points, prim, uv, str(method),
                                     _threads(nthreads))
        if accel.triangle_count == 0:
            points.fill(np.inf)
            uv.fill(0)
            miss = np.full(n, MISS, dtype=np.uint32)
            return points, miss, miss.copy(), uv, np.zeros((n, 3), dtype=np.float32)
        geom = self._geometry_of_prim[prim]
        return (points, geom, prim - self._first_prim_of_geometry[geom], uv,
                self._face_normals[prim])

    def _distance(self, q: np.ndarray, nthreads: int, method: str) -> np.ndarray:
        points = self._closest(q, nthreads, method)[0]
        d = points - q
        # Open3D's float32 Euclidean norm (inf in an empty scene).
        return np.sqrt(np.einsum("ij,ij->i", d, d))

    def compute_distance(self, query_points: Any, nthreads: int = 0, *,
                         method: str = "auto") -> np.ndarray:
        """The distance from each point (..., 3) to the scene's surface: float32 (...), inf in
        an empty scene."""
        q, lead = _rows(query_points, 3, "query_points")
        return self._distance(q, nthreads, method).reshape(lead)

    def compute_signed_distance(self, query_points: Any, nthreads: int = 0, nsamples: int = 1,
                                *, method: str = "auto") -> np.ndarray:
        """The distance from each point (..., 3) to the surface, negative inside: float32 (...).
        Inside is decided as Open3D decides it (see :meth:`compute_occupancy`): for watertight,
        non-intersecting meshes it is the inside; for open meshes it is the parity along
        Open3D's fixed directions, whatever that means for the mesh."""
        q, lead = _rows(query_points, 3, "query_points")
        samples = _nsamples(nsamples)
        d = self._distance(q, nthreads, method)
        inside = self._inside(q, nthreads, samples)
        return np.where(inside, -d, d).reshape(lead)

    def compute_occupancy(self, query_points: Any, nthreads: int = 0,
                          nsamples: int = 1) -> np.ndarray:
        """1.0 where a point (..., 3) is inside, else 0.0: float32 (...). Open3D's rule: from each
        point, ``nsamples`` rays (odd, ≥ 1) along Open3D's fixed directions — near (1, 1, 1),
        each component jittered by at most 0.001 by its seeded generator — count the triangles
        they cross; a point is inside when more than half of the rays cross an odd number.
        More samples settle points whose ray hits an edge or a vertex exactly."""
        q, lead = _rows(query_points, 3, "query_points")
        return self._inside(q, nthreads, _nsamples(nsamples)).astype(np.float32).reshape(lead)

    def _inside(self, q: np.ndarray, nthreads: int, nsamples: int) -> np.ndarray:
        accel = self._commit()
        dirs = vote_directions(nsamples)
        n = len(q)
        rays = np.empty((n, nsamples, 8), dtype=np.float32)
        rays[:, :, 0:3] = q[:, None, :]
        rays[:, :, 3] = 0.0
        rays[:, :, 4:7] = dirs[None, :, :]
        rays[:, :, 7] = np.inf
        counts = np.empty(n * nsamples, dtype=np.uint32)
        _raycode.count_hits_into(accel._core, rays.reshape(-1, 8), counts, _threads(nthreads))
        odd = (counts & 1).reshape(n, nsamples)
        return odd.sum(axis=1) > nsamples // 2

    # --- cameras ------------------------------------------------------------------------------
    @staticmethod
    def create_rays_pinhole(*args: Any, **kwargs: Any) -> np.ndarray:
        """Rays (height_px, width_px, 6) float32 of a pinhole camera, Open3D's to the bit:
        ``create_rays_pinhole(fov_deg, center, eye, up, width_px, height_px)`` (a horizontal
        field of view in degrees, the point looked at, the camera position, the up vector) or
        ``create_rays_pinhole(intrinsic_matrix (3, 3), extrinsic_matrix (4, 4), width_px,
        height_px)`` (K and the world-to-camera transform). Pixel (x, y) is ray [y, x], through
        the pixel's centre; directions are not normalised (camera-space z = 1)."""
        try:
            return _create_rays_pinhole(*args, **kwargs)
        except InputError:
            raise
        except ValueError as e:
            raise InputError(str(e)) from None

    # --- pickling -----------------------------------------------------------------------------
    def __getstate__(self) -> dict[str, Any]:
        state: dict[str, Any] = {"version": _STATE_VERSION, "nthreads": self._build_threads}
        if self._accel is None:  # not built yet: the meshes, built at the first query
            state.update(vertices=self._vertices, triangles=self._triangles)
            return state
        # Built: the accel, whose pickle holds the tree, the layouts and the scene's vertices and
        # faces (the meshes concatenated), so that loading rebuilds nothing; the meshes are cut
        # out of the scene again by their sizes.
        state.update(accel=self._accel, vertex_counts=[len(v) for v in self._vertices],
                     triangle_counts=[len(f) for f in self._triangles])
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        if not isinstance(state, dict) or state.get("version") != _STATE_VERSION:
            found = state.get("version") if isinstance(state, dict) else type(state).__name__
            raise ValueError(f"RaycastingScene: a pickle of format version {found}, "
                             f"this raycode reads version {_STATE_VERSION}")
        self.__init__(state["nthreads"])
        if "accel" not in state:
            self._vertices = list(state["vertices"])
            self._triangles = list(state["triangles"])
            return
        accel = state["accel"]
        vertex_ends = np.cumsum(state["vertex_counts"], dtype=np.int64)
        triangle_ends = np.cumsum(state["triangle_counts"], dtype=np.int64)
        vertices, faces = accel.scene.vertices, accel.scene.faces
        for g in range(len(vertex_ends)):
            v0 = vertex_ends[g - 1] if g else 0
            t0 = triangle_ends[g - 1] if g else 0
            self._vertices.append(np.array(vertices[v0:vertex_ends[g]]))
            self._triangles.append(faces[t0:triangle_ends[g]] - v0)
        self._set_tables(accel, np.asarray(state["triangle_counts"], dtype=np.int64))

    def __repr__(self) -> str:
        return (f"raycode.RaycastingScene({self.geometry_count} geometries, "
                f"{self.triangle_count} triangles)")


def _rays8(r6: np.ndarray, tmin: float, tmax: float) -> np.ndarray:
    out = np.empty((len(r6), 8), dtype=np.float32)
    out[:, 0:3] = r6[:, 0:3]
    out[:, 3] = tmin
    out[:, 4:7] = r6[:, 3:6]
    out[:, 7] = tmax
    return out


def _nsamples(nsamples: Any) -> int:
    if (isinstance(nsamples, bool) or not isinstance(nsamples, numbers.Integral)
            or nsamples < 1 or nsamples % 2 != 1):
        raise InputError(f"nsamples must be odd and >= 1 but is {nsamples!r}")
    return int(nsamples)


@functools.lru_cache(maxsize=16)
def vote_directions(nsamples: int) -> np.ndarray:
    """The (nsamples, 3) float32 directions of Open3D's inside test: 1 + U(-0.001, 0.001) for
    each component, drawn from std::mt19937 seeded 42 through libstdc++'s
    uniform_real_distribution<float> (one 32-bit draw each: float(draw) / 2^32, scaled in
    float32), sample j taking draws 3j, 3j + 1, 3j + 2. numpy's legacy RandomState(42) is the
    same Mersenne Twister with the same seeding."""
    raw = np.random.RandomState(42).randint(0, 2**32, size=3 * nsamples, dtype=np.uint32)
    unit = raw.astype(np.float32) / np.float32(2.0**32)
    unit = np.minimum(unit, np.nextafter(np.float32(1), np.float32(0)))
    lo, hi = np.float32(-0.001), np.float32(0.001)
    dirs = (np.float32(1) + (unit * (hi - lo) + lo)).astype(np.float32).reshape(nsamples, 3)
    dirs.flags.writeable = False  # shared by every call (cached)
    return dirs
