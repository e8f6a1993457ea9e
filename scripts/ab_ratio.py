#!/usr/bin/env python3
"""new/old rays/s from the JSON files of scripts/ab_bench.sh: the best of all rounds per scene,
kind and method, as a Markdown table, and the geometric mean of the ratios."""
import glob
import json
import math
import os
import sys


def best(out, side):
    rates = {}
    for path in glob.glob(os.path.join(out, f"*-{side}-*.json")):
        scene = os.path.basename(path).split(f"-{side}-")[0]
        with open(path) as f:
            for r in json.load(f)["results"]:
                key = (scene, r["kind"], r["method"])
                rates[key] = max(rates.get(key, 0.0), r["rays_per_s"])
    return rates


def main(out):
    old, new = best(out, "old"), best(out, "new")
    keys = sorted(set(old) & set(new))
    if not keys:
        sys.exit(f"ab_ratio: no matching old/new results in {out}")
    print("| scene | kind | method | old Mray/s | new Mray/s | new/old |")
    print("|---|---|---|---:|---:|---:|")
    logs = []
    for k in keys:
        ratio = new[k] / old[k]
        logs.append(math.log(ratio))
        print(f"| {k[0]} | {k[1]} | {k[2]} | {old[k] / 1e6:.3f} | {new[k] / 1e6:.3f} | {ratio:.3f} |")
    print(f"\ngeometric mean new/old over {len(keys)} rows: {math.exp(sum(logs) / len(logs)):.3f}")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: ab_ratio.py OUT_DIR")
    main(sys.argv[1])
