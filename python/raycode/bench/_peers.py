"""The `peers` mode: raycode's Open3D-style calls against the tools Python users know (Open3D,
embreex through trimesh, fcpw, warp-lang on the CPU, Mitsuba's llvm variant), in one process,
on the same mesh, rays and points.

Per scene: the indexed mesh, the ray sets of raycode.generate_rays (primary and diffuse by
default) and query points uniform in the scene's box (one numpy Generator seeded by --seed)
are made once and converted once per tool. A configuration is one tool, call, input set and
thread count. Before the rounds, every tool runs every call once (the warm-up: lazy set-up, JIT
compiles, first touch) and its answers are checked against the reference tool's (Open3D when it
is installed): a benchmark of different answers compares nothing. Then round r times every
configuration once (the best of --repeat calls), in the order rotated by r, so sample r of all
series of a scene ran within the same few seconds and their ratios pair by round.

The row "raycode C++ call" is the binding under raycode's Python call on arrays packed before
timing; the Python call over it is the module's overhead. docs/bench.md is the manual."""
from __future__ import annotations

import contextlib
import gc
import os
import sys
import time
from pathlib import Path

import numpy as np

from .._ratio import paired_ratio
from . import _record
from ._peer_tools import CALLS, PEERS, POINT_CALLS, Inputs, Tool, make_peers
from ._record import Series, rotated

#: The scenes of a run without --scene: the three benchmark scenes of shared/scenes and one
#: procedural scene (one no tuning has seen).
SHARED = ("dabrovic_sponza.obj.gz", "conference.obj.gz", "stanford_dragon_vrip.ply.gz")
PROCEDURAL = "proc:spheres:200000"
RAYCODE, CORE = "raycode", "raycode-core"
#: The share of queries on which a tool may differ from the reference and still agree: hit or
#: miss decided differently on edges and grazing rays (watertight test against Embree's), hit
#: counts on shared edges, distances to float rounding.
AGREE = {"cast_rays": 1e-3, "test_occlusions": 1e-3, "count_intersections": 1e-2,
         "list_intersections": 1e-2, "compute_closest_points": 1e-3, "compute_distance": 1e-3,
         "compute_signed_distance": 1e-3}
#: A distance agrees within this share of the scene's diagonal.
DIST_TOL = 1e-5


def add_arguments(p) -> None:
    p.add_argument("--scene", action="append",
                   help="a scene file or proc:NAME[:SIZE] (repeat for more; default: Sponza, "
                   f"Conference and the Dragon from --scenes-dir, and {PROCEDURAL})")
    p.add_argument("--scenes-dir", type=Path, help="where the default scenes are "
                   "($RAYCODE_SHARED_SCENES, else ../shared/scenes of the checkout)")
    p.add_argument("--width", type=int, default=320, help="rays per set: width x height (320)")
    p.add_argument("--height", type=int, default=240)
    p.add_argument("--ray-sets", default="primary,diffuse", help="raycode.generate_rays kinds")
    p.add_argument("--points", type=int, default=20000, help="query points per scene (20000)")
    p.add_argument("--threads-list", default="1,2", help="comma-separated thread counts (1,2)")
    p.add_argument("--repeat", type=int, default=1, help="timed calls per sample, the best counts")
    p.add_argument("--seed", type=int, default=1, help="the rays' and points' seed")
    p.add_argument("--tools", default=",".join(PEERS),
                   help=f"peers, comma-separated (default all: {','.join(PEERS)}); raycode's "
                   "two rows always run")
    p.add_argument("--calls", default=",".join(CALLS), help="calls, comma-separated (default all)")


def default_scenes(scenes_dir: Path | None) -> list[str]:
    if scenes_dir is None:
        env = os.environ.get("RAYCODE_SHARED_SCENES")
        root = Path(__file__).resolve().parents[3]
        scenes_dir = Path(env) if env else (root.parent / "shared" / "scenes"
                                            if (root / "bench" / "results").is_dir()
                                            else Path.cwd().parent / "shared" / "scenes")
    out = []
    for name in SHARED:
        p = scenes_dir / name
        if p.is_file():
            out.append(str(p))
        else:
            print(f"peers: {p} is absent, left out", file=sys.stderr)
    return out + [PROCEDURAL]


def open3d_rays(r8: np.ndarray) -> np.ndarray:
    """(N, 6) rays traced over t in [0, inf) asking what the (N, 8) rays over [tmin, tmax] ask:
    origins moved to tmin (secondary rays start off their surface). A finite tmax has no
    Open3D counterpart in cast_rays, so it is refused."""
    if np.isfinite(r8[:, 7]).any():
        raise SystemExit("peers: a ray set with a finite tmax (Open3D's cast_rays has none)")
    r6 = np.empty((len(r8), 6), np.float32)
    r6[:, 0:3] = r8[:, 0:3] + r8[:, 3:4] * r8[:, 4:7]
    r6[:, 3:6] = r8[:, 4:7]
    return r6


def scene_inputs(raycode, spec: str, args, rng: np.random.Generator):
    """(scene, Inputs): the indexed mesh of the scene's triangles (vertices deduplicated, faces in
    load order), its ray sets and its points."""
    scene = raycode.Scene.load(spec)
    tris = scene.triangles
    vertices, inverse = np.unique(tris.reshape(-1, 3), axis=0, return_inverse=True)
    faces = inverse.reshape(-1, 3).astype(np.int32)
    accel = raycode.build(scene, methods=["auto", "stack-dist"])
    rays = {kind: open3d_rays(raycode.generate_rays(scene, kind, accel=accel, width=args.width,
                                                    height=args.height, seed=args.seed))
            for kind in args.ray_sets.split(",")}
    lo, hi = scene.bounds.astype(np.float64)
    points = rng.uniform(lo, hi, (args.points, 3)).astype(np.float32)
    return scene, Inputs(np.ascontiguousarray(vertices, np.float32), faces, rays, points)


def configs(tools: dict[str, Tool], inputs: Inputs, calls: list[str],
            threads: list[int]) -> list[tuple[str, str, str, int]]:
    """(tool id, call, input set, threads): every call of every tool on each of its input sets,
    at each thread count (a single-threaded tool at the smallest only)."""
    out = []
    for pid, tool in tools.items():
        for call in (c for c in calls if c in tool.calls):
            sets = ["points"] if call in POINT_CALLS else list(inputs.rays)
            counts = threads if tool.threading != "single" else [min(threads)]
            out += [(pid, call, key, t) for key in sets for t in counts]
    return out


def compare(call: str, ans, ref, points: np.ndarray, diag: float) -> dict:
    """How one tool's answer differs from the reference's: the share of queries that disagree
    (hit or miss, hit count, distance beyond DIST_TOL of the diagonal) and details."""
    tol = DIST_TOL * diag
    out: dict = {}
    if call == "cast_rays":
        (hit, t), (rhit, rt) = ans, ref
        bad = hit != rhit
        if t is not None and rt is not None and (hit & rhit).any():
            both = hit & rhit
            rel = np.abs(t[both] - rt[both]) / np.maximum(np.abs(rt[both]), 1e-30)
            out["t_rel_median"] = float(np.median(rel))
            out["t_rel_over_1e-4"] = float(np.mean(rel > 1e-4))
        out["hits"] = int(hit.sum())
    elif call in ("test_occlusions", "count_intersections", "list_intersections"):
        bad = np.asarray(ans) != np.asarray(ref)
    elif call == "compute_closest_points":
        d = np.linalg.norm(ans - points, axis=1)
        rd = np.linalg.norm(ref - points, axis=1)
        bad = np.abs(d - rd) > tol  # ties: equally near points on two triangles both count
    elif call == "compute_distance":
        bad = np.abs(ans - ref) > tol
    else:
        bad = np.abs(np.abs(ans) - np.abs(ref)) > tol
        away = np.abs(ref) > tol
        out["sign_disagree"] = float(np.mean((np.sign(ans) != np.sign(ref)) & away))
    out["disagree"] = float(np.mean(bad))
    out["agrees"] = out["disagree"] <= AGREE[call]
    return out


def _warm_up(tool: Tool, call: str, key: str, threads: int, failed: dict):
    """The tool's answer to the call, or None when the call fails (then it is dropped from the
    tool and the reason kept in `failed`: a call a module names but cannot run yet, say)."""
    t = threads if tool.threading != "single" else 1
    try:
        with contextlib.redirect_stdout(sys.stderr):  # a peer's banners off the table
            return tool.answer(call, tool.run(call, key, t))
    except Exception as e:
        failed[f"{tool.name} {call}"] = f"{type(e).__name__}: {e}"
        print(f"peers: {tool.name} {call} left out ({failed[f'{tool.name} {call}']})",
              file=sys.stderr)
        del tool.calls[call]
        return None


def check_answers(tools: dict[str, Tool], inputs: Inputs, calls: list[str], threads: int,
                  scene_label: str, diag: float, failed: dict) -> list[dict]:
    """The warm-up: every call of every tool once, its answer against the reference tool's."""
    rows = []
    for call in calls:
        sets = ["points"] if call in POINT_CALLS else list(inputs.rays)
        for key in sets:
            answers = {pid: _warm_up(tool, call, key, threads, failed)
                       for pid, tool in tools.items() if call in tool.calls}
            having = [pid for pid, a in answers.items() if a is not None]
            if not having:
                continue
            ref = "open3d" if "open3d" in having else RAYCODE if RAYCODE in having else having[0]
            for pid in having:
                row = {"scene": scene_label, "call": call, "set": key, "tool": pid,
                       "method": tools[pid].name, "reference": ref,
                       **compare(call, answers[pid], answers[ref], inputs.points, diag)}
                if not row["agrees"]:
                    print(f"peers: {tools[pid].name} disagrees with {ref} on {call} {key} of "
                          f"{scene_label}: {row['disagree']:.2%} of the queries", file=sys.stderr)
                rows.append(row)
    return rows


def timed(tool: Tool, call: str, key: str, threads: int, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        tool.run(call, key, threads)
        best = min(best, time.perf_counter() - t0)
    return best


def summary(run: dict) -> None:
    """The medians of every series, the ratios raycode / peer (speed of raycode's Python call over
    the peer's, paired by round) and the Python overhead over the C++ call, into the run."""
    by_set: dict[tuple, dict[str, dict]] = {}
    for s in run["series"]:
        s["median_s"] = float(np.median(s["seconds"]))
        by_set.setdefault((s["scene"], s["kind"], s["threads"]), {})[s["tool"]] = s
    run["ratios"], run["overhead"] = [], []
    for (scene, kind, threads), rows in by_set.items():
        ours = rows.get(RAYCODE)
        if ours is None:
            continue
        base = {"scene": scene, "call": ours["call"], "set": ours["set"], "threads": threads,
                "raycode": ours["method"], "raycode_median_s": ours["median_s"]}
        for pid, s in rows.items():
            if pid in (RAYCODE, CORE):
                continue
            r = paired_ratio(ours["seconds"], s["seconds"])
            run["ratios"].append({**base, "peer": s["method"], "tool": pid,
                                  "peer_median_s": s["median_s"], **r.as_dict()})
        if CORE in rows:
            r = paired_ratio(rows[CORE]["seconds"], ours["seconds"])  # t_python / t_core
            run["overhead"].append({**base, "core": rows[CORE]["method"],
                                    "core_median_s": rows[CORE]["median_s"],
                                    "overhead_pct": 100 * (r.ratio - 1), "lo_pct": 100 * (r.lo - 1),
                                    "hi_pct": 100 * (r.hi - 1), "pairs": r.pairs})


def main(args) -> dict:
    import raycode  # the compiled extension: this mode times it
    from ._peer_tools import raycode_core_tool, raycode_tool
    threads = sorted({(os.cpu_count() or 1) if t == "all" else int(t)
                      for t in args.threads_list.split(",")})
    calls = [c for c in args.calls.split(",") if c]
    unknown = [c for c in calls if c not in CALLS] + [t for t in args.tools.split(",")
                                                        if t and t not in PEERS]
    if unknown:
        raise SystemExit(f"peers: unknown call or tool {unknown[0]!r} (calls: {', '.join(CALLS)}; "
                         f"tools: {', '.join(PEERS)})")
    scenes = args.scene or default_scenes(args.scenes_dir)
    settings = {k: (str(v) if isinstance(v, Path) else v) for k, v in vars(args).items()
                if k not in ("out", "commit")}
    settings.update(threads=threads, scenes=scenes, calls=calls, baseline=RAYCODE)
    ext_dir = Path(raycode._raycode.__file__).resolve().parent
    run = _record.new_run("peers", args.name, settings, args.commit or _record.git_commit(ext_dir))
    run.update(tools={}, left_out={}, failed_calls={}, agreement=[], inputs={})
    rng = np.random.default_rng(args.seed)
    series = Series()
    for spec in scenes:
        print(f"peers: {spec}", file=sys.stderr, flush=True)
        scene, inputs = scene_inputs(raycode, spec, args, rng)
        ours = raycode_tool(raycode, inputs)
        tools = {RAYCODE: ours, CORE: raycode_core_tool(raycode, inputs, ours.accel)}
        peers, left_out = make_peers(inputs, [t for t in args.tools.split(",") if t])
        tools.update(peers)
        run["left_out"][spec] = left_out
        run["inputs"][spec] = {"triangles": scene.triangle_count,
                               "vertices": len(inputs.vertices), "points": len(inputs.points),
                               **{f"rays_{k}": len(r) for k, r in inputs.rays.items()}}
        diag = float(np.linalg.norm(np.subtract(*scene.bounds.astype(np.float64))))
        run["failed_calls"][spec] = {}
        run["agreement"] += check_answers(tools, inputs, calls, max(threads), spec, diag,
                                          run["failed_calls"][spec])
        for pid, tool in tools.items():
            run["tools"][pid] = {"method": tool.name, "threading": tool.threading,
                                 "calls": list(tool.calls), "note": tool.note}
        cfgs = configs(tools, inputs, calls, threads)
        for r in range(args.rounds):
            if len(run["rounds"]) <= r:
                run["rounds"].append({"order": []})
            order = rotated(cfgs, r)
            run["rounds"][r]["order"] += [f"{Path(spec).name} {tools[p].name} {c} {k} {t}T"
                                          for p, c, k, t in order]
            print(f"peers: {spec} round {r + 1}/{args.rounds}", file=sys.stderr, flush=True)
            gc.collect()
            for pid, call, key, t in order:
                n = len(inputs.points) if key == "points" else len(inputs.rays[key])
                k = {"binary": "python", "scene": spec, "builder": "sah", "isa": "auto",
                     "kind": f"{call} {key}", "threads": t, "method": tools[pid].name}
                series.add(r, k, timed(tools[pid], call, key, t, args.repeat), rays=n,
                           triangles=scene.triangle_count, tool=pid, call=call, set=key)
        del tools, peers
    series.check_complete(args.rounds)
    run["series"] = series.as_list()
    summary(run)
    return run
