#!/usr/bin/env python3
"""Summary of several runs of scripts/stackless_figures.sh: per scene, builder and ray set, each
method's rays/s as a ratio to stack-dist within the same run (median and range over the runs),
its box tests per ray and per oracle, its box tests against stack-dist's, and its node fetches
per ray and per box test (the counters are exact and the same in every run).
    scripts/stackless_summary.py RUN_DIR [RUN_DIR ...] > summary.md"""
import json
import statistics
import sys
from pathlib import Path

STACKLESS = ["skip-fixed", "skip-random", "raycode-axis", "raycode-geo", "hapala", "raycode-sib",
             "raycode-trail", "dist-trail"]


def load(run_dirs):
    """{(file, set): {method: [run results]}}"""
    sets = {}
    for d in run_dirs:
        for f in sorted(Path(d).glob("*.json")):
            doc = json.loads(f.read_text())
            for r in doc["results"]:
                if r.get("threads") != 1 or not r.get("counters"):
                    continue
                key = (f.stem, r["kind"])
                sets.setdefault(key, {}).setdefault(r["method"], []).append(r)
    return sets


def main(run_dirs):
    sets = load(run_dirs)
    worst = {}
    for (name, kind), methods in sets.items():
        base = methods["stack-dist"]
        print(f"\n### {name}, {kind} ({base[0]['rays']} rays, 1 thread, {len(base)} runs)\n")
        print("| method | Mrays/s (median) | × stack-dist: median (min–max) | box tests | box / oracle "
              "| × stack-dist boxes | node fetches | fetches / box |")
        print("|---|---|---|---|---|---|---|---|")
        for m, rs in methods.items():
            ratios = [r["rays_per_s"] / b["rays_per_s"] for r, b in zip(rs, base)]
            med = statistics.median(ratios)
            c = rs[0]["counters"]
            orc = c.get("box_tests_per_oracle")
            box_ratio = c["box_tests"] / base[0]["counters"]["box_tests"]
            print(f"| {m} | {statistics.median(r['rays_per_s'] for r in rs) * 1e-6:.3f} | {med:.2f} "
                  f"({min(ratios):.2f}–{max(ratios):.2f}) | {c['box_tests']:.1f} | "
                  f"{orc:.3f} | {box_ratio:.3f} | {c['node_visits']:.1f} | "
                  f"{c['node_visits'] / max(c['box_tests'], 1e-9):.2f} |" if orc is not None else
                  f"| {m} | - | {med:.2f} | {c['box_tests']:.1f} | - | {box_ratio:.3f} | "
                  f"{c['node_visits']:.1f} | - |")
            w = worst.setdefault(m, {"ratio": (9, ""), "box": (0, ""), "fetch": (0, "")})
            where = f"{name} {kind}"
            if med < w["ratio"][0]:
                w["ratio"] = (med, where)
            if box_ratio > w["box"][0]:
                w["box"] = (box_ratio, where)
            fb = c["node_visits"] / max(c["box_tests"], 1e-9)
            if fb > w["fetch"][0]:
                w["fetch"] = (fb, where)
    print("\n### Worst set per method\n")
    print("| method | lowest median × stack-dist (set) | highest × stack-dist boxes (set) | highest fetches / box (set) |")
    print("|---|---|---|---|")
    for m, w in worst.items():
        print(f"| {m} | {w['ratio'][0]:.2f} ({w['ratio'][1]}) | {w['box'][0]:.3f} ({w['box'][1]}) | "
              f"{w['fetch'][0]:.2f} ({w['fetch'][1]}) |")
    # The best stackless method per set (median ratio).
    print("\n### Best stackless method per set (median × stack-dist)\n")
    print("| set | best of raycode-sib / raycode-trail / dist-trail | best stackless overall | dist-trail-short |")
    print("|---|---|---|---|")
    for (name, kind), methods in sets.items():
        base = methods["stack-dist"]
        med = {m: statistics.median(r["rays_per_s"] / b["rays_per_s"] for r, b in zip(rs, base))
               for m, rs in methods.items()}
        new = max(((med[m], m) for m in ["raycode-sib", "raycode-trail", "dist-trail"] if m in med))
        allb = max(((med[m], m) for m in STACKLESS if m in med))
        short = med.get("dist-trail-short", float("nan"))
        print(f"| {name} {kind} | {new[1]} {new[0]:.2f} | {allb[1]} {allb[0]:.2f} | {short:.2f} |")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
