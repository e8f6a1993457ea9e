"""Table of the scale runs in raw/: per scene and builder the load, build and trace times,
the peak RSS (from /usr/bin/time -v) and both per triangle; then the build-time growth."""
import glob, json, math, os, re, sys

D = os.path.join(os.path.dirname(os.path.abspath(__file__)), sys.argv[1] if len(sys.argv) > 1 else "raw")


def timev(path):
    t = open(path).read()
    wall = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): (\S+)", t)
    rss = re.search(r"Maximum resident set size \(kbytes\): (\d+)", t)
    user = re.search(r"User time \(seconds\): (\S+)", t)
    secs = None
    if wall:
        parts = [float(p) for p in wall.group(1).split(":")]
        secs = sum(p * 60 ** (len(parts) - 1 - i) for i, p in enumerate(parts))
    return secs, int(rss.group(1)) * 1024 if rss else None, float(user.group(1)) if user else None, t


rows = []
for tr in sorted(glob.glob(os.path.join(D, "trace_*.txt"))):
    m = re.match(r"trace_(\w+?)_(\d+)_(\w+)\.txt", os.path.basename(tr))
    kind, n, builder = m.group(1), int(m.group(2)), m.group(3)
    wall, rss, user, text = timev(tr)
    sys_t = re.search(r"System time \(seconds\): (\S+)", text)
    cpu = (user or 0) + (float(sys_t.group(1)) if sys_t else 0)
    load_wall, load_rss, _, _ = timev(os.path.join(D, f"rays_{kind}_{n}.txt"))
    stats_path = os.path.join(D, f"stats_{kind}_{n}_{builder}.json")
    err = re.search(r"raycode: error: (.*)", text)
    if not os.path.exists(stats_path):
        rows.append((kind, n, builder, load_wall, None, None, wall, rss, {}, err.group(1) if err else "no stats", cpu))
        continue
    st = json.load(open(stats_path))
    st = st if isinstance(st, list) else [st]
    tri = st[0]["triangles"]
    traces = {s["method"]: (s["seconds"], s["rays"]) for s in st}
    rows.append((kind, tri, builder, load_wall, st[0]["build_ms"] / 1e3, st[0].get("refs"), wall, rss, traces, None, cpu))

rows.sort(key=lambda r: (r[0], r[1], r[2]))
print("| scene | triangles | builder | load s | build s | build ns/tri | refs | trace s (krays/s), one pass | run wall s | run CPU s | peak RSS GB | peak B/tri |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|")
for kind, n, b, lw, bs, refs, wall, rss, traces, err, cpu in rows:
    if wall is None or rss is None:
        continue  # still running
    tr = "; ".join(f"{m} {s:.2f} s ({r / s * 1e-3:.1f} k)" for m, (s, r) in traces.items()) if traces else err
    print(f"| {kind} | {n:,} | {b} | {lw:.1f} | {bs if bs is None else f'{bs:.1f}'} | "
          f"{'-' if bs is None else f'{bs * 1e9 / n:.0f}'} | {refs if refs else '-'} | {tr} | {wall:.0f} | {cpu:.0f} | "
          f"{rss / 2**30:.2f} | {rss / n:.0f} |")

print()
print("build-time growth: exponent b of t = a·N^b between sizes (N log2 N gives 1.07 for 1M→4M, 1.06 for 4M→16M; wall times here are inflated by the shared cores, see build_cpu/)")
for kind in sorted({r[0] for r in rows}):
    for b in ("sah", "sbvh"):
        pts = sorted((r[1], r[4]) for r in rows if r[0] == kind and r[2] == b and r[4])
        if len(pts) < 2:
            continue
        segs = [f"{pts[i][0] / 1e6:.0f}M→{pts[i + 1][0] / 1e6:.0f}M: b = "
                f"{math.log(pts[i + 1][1] / pts[i][1]) / math.log(pts[i + 1][0] / pts[i][0]):.2f}"
                for i in range(len(pts) - 1)]
        nlogn = [f"{t * 1e9 / (n * math.log2(n)):.1f}" for n, t in pts]
        print(f"- {kind} {b}: " + ", ".join(segs) + "; t / (N log2 N) in ns: " + ", ".join(nlogn))
