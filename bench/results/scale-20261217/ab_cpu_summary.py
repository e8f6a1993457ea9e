"""new/old CPU seconds per trace from ab_cpu/cpu.txt: (U(21) - U(1)) / 20 per round, kind,
method and binary; the ratio old/new is the rays/s ratio new/old."""
import collections, os, statistics

D = os.path.join(os.path.dirname(os.path.abspath(__file__)), "ab_cpu")
u = {}
for line in open(os.path.join(D, "cpu.txt")).read().split("\n")[1:]:
    if not line.strip():
        continue
    r, kind, m, v, rep, s = line.split()
    u[(r, kind, m, v, int(rep))] = float(s)
per = collections.defaultdict(list)
for (r, kind, m, v, rep), s in u.items():
    if rep == 21 and (r, kind, m, v, 1) in u:
        per[(kind, m, v)].append((s - u[(r, kind, m, v, 1)]) / 20)
print("| kind | method | old ms/trace (CPU) | new ms/trace (CPU) | rays/s new/old |")
print("|---|---|---|---|---|")
for kind in ("primary", "diffuse"):
    for m in ("stack-dist", "stack-axis", "raycode-axis", "raycode-geo", "hapala", "raycode-trail",
              "dist-trail", "dist-trail-short", "raycode-sib"):
        o, n = per.get((kind, m, "old")), per.get((kind, m, "new"))
        if o and n:
            o, n = statistics.median(o), statistics.median(n)
            print(f"| {kind} | {m} | {o * 1e3:.1f} | {n * 1e3:.1f} | {o / n:.3f} |")
