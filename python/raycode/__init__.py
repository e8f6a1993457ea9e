"""raycode from Python: load or make a scene, build its BVH, trace numpy rays with any of
raycode's traversal methods and read the counters.

    import raycode
    scene = raycode.Scene.load("sponza.obj.gz")          # or Scene.from_arrays(vertices, faces)
    accel = raycode.build(scene, builder="sah")
    rays = raycode.generate_rays(scene, "primary", width=640, height=480)
    hits = accel.trace(rays, method="raycode-geo")       # dict of t, prim, u, v

    rs = raycode.RaycastingScene()                        # Open3D's RaycastingScene calls
    rs.add_triangles(vertices, faces)
    ans = rs.cast_rays(rs.create_rays_pinhole(60, [0, 0, 0], [0, 0, -5], [0, 1, 0], 640, 480))

docs/python.md is the manual.
"""
from __future__ import annotations

import importlib.util

# The package's pure-Python tools (python -m raycode.bench, raycode._ratio) need no compiled
# extension, so they run from a source checkout before `make python`; there the module API is
# absent and each of its names raises ImportError. A present but broken extension still fails
# `import raycode`.
if importlib.util.find_spec(f"{__name__}._raycode") is None:
    def __getattr__(name: str):
        if name.startswith("__"):
            raise AttributeError(name)
        raise ImportError(f"raycode.{name}: the compiled extension raycode._raycode is not built "
                          "(make python, or pip install .)")
else:
    from . import _raycode
    from ._accel import Accel, build
    from ._arrays import COUNTER_FIELDS, HIT_DTYPE, MISS
    from ._raygen import (ao_rays, default_view, diffuse_rays, dir_rays, generate_rays, inside_rays,
                          primary_rays, shadow_rays)
    from ._raycasting import INVALID_ID, RaycastingScene
    from ._scene import Scene

    __version__ = "0.1.0"

    #: Every traversal method id, brute (every triangle: the reference) first.
    METHODS: tuple[str, ...] = tuple(_raycode.method_ids())
    #: The BVH builders.
    BUILDERS: tuple[str, ...] = ("sah", "sbvh", "median")
    #: The hit modes.
    MODES: tuple[str, ...] = ("closest", "any")
    #: The kinds of generate_rays.
    RAY_KINDS: tuple[str, ...] = tuple(_raycode.ray_kinds())
    #: The largest explicit thread count.
    MAX_THREADS: int = _raycode.MAX_THREADS

    def method_family(method: str) -> str:
        """The family of a method: stack, naive, skip, raycode, trail, automaton or reference."""
        # The Family column of the method table, as method_info(method)["family"].
        return _raycode.method_family(method)

    def method_info(method: str | None = None) -> dict:
        """The columns of the method table (docs/methods.md): for one method id, a dict of
        family, layout, width, order, state, state_bytes, stackless and runs; without one, a dict
        from every method id (GPU-only ones included) to that dict."""
        if method is not None:
            return _raycode.method_info(method)
        return {m: _raycode.method_info(m) for m in _raycode.all_method_ids()}

    def procedural_scenes() -> list[str]:
        """The NAMEs of ``proc:NAME[:SIZE]``."""
        return _raycode.procedural_scene_names()


__all__ = [
    "Accel", "BUILDERS", "COUNTER_FIELDS", "HIT_DTYPE", "INVALID_ID", "MAX_THREADS", "METHODS",
    "MISS", "MODES", "RAY_KINDS", "RaycastingScene", "Scene", "ao_rays", "build", "default_view",
    "diffuse_rays", "dir_rays", "generate_rays", "inside_rays", "method_family", "method_info",
    "primary_rays", "procedural_scenes", "shadow_rays",
]
