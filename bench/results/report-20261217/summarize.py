#!/usr/bin/env python3
"""The closing-note table of a `raycode report` results.json: per scene x builder x method the
direction spread, box tests / oracle outside and inside, and the behind-origin share inside.
Usage: summarize.py results.json[.gz] [scene ...]"""
import gzip, json, sys

path = sys.argv[1]
with (gzip.open if path.endswith(".gz") else open)(path, "rt") as f:
    r = json.load(f)
want = set(sys.argv[2:])
print(f"device: {r['device']}, threads {r['threads_all']}, {'quick' if r['quick'] else 'full'} run, {r['generated']}\n")
for s in r["scenes"]:
    if want and s["name"] not in want:
        continue
    for b in s["builders"]:
        print(f"### {s['name']} · {b['builder']} — build {b['build_ms']:.0f} ms, {b['nodes']} nodes, "
              f"{b['refs']} refs, SAH cost {b['sah_cost']:.2f}\n")
        print("| method | dir best | median | worst | spread | outside box/oracle | inside box/oracle | inside behind | inside beside | inside beyond | primary Mrays/s 1T | all |")
        print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
        for m, d in b["methods"].items():
            D, o, i, v = d["direction"], d["outside"], d["inside"], d["rays_per_s"]["primary"]
            print(f"| {m} | {D['best']:.2f} | {D['median']:.2f} | {D['worst']:.2f} | {D['spread']:.2f} | "
                  f"{o['box_tests_per_oracle']:.2f} | {i['box_tests_per_oracle']:.2f} | "
                  f"{100 * i['shares']['behind']:.1f}% | {100 * i['shares']['beside']:.1f}% | "
                  f"{100 * i['shares']['beyond']:.1f}% | {v['1'] / 1e6:.2f} | {v['all'] / 1e6:.2f} |")
        print()
for f in r.get("findings", []):
    print(f"- **{f['id']}**: {f['answer']}")
