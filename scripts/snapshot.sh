#!/usr/bin/env bash
# Snapshot of what raycode computes, for checking that a change leaves results bit-identical:
# tree statistics of every builder, and hits plus counter sums of every method x builder x mode
# on the procedural scenes and (when present) Sponza.
#   scripts/snapshot.sh BUILD/bin/raycode OUTDIR [SPONZA.obj.gz]
# Compare two snapshots with: scripts/snapshot_diff.py OLD NEW
set -euo pipefail
RAYCODE=${1:?usage: snapshot.sh path/to/raycode OUTDIR [sponza]}
OUT=${2:?usage: snapshot.sh path/to/raycode OUTDIR [sponza]}
SPONZA=${3:-$(dirname "$0")/../../shared/scenes/dabrovic_sponza.obj.gz}
export RAYCODE_CACHE=off
mkdir -p "$OUT"
scenes=(proc:atrium:20000 proc:soup:3000 proc:spheres:8000 proc:terrain:8000)
[ -f "$SPONZA" ] && scenes+=("$SPONZA")
i=0
for scene in "${scenes[@]}"; do
  tag=s$i; i=$((i + 1))
  w=96; h=72
  case "$scene" in proc:*) methods=brute,stack-dist,stack-axis,stack-naive,stack-random,skip-fixed,skip-random,raycode-axis,raycode-geo,hapala ;; *) methods=all; w=200; h=150 ;; esac
  "$RAYCODE" info "$scene" --builder all --epo --json "$OUT/$tag.info.json" > /dev/null
  for kind in primary diffuse inside; do
    "$RAYCODE" rays "$scene" --kind "$kind" --width $w --height $h --out "$OUT/$tag.rays_$kind.npy" > /dev/null
    for builder in sah median sbvh; do
      for mode in closest any; do
        "$RAYCODE" trace --scene "$scene" --rays "$OUT/$tag.rays_$kind.npy" --builder $builder \
          --mode $mode --method "$methods" --count --repeat 1 \
          --out "$OUT/$tag.$kind.$builder.$mode.npy" --stats "$OUT/$tag.$kind.$builder.$mode.json" > /dev/null
      done
    done
  done
  echo "snapshot: $scene done"
done
