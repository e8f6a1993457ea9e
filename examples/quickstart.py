#!/usr/bin/env python3
"""raycode from Python in a page: a scene, its BVH, rays in numpy, hits and counters out.

    make python                      # or: pip install .
    .venv/bin/python examples/quickstart.py [SCENE]

SCENE is any file assimp reads (.obj, .ply, .glb, ..., .gz too) or proc:NAME[:SIZE]; the default
is the procedural atrium. Writes quickstart.png (depth) when Pillow is installed.
"""
import sys
import time

import numpy as np

import raycode

spec = sys.argv[1] if len(sys.argv) > 1 else "proc:atrium"
scene = raycode.Scene.load(spec)
print(scene, "bounds", scene.bounds.tolist())

accel = raycode.build(scene, builder="sah")
print(f"SAH BVH: {accel.nodes} nodes, depth {accel.depth}, SAH cost {accel.sah_cost:.1f}, "
      f"{accel.build_ms:.0f} ms, {accel.auto_method} layout "
      f"{accel.layout_bytes[accel.auto_method] / 2**20:.1f} MiB (other methods' are made on first use)")

# Rays are (N, 8) float32: ox oy oz tmin dx dy dz tmax. The CLI's generators are here too.
width, height = 640, 480
rays = raycode.primary_rays(scene, width=width, height=height)
accel.trace(rays, method="raycode-geo")  # warm-up: oneTBB starts its threads
t0 = time.perf_counter()
hits = accel.trace(rays, method="raycode-geo")  # dict of t, prim, u, v (numpy arrays)
seconds = time.perf_counter() - t0
hit = hits["prim"] != raycode.MISS
print(f"{len(rays)} primary rays: {hit.mean():.1%} hit, {len(rays) / seconds / 1e6:.1f} Mrays/s")

# Any numpy rays work: origins and directions (N, 3), any real dtype, tmin / tmax optional.
centre = scene.bounds.mean(axis=0)
directions = np.random.default_rng(0).normal(size=(1000, 3))
directions /= np.linalg.norm(directions, axis=1, keepdims=True)
reach = 0.25 * float(np.linalg.norm(scene.bounds[1] - scene.bounds[0]))
occluded = accel.trace(origins=np.tile(centre, (1000, 1)), directions=directions, tmax=reach,
                       mode="any")
print(f"{(occluded['prim'] != raycode.MISS).mean():.1%} of 1000 directions from the centre meet "
      f"a surface within {reach:.1f}")

# The per-ray counters of the counting build, for comparing traversal methods.
for method in ("stack-dist", "raycode-geo", "dist-trail"):
    c = accel.trace(rays, method=method, count=True)
    print(f"{method:<12} box tests/ray {c['box_tests'].mean():6.1f}  nodes/ray {c['node_visits'].mean():6.1f}")

# Open3D's RaycastingScene calls, for code moving over: rays (..., 6), Open3D's result keys.
o3d_rays = rays[:, [0, 1, 2, 4, 5, 6]].reshape(height, width, 6)
ans = accel.cast_rays(o3d_rays)
print("cast_rays:", {k: (v.shape, str(v.dtype)) for k, v in ans.items()})

try:
    from PIL import Image
except ImportError:
    pass
else:
    depth = ans["t_hit"]
    finite = np.isfinite(depth)
    img = np.zeros(depth.shape, np.uint8)
    if finite.any():
        d = depth[finite]
        img[finite] = (255 * (1 - (d - d.min()) / max(float(np.ptp(d)), 1e-9))).astype(np.uint8)
    Image.fromarray(img).save("quickstart.png")
    print("depth image: quickstart.png")
