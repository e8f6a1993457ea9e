"""A synthetic results.json of `raycode report` (docs/report.md), for the unit tests of the page
script that need numbers chosen by the test (which method wins); never a result. The numbers are
drawn from a seeded generator and have the schema's shape, not a traversal's meaning."""

import json
import math
from pathlib import Path

import numpy as np

FAMILIES = {
    "stack-dist": "stack",
    "stack-axis": "stack",
    "stack-naive": "naive",
    "stack-random": "naive",
    "skip-fixed": "skip",
    "skip-random": "skip",
    "raycode-axis": "raycode",
    "raycode-geo": "raycode",
    "hapala": "automaton",
    "raycode-trail": "trail",
}
LAYOUTS = {
    "stack": "bvh32",
    "naive": "bvh32",
    "skip": "skip-fixed",
    "raycode": "raycode-geo",
    "automaton": "raycode-axis",
    "trail": "raycode-geo",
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


def fake_results(out_dir=None, methods=METHODS, builders=("sah", "sbvh"), seed=1):
    """The results dict; with out_dir, also its results.json and images there."""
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
            fam = FAMILIES[m]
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
                "layout": LAYOUTS[fam],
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
        "method_info": {m: {"family": FAMILIES[m], "layout": LAYOUTS[FAMILIES[m]]} for m in methods},
        "scenes": [scene],
    }
    if out_dir is not None:
        out_dir = Path(out_dir)
        out_dir.mkdir(parents=True, exist_ok=True)
        for b in scene["builders"]:
            image(out_dir / b["shaded_image"], rng)
            for rel in b["heat"]["images"].values():
                image(out_dir / rel, rng)
        (out_dir / "results.json").write_text(json.dumps(data, indent=1))
    return data
