"""new/old rays/s per method and kind from ab_sponza/{old,new}_R.json: the best of the rounds
of each binary (contention only slows a run down), and the per-round ratios' median."""
import glob, json, os, statistics, sys

D = os.path.join(os.path.dirname(os.path.abspath(__file__)), "ab_sponza")
rate = {}  # (binary, kind, method) -> [rays/s per round]
for f in sorted(glob.glob(os.path.join(D, "*.json"))):
    v = os.path.basename(f).split("_")[0]
    for r in json.load(open(f))["results"]:
        rate.setdefault((v, r["kind"], r["method"]), []).append(r["rays"] / r["seconds"])
keys = sorted({(k, m) for _, k, m in rate})
print("| kind | method | old Mrays/s (best) | new Mrays/s (best) | new/old best | new/old median of rounds |")
print("|---|---|---|---|---|---|")
for k, m in keys:
    o, n = rate.get(("old", k, m), []), rate.get(("new", k, m), [])
    if not o or not n:
        continue
    per = [b / a for a, b in zip(o, n)]
    print(f"| {k} | {m} | {max(o) * 1e-6:.3f} | {max(n) * 1e-6:.3f} | {max(n) / max(o):.3f} | "
          f"{statistics.median(per):.3f} |")
