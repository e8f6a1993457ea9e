"""A synthetic results.json of `raycode report` (docs/report.md), for the unit tests of the page
script that need numbers chosen by the test (which method wins); never a result. The numbers are
drawn from a seeded generator and have the schema's shape, not a traversal's meaning."""

import json
import math
from pathlib import Path

import numpy as np

# The method table's columns (include/raycode/traverse/method_id.hpp, docs/methods.md) for the
# methods the fakes use: the shape of results.json's method_info, with made-up state bytes.
def _info(family, layout, width, order, state, runs="both"):
    return {"family": family, "layout": layout, "width": width, "order": order, "state": state,
            "state_bytes": 8 * width, "stackless": state not in ("stack", "none"), "runs": runs}


METHOD_INFO = {
    "brute": _info("reference", "none", 0, "none", "none"),
    "stack-dist": _info("stack", "bvh32", 2, "distance", "stack"),
    "stack-axis": _info("stack", "bvh32", 2, "axis", "stack"),
    "stack-naive": _info("naive", "bvh32", 2, "fixed", "stack"),
    "stack-random": _info("naive", "bvh32", 2, "random", "stack"),
    "skip-fixed": _info("skip", "skip-fixed", 2, "fixed", "skip-links"),
    "skip-random": _info("skip", "skip-random", 2, "random", "skip-links"),
    "raycode-axis": _info("raycode", "raycode-axis", 2, "axis", "parent-links"),
    "raycode-geo": _info("raycode", "raycode-geo", 2, "geometry", "parent-links"),
    "hapala": _info("automaton", "raycode-axis", 2, "axis", "parent-links"),
    "raycode-sib": _info("raycode", "raycode-sib", 2, "geometry", "parent-links"),
    "raycode-trail": _info("trail", "raycode-geo", 2, "geometry", "trail"),
    "dist-trail": _info("trail", "raycode-geo", 2, "distance", "trail"),
    "dist-trail-short": _info("trail", "raycode-geo", 2, "distance", "short-stack"),
    "gpu-stack-aila": _info("stack", "aila64", 2, "distance", "stack", runs="gpu-only"),
    "wide4-stack": _info("stack", "wide4", 4, "distance", "stack"),
    "wide8-stack": _info("stack", "wide8", 8, "distance", "stack"),
    "wide4-raycode": _info("raycode", "wide4", 4, "geometry", "parent-links"),
    "wide8-raycode": _info("raycode", "wide8", 8, "geometry", "parent-links"),
}
METHODS = ["stack-dist", "skip-fixed", "raycode-geo", "stack-naive"]


def directions():
    """64 Fibonacci-sphere directions and the 8 octant diagonals."""
    out = []
    for i in range(64):
        y = 1 - 2 * (i + 0.5) / 64
        r, phi = math.sqrt(1 - y * y), i * math.pi * (3 - math.sqrt(5))
        out.append([r * math.cos(phi), y, r * math.sin(phi)])
    s = 1 / math.sqrt(3)
    out += [[sx * s, sy * s, sz * s] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]
    return out


def counters(rng, bto, behind):
    oracle = float(rng.uniform(20, 40))
    rest = 1 - behind
    entered = rest * 0.55
    return {
        "rays": 4800,
        "box_tests": bto * oracle,
        "oracle": oracle,
        "box_tests_per_oracle": bto,
        "node_visits": bto * oracle * 1.02,
        "tri_tests": float(rng.uniform(5, 12)),
        "parent_steps": 0.0,
        "shares": {"entered": entered, "beside": rest * 0.3, "behind": behind, "beyond": rest - entered - rest * 0.3},
    }


def image(path, rng):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path.parent.mkdir(parents=True, exist_ok=True)
    plt.imsave(path, rng.random((60, 80)), cmap="magma")


def fake_results(out_dir=None, methods=METHODS, builders=("sah", "sbvh"), seed=1, embree=True):
    """The results dict; with out_dir, also its results.json and images there. embree: whether
    Embree was built in (its timings beside the methods') or not."""
    rng = np.random.default_rng(seed)
    dirs = directions()
    scene = {
        "name": "proc:atrium:5000",
        "source": "proc:atrium:5000",
        "triangles": 5000,
        "bounds": [[-10, 0, -10], [10, 8, 10]],
        "outside_camera": {"eye": [0, 12, 30], "at": [0, 3, 0], "up": [0, 1, 0], "fov": 50.0},
        "picture_camera": {"eye": [0, 3, 8], "at": [0, 3, 0], "up": [0, 1, 0], "fov": 65.0},
        "inside_points": [{"label": "centre", "origin": [0, 4, 0]}, {"label": "point 1", "origin": [3, 2, 1]}],
        "builders": [],
    }
    for bi, b in enumerate(builders):
        entry = {
            "builder": b,
            "build_ms": 10.0 * (bi + 1),
            "nodes": 2001 + 200 * bi,
            "leaves": 1001 + 100 * bi,
            "depth": 22 + bi,
            "refs": 5000 + 600 * bi,
            "sah_cost": 40.0 - 3 * bi,
            "layout_bytes": {"bvh32": 64032, "skip-fixed": 64032, "raycode-geo": 64032},
            "shaded_image": f"img/{b}-shaded.png",
            "heat": {"quantity": "box_tests", "scale_max": 180.0, "images": {}},
            "methods": {},
        }
        for j, m in enumerate(methods):
            fam = METHOD_INFO[m]["family"]
            base = 1.1 + 0.15 * j + (0.8 if fam == "naive" else 0)
            per_dir = [float(base * (1 + 0.4 * rng.random())) for _ in dirs]
            lo, hi = int(np.argmin(per_dir)), int(np.argmax(per_dir))
            behind_out, behind_in = 0.02 + 0.01 * j, 0.2 + 0.02 * j
            inside = counters(rng, base * 0.9, behind_in)
            inside["points"] = [
                dict(counters(rng, base * 0.9, behind_in), label=p["label"]) for p in scene["inside_points"]
            ]
            rate = float(2e6 / base * (1.1 if b == "sbvh" else 1.0))
            entry["methods"][m] = {
                "layout": METHOD_INFO[m]["layout"],
                "layout_bytes": 64032,
                "direction": {
                    "dirs": dirs,
                    "box_tests_per_oracle": per_dir,
                    "box_tests": [x * 30 for x in per_dir],
                    "behind_share": [0.1 for _ in dirs],
                    "best": per_dir[lo],
                    "median": float(np.median(per_dir)),
                    "worst": per_dir[hi],
                    "spread": per_dir[hi] / per_dir[lo],
                    "best_dir": dirs[lo],
                    "worst_dir": dirs[hi],
                },
                "outside": counters(rng, base, behind_out),
                "inside": inside,
                "rays_per_s": {
                    "primary": {"1": rate / 2, "all": rate},
                    "diffuse": {"1": rate / 4, "all": rate / 2},
                    "gpu": None,
                },
            }
            entry["heat"]["images"][m] = f"img/{b}-heat-{m}.png"
        scene["builders"].append(entry)
    data = {
        "format": "raycode-report-1",
        "generated": "2026-01-01T00:00:00Z",
        "command": "synthetic (tests)",
        "device": "cpu: synthetic",
        "threads_all": 2,
        "gpu": None,
        "quick": True,
        "settings": {
            "outside_width": 80,
            "outside_height": 60,
            "dir_count": len(dirs),
            "dir_rays": 1024,
            "inside_rays": 2048,
            "repeats": 1,
            "heat_quantity": "box_tests",
        },
        "methods": list(methods),
        "method_info": {m: METHOD_INFO[m] for m in methods},
        "scenes": [scene],
    }
    add_contract_fields(data, rng, embree=embree)
    if out_dir is not None:
        out_dir = Path(out_dir)
        out_dir.mkdir(parents=True, exist_ok=True)
        for b in scene["builders"]:
            image(out_dir / b["shaded_image"], rng)
            for rel in b["heat"]["images"].values():
                image(out_dir / rel, rng)
        (out_dir / "results.json").write_text(json.dumps(data, indent=1))
    return data


ROUNDS = 7


def speed_samples(rng, rays, rate, rounds, jitter):
    """Seconds of `rounds` traces of `rays` rays at `rate` rays/s, each round slowed alike by
    the shared machine (`jitter`, one factor per round) and a little on its own."""
    return [float(rays / rate * j * (1 + 0.01 * rng.standard_normal())) for j in jitter]


def add_contract_fields(data, rng, embree=True, rounds=ROUNDS):
    """Adds what issue 18's results.json has beyond the older writer's: the full method_info,
    each scene's interleaved speed samples (made from rays_per_s, so that rays / median(seconds)
    is about the rate), and embree. Works on a real older results.json too."""
    for m in data["methods"]:
        data["method_info"][m] = dict(METHOD_INFO[m], layout=data["method_info"][m].get("layout") or METHOD_INFO[m]["layout"])
    settings = data.get("settings") or {}
    rays = int(settings.get("speed_width", 80)) * int(settings.get("speed_height", 60))
    for scene in data["scenes"]:
        jitter = 1 + 0.2 * rng.random(rounds)
        sets = {}
        for kind in ("primary", "diffuse"):
            seconds = {}
            fastest = {}
            for b in scene["builders"]:
                for m, r in b["methods"].items():
                    rates = (r.get("rays_per_s") or {}).get(kind) or {}
                    for t, rate in rates.items():
                        if isinstance(rate, (int, float)) and rate > 0:
                            series = speed_samples(rng, rays, rate, rounds, jitter)
                            seconds.setdefault(b["builder"], {}).setdefault(m, {})[t] = series
                            fastest[t] = max(fastest.get(t, 0), rate)
            if embree:
                seconds["embree"] = {t: speed_samples(rng, rays, rate * 1.25, rounds, jitter) for t, rate in fastest.items()}
            sets[kind] = {"rays": rays, "seconds": seconds}
        scene["speed"] = {"rounds": rounds, "threads": {"1": 1, "all": int(data.get("threads_all") or 2)}, "sets": sets}
    data["embree"] = {"id": "embree-rtcIntersect1", "config": "default"} if embree else None
    data["embree_unavailable"] = None if embree else "raycode was configured with RAYCODE_EMBREE=OFF"
    data.pop("findings", None)
    return data
