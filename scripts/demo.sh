#!/usr/bin/env bash
# The demo of `make demo`: raycode on proc:atrium, every output under OUT.
#   ./scripts/demo.sh BUILD/bin/raycode out/demo
# Builds nothing itself (make does). About a minute on 2 cores.
set -euo pipefail
RAYCODE=${1:?usage: demo.sh path/to/raycode OUTDIR}
OUT=${2:?usage: demo.sh path/to/raycode OUTDIR}
SCENE=proc:atrium
W=320
H=240
mkdir -p "$OUT"

step() { printf '\n== %s\n' "$*"; }

step "raycode info $SCENE"
"$RAYCODE" info "$SCENE" --builder all --json "$OUT/info.json"

for kind in primary diffuse inside; do
  step "raycode rays $SCENE --kind $kind (${W}x${H})"
  "$RAYCODE" rays "$SCENE" --kind "$kind" --width "$W" --height "$H" --out "$OUT/rays_$kind.npy"
done

for kind in primary diffuse inside; do
  step "raycode trace --method all --count on the $kind rays"
  "$RAYCODE" trace --scene "$SCENE" --rays "$OUT/rays_$kind.npy" --method all --count --repeat 2 \
    --out "$OUT/hits_$kind.npy" --stats "$OUT/stats_$kind.json"
done

step "raycode bench $SCENE (quick: 160x120 rays per kind)"
"$RAYCODE" bench "$SCENE" --width 160 --height 120 --repeat 2 --json "$OUT/bench.json"

step "raycode render $SCENE: the shaded image and a heat map of raycode-geo's box tests (${W}x${H})"
"$RAYCODE" render "$SCENE" --width "$W" --height "$H" --out "$OUT/shaded.png"
"$RAYCODE" render "$SCENE" --width "$W" --height "$H" --method raycode-geo --heat box_tests \
  --out "$OUT/heat_box_tests.png"

step "outputs in $OUT"
ls -l "$OUT"
printf '\nimages: %s %s\n' "$OUT/shaded.png" "$OUT/heat_box_tests.png"
