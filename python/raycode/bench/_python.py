"""The `python` mode: the Python module against Open3D's RaycastingScene and trimesh (with
embreex) on the same primary rays, in one process. A configuration is one tracer on one thread
count; round r times every configuration once (the best of --repeat calls after a warm-up), in
the order rotated by r, so that all series pair by round. The library's own trace() called once
on the same array (_raycode.trace_unchunked) is a tracer too: accel.trace over it is the
module's overhead."""
from __future__ import annotations

import os
import sys
import time
from pathlib import Path
from typing import Callable

from . import _record
from ._record import Series, rotated

Tracer = Callable[[int], object]  # threads -> result


def add_arguments(p) -> None:
    p.add_argument("--scene", required=True, help="a scene file or proc:NAME[:SIZE]")
    p.add_argument("--width", type=int, default=640)
    p.add_argument("--height", type=int, default=480)
    p.add_argument("--threads-list", default="1,all", help="comma-separated; all = every core")
    p.add_argument("--repeat", type=int, default=3, help="timed calls per sample, the best counts")
    p.add_argument("--method", default="auto", help="raycode's method (default auto: docs/methods.md)")
    p.add_argument("--no-peers", action="store_true", help="raycode's tracers only")


def best_of(k: int, f: Callable[[], object]) -> float:
    f()  # warm-up: first-touch of the output arrays and the peers' lazy set-up
    best = float("inf")
    for _ in range(k):
        t0 = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - t0)
    return best


def tracers(args, raycode, scene, accel, rays) -> dict[str, tuple[Tracer, bool]]:
    """label -> (trace on n threads, whether it takes a thread count). trimesh has none: it
    runs on one thread only."""
    import numpy as np
    m = args.method
    r6 = np.ascontiguousarray(rays[:, [0, 1, 2, 4, 5, 6]])
    hits = np.empty((len(rays), 4), np.float32)
    out: dict[str, tuple[Tracer, bool]] = {
        f"raycode {m} (trace)": (lambda t: accel.trace(rays, method=m, threads=t), True),
        f"raycode {m} (library trace, no wrapper)":
            (lambda t: raycode._raycode.trace_unchunked(accel._core, rays, hits, m, t), True),
        f"raycode {m} (cast_rays)": (lambda t: accel.cast_rays(r6, nthreads=t), True),
    }
    if m != "stack-dist":
        out["raycode stack-dist (trace)"] = (
            lambda t: accel.trace(rays, method="stack-dist", threads=t), True)
    if args.no_peers:
        return out
    try:
        import open3d as o3d
    except ImportError as e:
        print(f"open3d: not available ({e})", file=sys.stderr)
    else:
        tris = scene.triangles
        mesh = o3d.t.geometry.TriangleMesh()
        mesh.vertex.positions = o3d.core.Tensor(np.ascontiguousarray(tris.reshape(-1, 3)))
        mesh.triangle.indices = o3d.core.Tensor(
            np.arange(3 * len(tris), dtype=np.uint32).reshape(-1, 3))
        rs = o3d.t.geometry.RaycastingScene()
        rs.add_triangles(mesh)
        t6 = o3d.core.Tensor(r6)
        out[f"open3d {o3d.__version__} cast_rays"] = (lambda t: rs.cast_rays(t6, nthreads=t), True)
    try:
        import trimesh
    except ImportError as e:
        print(f"trimesh: not available ({e})", file=sys.stderr)
    else:
        tris = scene.triangles.astype(np.float64)
        tm = trimesh.Trimesh(vertices=tris.reshape(-1, 3),
                             faces=np.arange(3 * len(tris)).reshape(-1, 3), process=False)
        engine = type(tm.ray).__module__.split(".")[-1]
        if "embree" not in engine:  # trimesh's own engine tests triangles in numpy: no BVH peer
            print(f"trimesh: left out (its ray engine is {engine}, not embreex)", file=sys.stderr)
        else:
            o, d = r6[:, 0:3].astype(np.float64), r6[:, 3:6].astype(np.float64)
            out[f"trimesh {trimesh.__version__} intersects_first ({engine})"] = (
                lambda t: tm.ray.intersects_first(o, d), False)
    return out


def main(args) -> dict:
    import raycode  # the compiled extension: this mode times it
    scene = raycode.Scene.load(args.scene)
    accel = raycode.build(scene, "sah", methods=raycode.METHODS)  # every layout before timing
    rays = raycode.primary_rays(scene, width=args.width, height=args.height)
    threads = [(os.cpu_count() or 1) if t == "all" else int(t)
               for t in args.threads_list.split(",")]
    tr = tracers(args, raycode, scene, accel, rays)
    configs = [(label, t) for label, (_, threaded) in tr.items() for t in threads
               if threaded or t == 1]
    settings = {k: v for k, v in vars(args).items() if k not in ("out", "commit")}
    settings["baseline"] = args.baseline or f"raycode {args.method} (trace)"
    settings["threads"] = threads
    # The commit of the checkout the extension was built in, when it is in one.
    ext_dir = Path(raycode._raycode.__file__).resolve().parent
    run = _record.new_run("python", args.name, settings, args.commit or _record.git_commit(ext_dir))
    series = Series()
    for r in range(args.rounds):
        order = rotated(configs, r)
        run["rounds"].append({"order": [f"{label} {t}T" for label, t in order]})
        print(f"round {r + 1}/{args.rounds}", file=sys.stderr, flush=True)
        for label, t in order:
            f = tr[label][0]
            key = {"binary": "python", "scene": args.scene, "builder": "sah", "isa": "auto",
                   "kind": "primary", "threads": t, "method": label}
            series.add(r, key, best_of(args.repeat, lambda: f(t)), rays=len(rays),
                       triangles=scene.triangle_count)
    series.check_complete(args.rounds)
    run["series"] = series.as_list()
    return run
