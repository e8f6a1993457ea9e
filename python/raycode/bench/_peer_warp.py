"""warp-lang on the CPU as a peer of the `peers` mode: its BVH queries (wp.Mesh with
mesh_query_ray, mesh_query_ray_anyhit, mesh_query_ray_count_intersections, mesh_query_point_*)
in kernels launched on device "cpu". Warp runs a CPU launch on one thread, so its rows are at 1
thread only. This module imports warp, so the driver imports it only when warp is installed."""
from __future__ import annotations

import numpy as np
import warp as wp

from ._peer_tools import Inputs, Tool

wp.config.log_level = wp.LOG_WARNING  # no banner or per-module load lines on stdout
#: The bound of every query: the mesh's own rays and points never reach it.
FAR = 1.0e30


@wp.kernel
def _cast(mesh: wp.uint64, o: wp.array(dtype=wp.vec3), d: wp.array(dtype=wp.vec3),
          t_out: wp.array(dtype=float), face_out: wp.array(dtype=int)):
    i = wp.tid()
    q = wp.mesh_query_ray(mesh, o[i], d[i], FAR)
    if q.result:
        t_out[i] = q.t
        face_out[i] = q.face
    else:
        t_out[i] = wp.inf
        face_out[i] = -1


@wp.kernel
def _occluded(mesh: wp.uint64, o: wp.array(dtype=wp.vec3), d: wp.array(dtype=wp.vec3),
              out: wp.array(dtype=int)):
    i = wp.tid()
    out[i] = wp.where(wp.mesh_query_ray_anyhit(mesh, o[i], d[i], FAR), 1, 0)


@wp.kernel
def _count(mesh: wp.uint64, o: wp.array(dtype=wp.vec3), d: wp.array(dtype=wp.vec3),
           out: wp.array(dtype=int)):
    i = wp.tid()
    out[i] = wp.mesh_query_ray_count_intersections(mesh, o[i], d[i])


@wp.kernel
def _closest(mesh: wp.uint64, p: wp.array(dtype=wp.vec3), out: wp.array(dtype=wp.vec3)):
    i = wp.tid()
    q = wp.mesh_query_point_no_sign(mesh, p[i], FAR)
    out[i] = wp.mesh_eval_position(mesh, q.face, q.u, q.v)


@wp.kernel
def _distance(mesh: wp.uint64, p: wp.array(dtype=wp.vec3), out: wp.array(dtype=float)):
    i = wp.tid()
    q = wp.mesh_query_point_no_sign(mesh, p[i], FAR)
    out[i] = wp.length(wp.mesh_eval_position(mesh, q.face, q.u, q.v) - p[i])


@wp.kernel
def _signed(mesh: wp.uint64, p: wp.array(dtype=wp.vec3), out: wp.array(dtype=float)):
    # The parity of one ray's crossings gives the sign, as Open3D's compute_signed_distance with
    # nsamples=1 does.
    i = wp.tid()
    q = wp.mesh_query_point_sign_parity(mesh, p[i], FAR)
    out[i] = q.sign * wp.length(wp.mesh_eval_position(mesh, q.face, q.u, q.v) - p[i])


def tool(inputs: Inputs) -> Tool:
    dev = "cpu"
    vec = lambda a: wp.array(np.ascontiguousarray(a), dtype=wp.vec3, device=dev)
    mesh = wp.Mesh(points=vec(inputs.vertices),
                   indices=wp.array(inputs.faces.astype(np.int32).ravel(), dtype=int, device=dev))
    t = Tool(f"warp {wp.__version__} (cpu)", "single",
             note="a CPU launch runs on one thread; outputs allocated before timing")
    for k, r in inputs.rays.items():
        n = len(r)
        t.prepared[k] = {"o": vec(r[:, 0:3]), "d": vec(r[:, 3:6]), "n": n,
                         "t": wp.empty(n, dtype=float, device=dev),
                         "face": wp.empty(n, dtype=int, device=dev),
                         "flag": wp.empty(n, dtype=int, device=dev)}
    m = len(inputs.points)
    t.prepared["points"] = {"p": vec(inputs.points), "n": m,
                            "pt": wp.empty(m, dtype=wp.vec3, device=dev),
                            "f": wp.empty(m, dtype=float, device=dev)}

    def launch(kernel, inputs_of, out_key):
        def run(a, threads):
            wp.launch(kernel, dim=a["n"], inputs=[mesh.id, *inputs_of(a), a[out_key]], device=dev)
            wp.synchronize_device(dev)
            return a
        return run

    rays = lambda a: (a["o"], a["d"])
    pts = lambda a: (a["p"],)

    def cast(a, threads):
        wp.launch(_cast, dim=a["n"], inputs=[mesh.id, a["o"], a["d"], a["t"], a["face"]],
                  device=dev)
        wp.synchronize_device(dev)
        return a

    t.calls["cast_rays"] = (cast, lambda a: (a["face"].numpy() >= 0, a["t"].numpy().copy()))
    t.calls["test_occlusions"] = (launch(_occluded, rays, "flag"),
                                  lambda a: a["flag"].numpy().astype(bool))
    t.calls["count_intersections"] = (launch(_count, rays, "flag"),
                                      lambda a: a["flag"].numpy().astype(np.int64))
    t.calls["compute_closest_points"] = (launch(_closest, pts, "pt"),
                                         lambda a: a["pt"].numpy().copy())
    t.calls["compute_distance"] = (launch(_distance, pts, "f"), lambda a: a["f"].numpy().copy())
    t.calls["compute_signed_distance"] = (launch(_signed, pts, "f"),
                                          lambda a: a["f"].numpy().copy())
    t.mesh = mesh  # the mesh lives as long as the tool
    return t
