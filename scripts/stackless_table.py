#!/usr/bin/env python3
"""Markdown tables from `raycode bench` JSON files: per scene × builder × ray set, every method's
Mrays/s, ratio to stack-dist (same run), box tests per ray and per oracle, node fetches per ray
and per box test.
    scripts/stackless_table.py FILE.json [FILE.json ...]"""
import json
import sys
from pathlib import Path


def rows(doc):
    for r in doc["results"]:
        if r.get("counters") and r.get("threads", 1) == 1:
            yield r


def main(files):
    for f in files:
        doc = json.loads(Path(f).read_text())
        scene = Path(doc["scene"]).name.split(".")[0]
        by_set = {}
        for r in rows(doc):
            by_set.setdefault(r["kind"], []).append(r)
        for kind, rs in by_set.items():
            base = next((r for r in rs if r["method"] == "stack-dist"), None)
            print(f"\n### {scene}, {doc['builder']}, {kind} ({rs[0]['rays']} rays, 1 thread)\n")
            print("| method | Mrays/s | × stack-dist | box tests | box / oracle | × stack-dist box | node fetches | fetches / box |")
            print("|---|---|---|---|---|---|---|---|")
            for r in rs:
                c = r["counters"]
                ratio = r["rays_per_s"] / base["rays_per_s"] if base else float("nan")
                box_ratio = c["box_tests"] / base["counters"]["box_tests"] if base else float("nan")
                orc = c.get("box_tests_per_oracle")
                print(f"| {r['method']} | {r['rays_per_s'] * 1e-6:.3f} | {ratio:.2f} | {c['box_tests']:.1f} | "
                      f"{orc:.3f} | {box_ratio:.3f} | {c['node_visits']:.1f} | {c['node_visits'] / max(c['box_tests'], 1e-9):.2f} |"
                      if orc is not None else
                      f"| {r['method']} | {r['rays_per_s'] * 1e-6:.3f} | {ratio:.2f} | {c['box_tests']:.1f} | - | "
                      f"{box_ratio:.3f} | {c['node_visits']:.1f} | {c['node_visits'] / max(c['box_tests'], 1e-9):.2f} |")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
