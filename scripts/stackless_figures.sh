#!/usr/bin/env bash
# Stackless against the stack on the CPU: every method on Sponza and Conference, SAH and SBVH,
# primary / diffuse / inside rays at 640x480 and the 8 octant-diagonal `dir` sets at 256x256,
# one thread, with counters and the oracle; then the ratio tables.
#   scripts/stackless_figures.sh [BUILD/bin/raycode] [OUTDIR]
# (default build/release/bin/raycode, bench/results/stackless-DATE). Compare methods as ratios
# within one run: the rates of the machine drift between runs.
set -euo pipefail
cd "$(dirname "$0")/.."
R=${1:-build/release/bin/raycode}
OUT=${2:-bench/results/stackless-$(date +%Y%m%d)}
S=../shared/scenes
METHODS=${METHODS:-all}
REPEAT=${REPEAT:-5}
mkdir -p "$OUT"
{ grep -m1 "model name" /proc/cpuinfo | sed 's/.*: //'; nproc; } > "$OUT/cpu.txt"
for scene in dabrovic_sponza conference; do
  file=$S/$scene.obj.gz
  [ -f "$file" ] || { echo "skipping $scene: $file not found"; continue; }
  cam=()
  [ "$scene" = dabrovic_sponza ] && cam=(--eye -14,3,0 --at 0,4.5,0 --up 0,1,0 --fov 65)
  for b in sah sbvh; do
    "$R" bench "$file" --builder $b --methods "$METHODS" --kinds primary,diffuse,inside \
      --width 640 --height 480 "${cam[@]}" --threads-list 1 --repeat "$REPEAT" --no-embree \
      --json "$OUT/${scene}_${b}_640x480.json"
    "$R" bench "$file" --builder $b --methods "$METHODS" --kinds "" --octant-dirs \
      --width 256 --height 256 "${cam[@]}" --threads-list 1 --repeat 3 --no-embree \
      --json "$OUT/${scene}_${b}_diagonals.json"
  done
done
python3 scripts/stackless_table.py "$OUT"/*.json > "$OUT/tables.md"
echo "results in $OUT"
