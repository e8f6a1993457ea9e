"""raycode.build and raycode.Accel: a scene's BVH, traced with any of its traversal methods."""
from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from . import _raycode
from ._arrays import COUNTER_FIELDS, HIT_DTYPE, float32_rows, non_negative, pack_rays
from ._scene import Scene


class Accel:
    """A scene's BVH and the node layouts of its traversal methods, made by :func:`build`.

    The build statistics are attributes: ``nodes``, ``leaves``, ``depth``, ``refs``,
    ``sah_cost``, ``epo`` (None unless built with ``epo=True``), ``build_ms``, ``peak_bytes``,
    and per layout ``layout_nodes`` / ``layout_bytes`` (dicts keyed by method id). An accel
    never changes once built: several threads may trace it at once.
    """

    __slots__ = ("_core", "scene", "_epo", "_open3d")

    def __init__(self, core: _raycode.Accel, scene: Scene, epo: bool) -> None:
        self._core = core
        #: The scene it was built from.
        self.scene = scene
        self._epo = epo
        self._open3d: Any = None  # the RaycastingScene of cast_rays and test_occlusions

    def __reduce__(self) -> tuple[Any, tuple[Scene, bytes, bool]]:
        # The scene pickles itself (once, when others refer to it too); the accel's bytes hold
        # the tree and the layouts but not the triangles.
        return _accel_from_state, (self.scene, _raycode.accel_to_bytes(self._core,
                                                                       self.scene._core), self._epo)

    def prepare(self, method: str = "auto") -> str:
        """Make the layout ``method`` traverses now unless this accel holds it (tracing does so
        on first use; do it before timing, or before pickling so that workers get it). Returns
        the method id ``method`` stands for (``"auto"`` resolved)."""
        return _raycode.prepare_method(self._core, self.scene._core, str(method))

    # --- build statistics -------------------------------------------------------------------
    @property
    def builder(self) -> str:
        return self._core.builder

    @property
    def triangle_count(self) -> int:
        return self._core.triangle_count

    @property
    def nodes(self) -> int:
        """Nodes of the build tree."""
        return self._core.nodes

    @property
    def leaves(self) -> int:
        return self._core.leaves

    @property
    def depth(self) -> int:
        return self._core.depth

    @property
    def refs(self) -> int:
        """Triangle references in the leaves (more than the triangles after spatial splits)."""
        return self._core.refs

    @property
    def sah_cost(self) -> float:
        """(sum over inner nodes of C_trav A(n) + over leaves of C_int N(n) A(n)) / A(root)."""
        return self._core.sah_cost

    @property
    def epo(self) -> float | None:
        """The tree's EPO (Aila, Karras, Laine, HPG 2013); None unless built with epo=True."""
        return self._core.epo if self._epo else None

    @property
    def build_ms(self) -> float:
        """Wall time of the tree build in milliseconds (the layouts not counted)."""
        return self._core.build_ms

    @property
    def peak_bytes(self) -> int:
        """The builder's peak working memory."""
        return self._core.peak_bytes

    @property
    def methods(self) -> list[str]:
        """Ids of the methods whose layouts this accel holds now (any other method of
        ``raycode.METHODS`` has its layout made on first use)."""
        return self._core.methods

    @property
    def auto_method(self) -> str:
        """The method ``method="auto"`` traces with: the first row of the library's rule
        (docs/methods.md) whose instruction set this CPU has and whose layout this accel holds."""
        return self._core.auto_method

    @property
    def auto_reason(self) -> str:
        """Why the rule picks :attr:`auto_method` (its row's reason)."""
        return self._core.auto_reason

    @property
    def layout_nodes(self) -> dict[str, int]:
        """Nodes of the node layout each method traverses (method id → nodes)."""
        return {m: self._core.layout_nodes(m) for m in self.methods}

    @property
    def layout_bytes(self) -> dict[str, int]:
        """Bytes of the node layout each method traverses, triangles not counted."""
        return {m: self._core.layout_bytes(m) for m in self.methods}

    def stats(self) -> dict[str, Any]:
        """Every build statistic in one dict."""
        keys = ("builder", "triangle_count", "nodes", "leaves", "depth", "refs", "sah_cost", "epo",
                "build_ms", "peak_bytes", "layout_nodes", "layout_bytes")
        return {k: getattr(self, k) for k in keys}

    def __repr__(self) -> str:
        return (f"raycode.Accel({self.builder}, {self.triangle_count} triangles, "
                f"{self.nodes} nodes, "
                f"SAH {self.sah_cost:.2f})")

    # --- tracing ----------------------------------------------------------------------------
    def trace(self, rays: Any = None, *, origins: Any = None, directions: Any = None,
              tmin: Any = 0.0, tmax: Any = np.inf, method: str = "auto",
              mode: str = "closest", threads: int = 0, count: bool = False,
              seed: int = 1) -> dict[str, np.ndarray]:
        """Trace rays (N, 8) — ox oy oz tmin dx dy dz tmax, the rays .npy rows — or
        ``origins``/``directions`` (N, 3) with ``tmin``/``tmax`` (scalars or (N,)).

        A C-order float32 ``rays`` array is traced where it lies (no copy); other real dtypes and
        layouts are converted first. Directions need not be unit length: t is in units of |dir|.

        method: ``"auto"`` (the default: :attr:`auto_method`, the fastest method here by the rule
        of docs/methods.md) or any id of ``raycode.METHODS``; mode: ``"closest"`` or ``"any"`` (the first hit
        found in [tmin, tmax]); threads: 0 = all cores; seed: stack-random's per-ray order.

        Returns a dict of (N,) arrays ``t`` (float32, inf for a miss), ``prim`` (uint32, the
        triangle index, ``raycode.MISS`` for a miss), ``u``, ``v`` (float32 barycentrics: u weights
        the second corner, v the third). They are field views of one ``hits`` array of
        ``raycode.HIT_DTYPE`` (also in the dict), the dtype of the CLI's hits files. With
        ``count=True`` the counting build runs instead and the dict also has uint32 arrays of every
        counter of docs/metrics.md (``node_visits``, ``box_tests``, ``tri_tests``,
        ``parent_steps``, ``box_entered``, ``box_beside``, ``box_behind``, ``box_beyond``).

        Raises ValueError for bad shapes and dtypes, unknown ids and rays that cannot be traced
        (NaN or zero directions, tmin > tmax, ...: the first is named), RuntimeError for limits
        (threads, a layout past its limits). A method whose layout :func:`build` did not make has
        it made first (once; :meth:`prepare`). The GIL is released while tracing and Ctrl-C stops
        a long trace (KeyboardInterrupt).
        """
        return self._trace(self._rays(rays, origins, directions, tmin, tmax, "rays", 8),
                           method, mode, threads, count, seed, validate=True)

    def _rays(self, rays: Any, origins: Any, directions: Any, tmin: Any, tmax: Any, name: str,
              width: int) -> np.ndarray:
        if rays is not None:
            if origins is not None or directions is not None:
                raise ValueError("give rays or origins and directions, not both")
            return float32_rows(rays, width, name)
        if origins is None or directions is None:
            raise ValueError("give rays (N, 8), or origins and directions (N, 3)")
        return pack_rays(origins, directions, tmin, tmax)

    def _trace(self, rays: np.ndarray, method: str, mode: str, threads: int, counting: bool,
               seed: int, validate: bool) -> dict[str, np.ndarray]:
        n = rays.shape[0]
        buf = np.empty((n, 4), dtype=np.float32)
        ctr = np.empty((n, len(COUNTER_FIELDS)), dtype=np.uint32) if counting else None
        method = self.prepare(method)
        _raycode.trace_into(self._core, rays, buf, ctr, method, str(mode),
                            non_negative(threads, "threads"), non_negative(seed, "seed"),
                            validate)
        hits = buf.view(HIT_DTYPE).reshape(n)
        out: dict[str, np.ndarray] = {k: hits[k] for k in ("t", "prim", "u", "v")}
        out["hits"] = hits
        if ctr is not None:
            for i, k in enumerate(COUNTER_FIELDS):
                out[k] = ctr[:, i]
            out["box_entered"] = (ctr[:, 1] - ctr[:, 4] - ctr[:, 5] - ctr[:, 6]).astype(np.uint32)
        return out

    # --- Open3D's RaycastingScene calls ------------------------------------------------------
    def cast_rays(self, rays: Any, nthreads: int = 0, *,
                  method: str = "auto") -> dict[str, np.ndarray]:
        """Open3D's ``RaycastingScene.cast_rays`` over this accel as one geometry (id 0): the
        call of :class:`raycode.RaycastingScene` (docs/python.md), without copying the scene.
        Rays (..., 6) as ox oy oz dx dy dz, traced from t = 0 to inf. Returns numpy arrays of
        Open3D's keys, shapes, dtypes and miss values: ``t_hit`` (...) float32 (inf),
        ``geometry_ids`` (...) uint32 (0; ``raycode.INVALID_ID`` for a miss), ``primitive_ids``
        (...) uint32 (INVALID_ID), ``primitive_uvs`` (..., 2) float32 (0) and
        ``primitive_normals`` (..., 3) float32, the unit geometric normal (v1 - v0) x (v2 - v0)
        (0). As in Open3D, a ray that cannot be traced (zero or NaN direction) is a miss, not an
        error.
        """
        return self._open3d_scene().cast_rays(rays, nthreads, method=method)

    def test_occlusions(self, rays: Any, tnear: float = 0.0, tfar: float = np.inf,
                        nthreads: int = 0, *, method: str = "auto") -> np.ndarray:
        """Open3D's ``RaycastingScene.test_occlusions`` over this accel as one geometry: whether
        each ray (..., 6) hits anything with t in [tnear, tfar] (any-hit tracing). Returns a bool
        array of shape (...)."""
        return self._open3d_scene().test_occlusions(rays, tnear, tfar, nthreads, method=method)

    def _open3d_scene(self) -> Any:
        # Made once (its per-triangle normals), on the first Open3D call; two threads racing
        # here make two equal ones, and either serves.
        if self._open3d is None:
            from ._raycasting import RaycastingScene
            self._open3d = RaycastingScene._of_accel(self)
        return self._open3d


def build(scene: Scene, builder: str = "sah", threads: int = 0,
          methods: Sequence[str] | None = None, epo: bool = False) -> Accel:
    """Build the BVH of a scene: builder ``"sah"`` (binned SAH), ``"sbvh"`` (spatial splits) or
    ``"median"``; threads 0 = all cores (the tree is the same for every count). methods: the
    method ids (or ``"auto"``) to make layouts for now; None (the default) makes only the layout
    ``"auto"`` traces, and any other method's layout is made on its first use (from the scene,
    which the accel keeps). ``methods=raycode.METHODS`` makes every layout up front. epo: also
    compute the tree's EPO. Releases the GIL while building.
    """
    if not isinstance(scene, Scene):
        raise ValueError(f"scene: expected a raycode.Scene, got {type(scene).__name__}")
    if methods is not None:
        methods = [str(m) for m in ([methods] if isinstance(methods, str) else methods)]
    core = _raycode.build(scene._core, str(builder), non_negative(threads, "threads"), methods,
                          bool(epo))
    return Accel(core, scene, bool(epo))


def _accel_from_state(scene: Scene, data: bytes, epo: bool) -> Accel:
    """Unpickles an Accel: its tree and layouts as they were, nothing rebuilt (ValueError for
    bytes of another format or version, damaged ones, or a scene that is not the accel's)."""
    return Accel(_raycode.accel_from_bytes(data, scene._core), scene, bool(epo))
