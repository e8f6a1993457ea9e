#!/usr/bin/env bash
# Before/after rays/s of two raycode binaries, interleaved (old, new, old, new, ...) so that the
# machine's drift hits both alike; scripts/ab_ratio.py then gives new/old per scene, kind and
# method from the best of all rounds.
#   scripts/ab_bench.sh OLD_BIN NEW_BIN OUT_DIR [ROUNDS]
# AB_METHODS, AB_KINDS and AB_SIZE (rays per kind: SIZE x SIZE, default 256) choose the runs.
# Scenes: Sponza (its figure camera) and Conference from the benchmark folder beside the
# checkout (RAYCODE_SHARED_SCENES, default ../shared/scenes), or proc:atrium when absent.
set -euo pipefail
old=$1 new=$2 out=$3 rounds=${4:-3}
here=$(cd "$(dirname "$0")/.." && pwd)
scenes_dir=${RAYCODE_SHARED_SCENES:-$here/../shared/scenes}
methods=${AB_METHODS:-stack-dist,raycode-geo,dist-trail,skip-fixed}
kinds=${AB_KINDS:-primary,diffuse,inside,shadow}
size=${AB_SIZE:-256}
mkdir -p "$out"
declare -a names specs
if [ -f "$scenes_dir/dabrovic_sponza.obj.gz" ]; then
  names+=(sponza); specs+=("$scenes_dir/dabrovic_sponza.obj.gz --eye -14,3,0 --at 0,4.5,0")
  names+=(conference); specs+=("$scenes_dir/conference.obj.gz")
else
  names+=(atrium); specs+=("proc:atrium")
fi
for round in $(seq 1 "$rounds"); do
  for side in old new; do
    bin=$old; [ "$side" = new ] && bin=$new
    for i in "${!names[@]}"; do
      # shellcheck disable=SC2086
      "$bin" bench ${specs[$i]} --methods "$methods" --kinds "$kinds" --width "$size" --height "$size" \
        --threads-list 1 --repeat 3 --no-embree --json "$out/${names[$i]}-$side-$round.json" \
        > "$out/${names[$i]}-$side-$round.txt"
    done
  done
done
python3 "$here/scripts/ab_ratio.py" "$out" | tee "$out/ratio.md"
