#!/usr/bin/env bash
# The benchmark figures, on the scenes of ../shared/scenes, the optional folder of benchmark
# scenes beside the checkout (run on a quiet machine):
#   scripts/figures.sh [BUILD/bin/raycode] [OUTDIR]   (default build/release/bin/raycode, bench/results/cpu-DATE)
set -euo pipefail
cd "$(dirname "$0")/.."
R=${1:-build/release/bin/raycode}
OUT=${2:-bench/results/cpu-$(date +%Y%m%d)}
S=../shared/scenes
SPONZA=$S/dabrovic_sponza.obj.gz
CONF=$S/conference.obj.gz
CAM="--eye -14,3,0 --at 0,4.5,0 --up 0,1,0 --fov 65"
mkdir -p "$OUT"
grep -m1 "model name" /proc/cpuinfo | sed 's/.*: //' > "$OUT/cpu.txt"
nproc >> "$OUT/cpu.txt"

# Foundation: stack-dist vs Embree rtcIntersect1, 1 thread, Sponza 640x480 primary + diffuse.
$R bench $SPONZA --methods stack-dist --kinds primary,diffuse --width 640 --height 480 $CAM \
  --threads-list 1 --repeat 5 --json "$OUT/sponza_stackdist_vs_embree.json"
# Builders: SAH / SBVH / median statistics and build time on 1 and 2 threads.
for scene in $SPONZA $CONF; do
  name=$(basename "$scene" .obj.gz)
  $R info "$scene" --builder all --epo --threads-list 1,2 --repeat 5 --json "$OUT/${name}_builders.json"
done
# Stackless: every method, primary, diffuse, inside and the 8 octant diagonals, 256x256, 1 thread.
for b in sah sbvh; do
  $R bench $SPONZA --builder $b --methods all --kinds primary,diffuse,inside --octant-dirs \
    --width 256 --height 256 $CAM --threads-list 1 --repeat 3 --json "$OUT/sponza_methods_$b.json"
done
# SBVH vs SAH: stack-dist box tests and rays/s on Conference primary + diffuse.
for b in sah sbvh; do
  $R bench $CONF --builder $b --methods stack-dist --kinds primary,diffuse --width 640 --height 480 \
    --threads-list 1 --repeat 3 --no-embree --json "$OUT/conference_stackdist_$b.json"
done
echo "results in $OUT"
