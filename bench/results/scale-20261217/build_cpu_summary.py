"""Build CPU seconds (build_cpu/): trace on no rays minus the load-only run, per scene and
builder, per triangle and against N log2 N, and the growth exponent between sizes."""
import glob, json, math, os, re

D = os.path.join(os.path.dirname(os.path.abspath(__file__)), "build_cpu")


def cpu(path):
    t = open(path).read()
    u = float(re.search(r"User time \(seconds\): (\S+)", t).group(1))
    s = float(re.search(r"System time \(seconds\): (\S+)", t).group(1))
    rss = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", t).group(1)) * 1024
    return u + s, rss


series = {}
print("| scene | builder | triangles | refs | build wall s (in-process) | build CPU s | CPU ns/tri | CPU ns/(N log2 N) | peak RSS GB | B/tri |")
print("|---|---|---|---|---|---|---|---|---|---|")
def key(f):
    base = os.path.basename(f)[len("build_"):-len(".json")]
    tag, b = base.rsplit("_", 1)
    return (tag.split("_")[1], b, int(tag.split("_")[2]))


for f in sorted(glob.glob(os.path.join(D, "build_*.json")), key=key):
    base = os.path.basename(f)[len("build_"):-len(".json")]
    tag, b = base.rsplit("_", 1)
    st = json.load(open(f))
    n = st["triangles"]
    c_build, rss = cpu(os.path.join(D, f"build_{base}.txt"))
    c_load, _ = cpu(os.path.join(D, f"load_{tag}.txt"))
    c = c_build - c_load
    kind = tag.split("_")[1]
    series.setdefault((kind, b), []).append((n, c))
    print(f"| {kind} | {b} | {n:,} | {st['refs']:,} | {st['build_ms'] / 1e3:.1f} | {c:.1f} | {c * 1e9 / n:.0f} | "
          f"{c * 1e9 / (n * math.log2(n)):.1f} | {rss / 2**30:.2f} | {rss / n:.0f} |")
print()
for (kind, b), pts in sorted(series.items()):
    pts.sort()
    segs = [f"{pts[i][0] / 1e6:.0f}M→{pts[i + 1][0] / 1e6:.0f}M b = "
            f"{math.log(pts[i + 1][1] / pts[i][1]) / math.log(pts[i + 1][0] / pts[i][0]):.2f}"
            for i in range(len(pts) - 1)]
    if len(pts) > 1:
        print(f"- {kind} {b}: CPU time ∝ N^b with " + ", ".join(segs) +
              " (N log2 N gives b = 1.07 for 1M→4M, 1.06 for 4M→16M)")
