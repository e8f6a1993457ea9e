"""The tools of the `peers` mode, each behind the same small interface: for every call it has, a
function that runs the call on prepared inputs at a thread count (the timed part) and a
function that turns its result into the common answer the agreement check compares (untimed).

Common answers, per call: cast_rays -> (hit bool[N], t f32[N] or None), test_occlusions ->
bool[N], count_intersections and list_intersections -> hits per ray int[N],
compute_closest_points -> points f32[N, 3], compute_distance -> f32[N],
compute_signed_distance -> f32[N].

Inputs (`Inputs`) are made once per scene and converted once per tool before any timing, so no
call is timed with a conversion of its inputs in it. Each tool says how it takes a thread count:
`threads` (a knob it has), `pinned` (none: the calling thread is pinned to that many cores, and
the threads the tool starts inherit the pinning) or `single` (it runs on one thread only: timed
at 1 thread only)."""
from __future__ import annotations

import contextlib
import os
import sys
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

RAY_CALLS = ("cast_rays", "test_occlusions", "count_intersections", "list_intersections")
POINT_CALLS = ("compute_closest_points", "compute_distance", "compute_signed_distance")
CALLS = RAY_CALLS + POINT_CALLS
MISS = 0xFFFFFFFF


@dataclass
class Inputs:
    """One scene's mesh (indexed), its ray sets (name -> (N, 6) float32: origin, direction, traced
    over t in [0, inf)) and its query points (M, 3) float32."""

    vertices: np.ndarray  # (V, 3) float32
    faces: np.ndarray  # (F, 3) int32
    rays: dict[str, np.ndarray]
    points: np.ndarray


@dataclass
class Tool:
    name: str  # the row label: tool, version and the call family
    threading: str  # "threads", "pinned" or "single"
    #: call -> (run it on prepared inputs at a thread count, its result -> the common answer)
    calls: dict[str, tuple[Callable[[Any, int], Any], Callable[[Any], Any]]] = field(
        default_factory=dict)
    #: per ray set or "points": the tool's own copy of the inputs
    prepared: dict[str, Any] = field(default_factory=dict)
    note: str = ""
    accel: Any = None  # raycode's rows: the raycode.Accel the calls trace

    def run(self, call: str, inputs_key: str, threads: int) -> Any:
        fn = self.calls[call][0]
        arg = self.prepared[inputs_key]
        if self.threading == "pinned":
            with pinned_to(threads):
                return fn(arg, threads)
        return fn(arg, threads)

    def answer(self, call: str, result: Any) -> Any:
        return self.calls[call][1](result)


@contextlib.contextmanager
def pinned_to(cores: int):
    """The calling thread on the first `cores` cores of its CPU set while inside: threads it starts
    then inherit that set (Linux; elsewhere, or with as many cores as it has, nothing changes)."""
    if not hasattr(os, "sched_getaffinity"):
        yield
        return
    mask = sorted(os.sched_getaffinity(0))
    if cores >= len(mask):
        yield
        return
    os.sched_setaffinity(0, mask[:cores])
    try:
        yield
    finally:
        os.sched_setaffinity(0, mask)


def _np(x: Any) -> np.ndarray:
    """numpy of a numpy array or an Open3D tensor (zero-copy)."""
    return x.numpy() if hasattr(x, "numpy") and not isinstance(x, np.ndarray) else np.asarray(x)


def _counts_of_splits(ray_splits: Any) -> np.ndarray:
    return np.diff(_np(ray_splits).astype(np.int64))


def open3d_style(name: str, scene: Any, inputs: Inputs, to_array: Callable[[np.ndarray], Any],
                 has: Callable[[str], bool]) -> Tool:
    """A tool with Open3D's RaycastingScene API (Open3D itself, or raycode.RaycastingScene):
    `scene` holds the mesh already; `to_array` makes its input arrays."""
    tool = Tool(name, "threads")
    tool.prepared = {k: to_array(r) for k, r in inputs.rays.items()}
    tool.prepared["points"] = to_array(inputs.points)
    answers = {
        "cast_rays": lambda r: (_np(r["primitive_ids"]) != MISS, _np(r["t_hit"])),
        "test_occlusions": lambda r: _np(r).astype(bool),
        "count_intersections": lambda r: _np(r).astype(np.int64),
        "list_intersections": lambda r: _counts_of_splits(r["ray_splits"]),
        "compute_closest_points": lambda r: _np(r["points"]),
        "compute_distance": lambda r: _np(r),
        "compute_signed_distance": lambda r: _np(r),
    }
    for call, answer in answers.items():
        if has(call):
            method = getattr(scene, call)
            tool.calls[call] = ((lambda m: lambda a, t: m(a, nthreads=t))(method), answer)
    return tool


def open3d_tool(inputs: Inputs) -> Tool:
    import open3d as o3d
    rs = o3d.t.geometry.RaycastingScene()
    rs.add_triangles(o3d.core.Tensor(inputs.vertices),
                     o3d.core.Tensor(inputs.faces.astype(np.uint32)))
    return open3d_style(f"open3d {o3d.__version__}", rs, inputs, o3d.core.Tensor, lambda c: True)


def raycode_tool(raycode: Any, inputs: Inputs) -> Tool:
    """raycode.RaycastingScene when the module has it, else the Open3D-style calls of
    raycode.Accel (cast_rays and test_occlusions only)."""
    cls = getattr(raycode, "RaycastingScene", None)
    if cls is not None:
        rs = cls()
        rs.add_triangles(inputs.vertices, inputs.faces.astype(np.uint32))
        tool = open3d_style("raycode RaycastingScene", rs, inputs, np.ascontiguousarray,
                            lambda c: hasattr(rs, c))
        tool.accel = getattr(rs, "accel", None)  # its BVH, for the C++ call's rows
        return tool
    accel = raycode.build(raycode.Scene.from_arrays(inputs.vertices, inputs.faces))
    tool = open3d_style("raycode Accel", accel, inputs, np.ascontiguousarray,
                        lambda c: c in ("cast_rays", "test_occlusions"))
    tool.note = "raycode.RaycastingScene is not in this module: Accel's Open3D-style calls"
    tool.accel = accel
    return tool


def raycode_core_tool(raycode: Any, inputs: Inputs, accel: Any = None) -> Tool:
    """The bindings under the Python calls, on arrays packed before timing: the C++ call whose time
    the Python call's overhead is measured against. One pass each, outputs preallocated. accel:
    the raycode.Accel the Python calls trace (the same BVH and layouts, so "auto" is the same
    method); else one built here as raycode.build builds by default."""
    core = raycode._raycode
    if accel is None:
        accel = raycode.build(raycode.Scene.from_arrays(inputs.vertices, inputs.faces))
    accel = accel._core
    tool = Tool("raycode C++ call", "threads")
    n_faces = len(inputs.faces)
    o3d_into = getattr(core, "cast_open3d_into", None)
    for key, r6 in inputs.rays.items():
        n = len(r6)
        r8 = np.empty((n, 8), np.float32)
        r8[:, 0:3], r8[:, 3], r8[:, 4:7], r8[:, 7] = r6[:, 0:3], 0.0, r6[:, 3:6], np.inf
        tool.prepared[key] = {
            "r6": np.ascontiguousarray(r6), "r8": r8, "hits": np.empty((n, 4), np.float32),
            "t": np.empty(n, np.float32), "geom": np.empty(n, np.uint32),
            "prim": np.empty(n, np.uint32), "uv": np.empty((n, 2), np.float32),
            "normal": np.empty((n, 3), np.float32), "count": np.empty(n, np.uint32)}
    pts = np.ascontiguousarray(inputs.points)
    tool.prepared["points"] = {"p": pts, "out": np.empty_like(pts),
                               "prim": np.empty(len(pts), np.uint32),
                               "uv": np.empty((len(pts), 2), np.float32)}
    if o3d_into is not None:
        geo = (np.zeros(n_faces, np.uint32), np.zeros(1, np.uint32), _face_normals(inputs))

        def cast(mode):
            def f(a, t):
                o3d_into(accel, a["r6"], 0.0, float("inf"), mode, "auto", t, *geo, a["t"],
                         a["geom"], a["prim"], a["uv"], a["normal"])
                return a
            return f
        tool.calls["cast_rays"] = (cast("closest"), lambda a: (a["prim"] != MISS, a["t"].copy()))
        tool.calls["test_occlusions"] = (cast("any"), lambda a: a["prim"] != MISS)
        tool.name += " (cast_open3d_into)"
    else:
        def trace(mode):
            def f(a, t):
                core.trace_into(accel, a["r8"], a["hits"], None, "auto", mode, t, 1, False)
                return a
            return f
        prim = lambda a: a["hits"][:, 1].view(np.uint32)
        tool.calls["cast_rays"] = (trace("closest"),
                                   lambda a: (prim(a) != MISS, a["hits"][:, 0].copy()))
        tool.calls["test_occlusions"] = (trace("any"), lambda a: prim(a) != MISS)
        tool.name += " (trace_into)"
    if hasattr(core, "count_hits_into"):
        def count(a, t):
            core.count_hits_into(accel, a["r8"], a["count"], t)
            return a
        tool.calls["count_intersections"] = (count, lambda a: a["count"].astype(np.int64))
    if hasattr(core, "list_hits"):
        tool.calls["list_intersections"] = (lambda a, t: core.list_hits(accel, a["r8"], t),
                                            lambda r: np.asarray(r[0]).astype(np.int64))
    if hasattr(core, "closest_points_into"):
        def closest(a, t):
            core.closest_points_into(accel, a["p"], a["out"], a["prim"], a["uv"], "auto", t)
            return a
        tool.calls["compute_closest_points"] = (closest, lambda a: a["out"].copy())
        # The binding under compute_distance too: the distance is the Python call's own work.
        tool.calls["compute_distance"] = (
            closest, lambda a: np.linalg.norm(a["out"] - a["p"], axis=1).astype(np.float32))
    return tool


def _face_normals(inputs: Inputs) -> np.ndarray:
    tri = inputs.vertices[inputs.faces]
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    length = np.linalg.norm(n, axis=1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.ascontiguousarray(np.where(length > 0, n / length, 0).astype(np.float32))


def embreex_tool(inputs: Inputs) -> Tool | str:
    import trimesh
    mesh = trimesh.Trimesh(vertices=inputs.vertices.astype(np.float64), faces=inputs.faces,
                           process=False)
    engine = type(mesh.ray).__module__.split(".")[-1]
    if "embree" not in engine:  # trimesh's own engine tests triangles in numpy: no BVH peer
        return f"its ray engine is {engine}, not embreex"
    import embreex
    tool = Tool(f"embreex {getattr(embreex, '__version__', '')} (trimesh {trimesh.__version__})",
                "single")
    tool.prepared = {k: (r[:, 0:3].astype(np.float64), r[:, 3:6].astype(np.float64))
                     for k, r in inputs.rays.items()}
    ray = mesh.ray
    tool.calls["cast_rays"] = (lambda a, t: ray.intersects_first(*a), lambda r: (r >= 0, None))
    tool.calls["test_occlusions"] = (lambda a, t: ray.intersects_any(*a),
                                     lambda r: np.asarray(r, bool))
    tool.calls["list_intersections"] = (
        lambda a, t: (len(a[0]), ray.intersects_location(*a, multiple_hits=True)),
        lambda r: np.bincount(r[1][1], minlength=r[0]).astype(np.int64))
    return tool


def fcpw_tool(inputs: Inputs) -> Tool:
    import fcpw
    scene = fcpw.scene_3D()
    scene.set_object_count(1)
    scene.set_object_vertices(np.asfortranarray(inputs.vertices), 0)
    scene.set_object_triangles(np.asfortranarray(inputs.faces.astype(np.int32)), 0)
    scene.build(fcpw.aggregate_type.bvh_surface_area, True)
    version = _version("fcpw")
    tool = Tool(f"fcpw {version}", "pinned",
                note="no thread knob (each batch call starts hardware_concurrency threads): the "
                "1-thread rows pin it to one core; its interaction lists are read after timing; "
                "test_occlusions is has_line_of_sight to a point beyond the mesh")
    lo, hi = inputs.vertices.min(axis=0), inputs.vertices.max(axis=0)
    centre, diag = (lo + hi) / 2, float(np.linalg.norm(hi - lo))
    for k, r in inputs.rays.items():
        o, d = r[:, 0:3], r[:, 3:6]
        length = np.linalg.norm(d, axis=1)
        # A ray to infinity as a segment that ends beyond the mesh, for has_line_of_sight.
        far = (np.linalg.norm(o - centre, axis=1) + 2 * diag)[:, None]
        with np.errstate(invalid="ignore", divide="ignore"):
            end = (o + d / length[:, None] * far).astype(np.float32)
        tool.prepared[k] = {"o": np.asfortranarray(o), "d": np.asfortranarray(d),
                            "bounds": np.full(len(r), np.inf, np.float32), "length": length,
                            # its numpy overload of has_line_of_sight writes its result into a
                            # copy, so the list overload, on lists made before timing
                            "from": fcpw.float_3D_list(list(np.ascontiguousarray(o))),
                            "to": fcpw.float_3D_list(list(end))}
    tool.prepared["points"] = (np.asfortranarray(inputs.points),
                               np.full(len(inputs.points), np.inf, np.float32))

    def intersect(a, t):
        out = fcpw.interaction_3D_list()
        scene.intersect(a["o"], a["d"], a["bounds"], out)
        return out, a["length"]

    def cast_answer(result):
        out, length = result  # fcpw's d is the distance: t times the direction's length
        prim = np.fromiter((i.primitive_index for i in out), np.int64, len(out))
        d = np.fromiter((i.d for i in out), np.float64, len(out)) / length
        return prim >= 0, np.where(prim >= 0, d, np.inf).astype(np.float32)

    def line_of_sight(a, t):
        # intersect(..., check_for_occlusion=True) fills no per-ray result in the batch call.
        sight = fcpw.uint32_list()
        scene.has_line_of_sight(a["from"], a["to"], sight)
        return sight

    def closest(a, t):
        out = fcpw.interaction_3D_list()
        scene.find_closest_points(*a, out)
        return out

    tool.calls["cast_rays"] = (intersect, cast_answer)
    tool.calls["test_occlusions"] = (line_of_sight,
                                     lambda sight: np.fromiter(sight, np.int64, len(sight)) == 0)
    tool.calls["compute_closest_points"] = (
        closest, lambda out: np.array([i.p for i in out], np.float32).reshape(-1, 3))
    # fcpw's distance is a field of the same closest-point call.
    distance = lambda out: np.fromiter((i.d for i in out), np.float64, len(out))
    tool.calls["compute_distance"] = (closest, lambda out: distance(out).astype(np.float32))
    return tool


def mitsuba_tool(inputs: Inputs) -> Tool | str:
    import drjit as dr
    import mitsuba as mi
    try:
        mi.set_variant("llvm_ad_rgb")
    except (ImportError, AttributeError, RuntimeError) as e:
        return f"its llvm variant is unavailable ({e}); the scalar variant traces one ray per call"
    mesh = mi.Mesh("bench", len(inputs.vertices), len(inputs.faces))
    params = mi.traverse(mesh)
    params["vertex_positions"] = mi.Float(np.ascontiguousarray(inputs.vertices).ravel())
    params["faces"] = mi.UInt32(np.ascontiguousarray(inputs.faces.astype(np.uint32)).ravel())
    params.update()
    scene = mi.load_dict({"type": "scene", "mesh": mesh})
    tool = Tool(f"mitsuba {mi.__version__} {mi.variant()}", "threads",
                note="threads by drjit.set_thread_count; the results evaluated and waited for "
                "(drjit.sync_thread) in the timed call")
    for k, r in inputs.rays.items():
        ray = mi.Ray3f(o=mi.Point3f(*(np.ascontiguousarray(r[:, i]) for i in range(3))),
                       d=mi.Vector3f(*(np.ascontiguousarray(r[:, i]) for i in range(3, 6))))
        dr.eval(ray)
        tool.prepared[k] = ray

    def cast(ray, t):
        dr.set_thread_count(t)
        si = scene.ray_intersect(ray)
        dr.eval(si.t, si.prim_index, si.n)
        dr.sync_thread()  # the LLVM backend runs kernels asynchronously: wait for the results
        return si

    def occluded(ray, t):
        dr.set_thread_count(t)
        hit = scene.ray_test(ray)
        dr.eval(hit)
        dr.sync_thread()
        return hit

    tool.calls["cast_rays"] = (cast, lambda si: (np.isfinite(np.array(si.t)),
                                                 np.array(si.t, np.float32)))
    tool.calls["test_occlusions"] = (occluded, lambda h: np.array(h, bool))
    return tool


def warp_tool(inputs: Inputs) -> Tool:
    from . import _peer_warp
    return _peer_warp.tool(inputs)


def _version(dist: str) -> str:
    from importlib import metadata
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return "?"


#: The peers in table order: id -> maker (an id is what --tools names).
PEERS: dict[str, Callable[[Inputs], Tool | str]] = {
    "open3d": open3d_tool, "embreex": embreex_tool, "fcpw": fcpw_tool, "warp": warp_tool,
    "mitsuba": mitsuba_tool,
}
#: The Python package each peer needs (when it is missing, the peer is left out).
PEER_MODULES = {"open3d": "open3d", "embreex": "embreex", "fcpw": "fcpw", "warp": "warp",
                "mitsuba": "mitsuba"}


def make_peers(inputs: Inputs, wanted: list[str]) -> tuple[dict[str, Tool], dict[str, str]]:
    """The peers of `wanted` that are installed and set up on this scene, and the reason each of
    the others is left out."""
    import importlib.util
    tools, left_out = {}, {}
    for pid in wanted:
        if importlib.util.find_spec(PEER_MODULES[pid]) is None:
            left_out[pid] = f"{PEER_MODULES[pid]} is not installed"
            continue
        try:
            made = PEERS[pid](inputs)
        except Exception as e:  # a peer that cannot load this mesh is reported, not fatal
            made = f"set-up failed: {type(e).__name__}: {e}"
        if isinstance(made, str):
            left_out[pid] = made
        else:
            tools[pid] = made
    for pid, why in left_out.items():
        print(f"peers: {pid} left out ({why})", file=sys.stderr)
    return tools, left_out
