#!/usr/bin/env bash
# rays/s of the methods the parent encoding touches, old (HEAD) and new binaries alternated in
# one run: Sponza, SAH, primary + diffuse 256x256, 1 thread, best of 5. Usage: ab_sponza.sh OLD NEW OUTDIR ROUNDS
set -u
OLD=$1; NEW=$2; OUT=$3; ROUNDS=${4:-3}
S=/work/shared/scenes/dabrovic_sponza.obj.gz
M=stack-dist,stack-axis,raycode-axis,raycode-geo,hapala,raycode-trail,dist-trail,dist-trail-short,raycode-sib
mkdir -p "$OUT"
for r in $(seq 1 "$ROUNDS"); do
  for v in old new; do
    bin=$OLD; [ "$v" = new ] && bin=$NEW
    { uptime; RAYCODE_CACHE=/tmp/rc_cache_$v "$bin" bench "$S" --builder sah --methods "$M" \
        --kinds primary,diffuse --threads-list 1 --repeat 5 --no-embree --json "$OUT/${v}_$r.json"; } \
      > "$OUT/${v}_$r.txt" 2>&1
  done
done
