#!/usr/bin/env python3
"""Figures of the Python module (docs/python.md): its overhead against the C++ tracer, and its
rays/s against Open3D's RaycastingScene and trimesh (+ embreex) on the same rays.

  .venv/bin/python scripts/python_bench.py --raycode-bin build/release/bin/raycode \
      --out bench/results/python-YYYYMMDD

Overhead: accel.trace from Python on 1M rays (the best of K calls) against (a) the library's
trace() called once on the same array in the same process (_raycode.trace_unchunked), in
alternating rounds, and (b) `raycode trace --repeat K` (the best of K timed runs, after a
warm-up) on the same rays file, in interleaved rounds; the overhead is the ratio of the medians
(and of the minima) over the rounds, minus one. --pic-bin also times a CLI whose library is
position-independent against the plain one. Peers: the best of K calls of each tracer on the
same primary rays, on 1 thread and on all. Writes results.json and results.md (with the machine
and the load average) to --out.
"""
import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import raycode

ROOT = Path(__file__).resolve().parents[1]
SPONZA = ROOT.parent / "shared" / "scenes" / "dabrovic_sponza.obj.gz"


def machine():
    model = "unknown"
    try:
        for line in subprocess.run(["lscpu"], capture_output=True, text=True).stdout.splitlines():
            if line.startswith("Model name:"):
                model = line.split(":", 1)[1].strip()
    except OSError:
        pass
    mem = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2**30
    return {"cpu": model, "cores": os.cpu_count(), "memory_gib": round(mem, 1),
            "python": platform.python_version(), "numpy": np.__version__}


def fmt_load(load):
    return ", ".join(f"{x:.2f}" for x in load)


def best_of(k, f):
    f()  # warm-up
    best = float("inf")
    for _ in range(k):
        t0 = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - t0)
    return best


def cli_seconds(binary, scene, rays_file, method, threads, repeat, workdir):
    stats = Path(workdir) / "stats.json"
    subprocess.run([binary, "trace", "--scene", scene, "--rays", rays_file, "--method", method,
                    "--threads", str(threads), "--repeat", str(repeat), "--stats", stats],
                   check=True, capture_output=True, env={**os.environ, "RAYCODE_CACHE": "off"})
    return json.loads(stats.read_text())["seconds"]


def overhead(args, scene_spec, scene, accel, workdir):
    rays = raycode.primary_rays(scene, width=1000, height=1000)
    rays_file = Path(workdir) / "rays_1m.npy"
    np.save(rays_file, rays)
    rows = []
    if args.pic_bin:  # the same CLI with a position-independent library, interleaved
        for threads in args.threads:
            plain, pic = [], []
            for _ in range(args.rounds):
                plain.append(cli_seconds(args.raycode_bin, scene_spec, rays_file, args.method,
                                         threads, args.repeat, workdir))
                pic.append(cli_seconds(args.pic_bin, scene_spec, rays_file, args.method, threads,
                                       args.repeat, workdir))
            c, p = statistics.median(plain), statistics.median(pic)
            rows.append({"kind": "pic", "threads": threads, "rays": len(rays), "method": args.method,
                         "cpp_seconds": plain, "pic_seconds": pic, "cpp_median": c, "pic_median": p,
                         "overhead_percent": 100.0 * (p / c - 1.0)})
            print(f"PIC {threads} threads: {c * 1e3:.1f} ms vs {p * 1e3:.1f} ms, "
                  f"{rows[-1]['overhead_percent']:+.2f}%", flush=True)
    hits = np.empty((len(rays), 4), np.float32)
    for threads in args.threads:
        # In one process, alternating: accel.trace against the library's trace() on the same
        # array in one call (what `raycode trace` times), so both see the same machine load.
        cpp, py = [], []
        for k in range(3 * args.rounds):
            bare = lambda: raycode._raycode.trace_unchunked(accel._core, rays, hits, args.method, threads)
            wrapped = lambda: accel.trace(rays, method=args.method, threads=threads)
            for f, out in ((bare, cpp), (wrapped, py)) if k % 2 == 0 else ((wrapped, py), (bare, cpp)):
                out.append(best_of(args.repeat, f))
        rows.append(row("in-process", threads, len(rays), args.method, cpp, py))
        # Against the CLI itself: `raycode trace --repeat` and accel.trace in interleaved rounds.
        cpp, py = [], []
        for _ in range(args.rounds):
            cpp.append(cli_seconds(args.raycode_bin, scene_spec, rays_file, args.method, threads,
                                   args.repeat, workdir))
            py.append(best_of(args.repeat, lambda: accel.trace(rays, method=args.method,
                                                               threads=threads)))
        rows.append(row("cli", threads, len(rays), args.method, cpp, py))
    return rows


def row(kind, threads, rays, method, cpp, py):
    c, p = statistics.median(cpp), statistics.median(py)
    r = {"kind": kind, "threads": threads, "rays": rays, "method": method, "cpp_seconds": cpp,
         "python_seconds": py, "cpp_median": c, "python_median": p, "cpp_min": min(cpp),
         "python_min": min(py), "overhead_percent": 100.0 * (p / c - 1.0),
         "overhead_percent_min": 100.0 * (min(py) / min(cpp) - 1.0)}
    print(f"overhead ({kind}) {threads} threads: C++ {c * 1e3:.1f} ms, Python {p * 1e3:.1f} ms, "
          f"{r['overhead_percent']:+.2f}% (of the minima {r['overhead_percent_min']:+.2f}%)", flush=True)
    return r


def peers(args, scene, accel):
    rays = raycode.primary_rays(scene, width=640, height=480)
    r6 = np.ascontiguousarray(rays[:, [0, 1, 2, 4, 5, 6]])
    n = len(rays)
    rows = []

    def add(tracer, threads, seconds, hits):
        rows.append({"tracer": tracer, "threads": threads, "rays": n, "seconds": seconds,
                     "mrays_per_s": n / seconds * 1e-6, "hits": int(hits)})
        print(f"{tracer:<34} {threads:>4} threads  {n / seconds * 1e-6:7.2f} Mrays/s", flush=True)

    for threads in args.threads:
        for method in ("raycode-geo", "stack-dist"):
            h = accel.trace(rays, method=method, threads=threads)
            add(f"raycode {method} (trace)", threads,
                best_of(args.repeat, lambda: accel.trace(rays, method=method, threads=threads)),
                (h["prim"] != raycode.MISS).sum())
        h = accel.cast_rays(r6, nthreads=threads)
        add("raycode raycode-geo (cast_rays)", threads,
            best_of(args.repeat, lambda: accel.cast_rays(r6, nthreads=threads)),
            (h["primitive_ids"] != raycode.MISS).sum())
    try:
        import open3d as o3d
    except ImportError as e:
        print(f"open3d: not available ({e})")
    else:
        tris = scene.triangles
        mesh = o3d.t.geometry.TriangleMesh()
        mesh.vertex.positions = o3d.core.Tensor(np.ascontiguousarray(tris.reshape(-1, 3)))
        mesh.triangle.indices = o3d.core.Tensor(np.arange(3 * len(tris), dtype=np.uint32).reshape(-1, 3))
        rs = o3d.t.geometry.RaycastingScene()
        rs.add_triangles(mesh)
        t = o3d.core.Tensor(r6)
        for threads in args.threads:
            h = rs.cast_rays(t, nthreads=threads)["primitive_ids"].numpy()
            add(f"open3d {o3d.__version__} cast_rays", threads,
                best_of(args.repeat, lambda: rs.cast_rays(t, nthreads=threads)),
                (h != raycode.MISS).sum())
    try:
        import trimesh
    except ImportError as e:
        print(f"trimesh: not available ({e})")
    else:
        tris = scene.triangles.astype(np.float64)
        mesh = trimesh.Trimesh(vertices=tris.reshape(-1, 3), faces=np.arange(3 * len(tris)).reshape(-1, 3),
                               process=False)
        engine = type(mesh.ray).__module__
        sub = slice(None) if "embree" in engine else slice(0, n, 16)
        o, d = r6[sub, 0:3].astype(np.float64), r6[sub, 3:6].astype(np.float64)
        h = mesh.ray.intersects_first(o, d)
        seconds = best_of(max(1, args.repeat // 2), lambda: mesh.ray.intersects_first(o, d))
        seconds *= n / len(o)
        # embreex traces on one thread: trimesh has no thread option.
        add(f"trimesh {trimesh.__version__} intersects_first ({engine.split('.')[-1]})", 1, seconds,
            (h >= 0).sum() * n / len(o))
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--raycode-bin", default=str(ROOT / "build/release/bin/raycode"))
    ap.add_argument("--scene", default=str(SPONZA) if SPONZA.is_file() else "proc:atrium")
    ap.add_argument("--method", default="raycode-geo")
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 0], help="0 = all cores")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--skip-overhead", action="store_true")
    ap.add_argument("--pic-bin", help="a raycode CLI whose library is position-independent "
                    "(a RAYCODE_PYTHON=ON build), timed against --raycode-bin")
    args = ap.parse_args()
    scene = raycode.Scene.load(args.scene)
    accel = raycode.build(scene, "sah")
    result = {"machine": machine(), "load_average_at_start": os.getloadavg(), "scene": args.scene, "triangles": scene.triangle_count,
              "builder": "sah", "repeat": args.repeat, "rounds": args.rounds,
              "threads_all": os.cpu_count()}
    with tempfile.TemporaryDirectory() as workdir:
        if not args.skip_overhead:
            result["overhead"] = overhead(args, args.scene, scene, accel, workdir)
    result["peers"] = peers(args, scene, accel)
    result["load_average_at_end"] = os.getloadavg()
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "results.json").write_text(json.dumps(result, indent=2) + "\n")
    m = result["machine"]
    lines = [f"# Python module figures ({Path(args.scene).name}, {scene.triangle_count} triangles, SAH)", "",
             f"Machine: {m['cpu']}, {m['cores']} cores, {m['memory_gib']} GiB; Python {m['python']}, "
             f"numpy {m['numpy']}. Threads 0 = all ({os.cpu_count()}). Load average (1, 5, 15 min) "
             f"at the start {fmt_load(result['load_average_at_start'])}, at the end "
             f"{fmt_load(result['load_average_at_end'])} (other jobs on the machine).", ""]
    if "overhead" in result:
        lines += [f"## Python overhead (1M primary rays, {args.method}; best-of-{args.repeat} "
                  "runs in interleaved rounds: the medians, and the minima)", "",
                  "in-process: accel.trace against the library's trace() called once on the same "
                  f"array ({3 * args.rounds} rounds); cli: against `raycode trace --repeat "
                  f"{args.repeat}` ({args.rounds} rounds).", "",
                  "| against | threads | C++ ms | Python ms | overhead (medians) | overhead (minima) |",
                  "|---|---|---|---|---|---|"]
        for r in result["overhead"]:
            if r["kind"] in ("in-process", "cli"):
                lines.append(f"| {r['kind']} | {r['threads']} | {r['cpp_median'] * 1e3:.1f} | "
                             f"{r['python_median'] * 1e3:.1f} | {r['overhead_percent']:+.2f}% | "
                             f"{r['overhead_percent_min']:+.2f}% |")
        lines.append("")
        pic = [r for r in result["overhead"] if r["kind"] == "pic"]
        if pic:
            lines += ["Position-independent library (the module's) against the plain one, both through "
                      "`raycode trace`, same rays and rounds:", "",
                      "| threads | plain ms | PIC ms | difference |", "|---|---|---|---|"]
            for r in pic:
                lines.append(f"| {r['threads']} | {r['cpp_median'] * 1e3:.1f} | {r['pic_median'] * 1e3:.1f} "
                             f"| {r['overhead_percent']:+.2f}% |")
            lines.append("")
    lines += [f"## rays/s on the same 640×480 primary rays (best of {args.repeat})", "",
              "| tracer | threads | Mrays/s | hits |", "|---|---|---|---|"]
    for r in result["peers"]:
        lines.append(f"| {r['tracer']} | {r['threads']} | {r['mrays_per_s']:.2f} | {r['hits']} |")
    (args.out / "results.md").write_text("\n".join(lines) + "\n")
    print((args.out / "results.md").read_text())


if __name__ == "__main__":
    sys.exit(main())
