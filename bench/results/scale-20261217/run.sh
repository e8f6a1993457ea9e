#!/usr/bin/env bash
# Scale runs of issue 9 section 4: proc:soup and proc:terrain at 1M, 4M, 16M triangles.
# Per scene: `rays` (load + W x H primary rays, default 320x240: the load time and the scene's memory), then per
# builder `trace` of the listed methods (build + trace), each under /usr/bin/time -v (wall time,
# peak RSS). Usage: run.sh BIN OUTDIR "SIZES" "BUILDERS" "METHODS" [KINDS]
set -u
BIN=$1; OUT=$2; SIZES=$3; BUILDERS=$4; METHODS=$5; KINDS=${6:-"soup terrain"}
mkdir -p "$OUT"
for kind in $KINDS; do
  for n in $SIZES; do
    scene=proc:$kind:$n
    tag=${kind}_${n}
    rays=/tmp/scale_rays_$tag.npy
    [ -f "$rays" ] || /usr/bin/time -v "$BIN" rays "$scene" --kind primary --width "${W:-320}" --height "${H:-240}" \
      --out "$rays" > "$OUT/rays_$tag.txt" 2>&1
    for b in $BUILDERS; do
      /usr/bin/time -v "$BIN" trace --scene "$scene" --builder "$b" --rays "$rays" \
        --method "$METHODS" --repeat 1 --stats "$OUT/stats_${tag}_$b.json" \
        > "$OUT/trace_${tag}_$b.txt" 2>&1
      echo "exit $?" >> "$OUT/trace_${tag}_$b.txt"
    done
  done
done
