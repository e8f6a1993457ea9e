#!/usr/bin/env python3
"""Summary of scripts/bench_wide.sh: per scene, builder and ray kind, each method's best Mrays/s
over the rounds, and the ratios the wide methods are judged by (docs/wide.md): wide8-raycode over
Embree and over wide8-stack. Also bytes per triangle (nodes + leaf triangles; Embree: its BVH)
and the collapse time. Writes summary.json and prints a table.
    scripts/wide_summary.py OUT_DIR
"""
import collections
import glob
import json
import os
import sys

EMBREE = "embree-rtcIntersect1"


def main(out):
    best = collections.defaultdict(float)
    info = {}
    for path in sorted(glob.glob(os.path.join(out, "*-*-*.json"))):
        name = os.path.basename(path)
        if name == "summary.json":
            continue
        scene, builder, _ = name[:-5].rsplit("-", 2)
        data = json.load(open(path))
        for row in data["results"]:
            key = (scene, builder, row["kind"], row["method"])
            best[key] = max(best[key], row["rays_per_s"] / 1e6)
            tris = row["triangles"]
            total = row["bytes"] + (row.get("triangle_bytes") or 0)
            info[(scene, builder, row["method"])] = {
                "bytes_per_triangle": total / tris if tris else None,
                "node_bytes": row["bytes"],
                "triangle_bytes": row.get("triangle_bytes"),
                "collapse_ms": row.get("collapse_ms"),
                "build_ms": row.get("build_ms"),
                "isa": row.get("isa"),
                "device": row.get("device"),
            }
    sets = sorted({k[:3] for k in best})
    rows = []
    print(f"{'scene':11} {'tree':5} {'kind':8} {'method':21} {'Mrays/s':>8} {'/embree':>8} {'/w8-stack':>9}")
    for s in sets:
        methods = sorted(m for (a, b, c, m) in best if (a, b, c) == s)
        emb = best.get(s + (EMBREE,))
        w8s = best.get(s + ("wide8-stack",))
        for m in methods:
            r = best[s + (m,)]
            rows.append({"scene": s[0], "builder": s[1], "kind": s[2], "method": m, "mrays_per_s": r,
                         "vs_embree": r / emb if emb else None, "vs_wide8_stack": r / w8s if w8s else None})
            e = f"{r / emb:8.3f}" if emb else "       -"
            w = f"{r / w8s:9.3f}" if w8s else "        -"
            print(f"{s[0]:11} {s[1]:5} {s[2]:8} {m:21} {r:8.3f} {e} {w}")
    memory = [dict(scene=k[0], builder=k[1], method=k[2], **v) for k, v in sorted(info.items())]
    print(f"\n{'scene':11} {'tree':5} {'method':21} {'B/tri':>7} {'collapse ms':>11}")
    for m in memory:
        c = f"{m['collapse_ms']:11.1f}" if m["collapse_ms"] is not None else "          -"
        print(f"{m['scene']:11} {m['builder']:5} {m['method']:21} {m['bytes_per_triangle']:7.1f} {c}")
    json.dump({"rates": rows, "memory": memory}, open(os.path.join(out, "summary.json"), "w"), indent=1)


if __name__ == "__main__":
    main(sys.argv[1])
