#!/usr/bin/env bash
# The wide methods against Embree 3 and the binary ones (docs/wide.md): Sponza (its figure
# camera), Conference and the Dragon, SAH and SBVH trees, primary and diffuse rays, one thread.
# Every round runs every set once, so the machine's drift hits all methods of a set alike;
# scripts/wide_summary.py then takes each method's best round and the ratios within each set.
#   scripts/bench_wide.sh RAYCODE_BIN OUT_DIR [ROUNDS]
# WIDE_METHODS, WIDE_SIZE (rays per kind: SIZE x 3/4 SIZE, default 640) and WIDE_ISA choose the
# runs; scenes come from RAYCODE_SHARED_SCENES (default ../shared/scenes beside the checkout).
set -euo pipefail
bin=$1 out=$2 rounds=${3:-3}
here=$(cd "$(dirname "$0")/.." && pwd)
scenes_dir=${RAYCODE_SHARED_SCENES:-$here/../shared/scenes}
methods=${WIDE_METHODS:-stack-dist,raycode-geo,wide4-stack,wide8-stack,wide4-raycode,wide8-raycode}
width=${WIDE_SIZE:-640}
height=$((width * 3 / 4))
isa=${WIDE_ISA:-auto}
mkdir -p "$out"
declare -a names specs
for f in dabrovic_sponza conference stanford_dragon_vrip; do
  [ -f "$scenes_dir/$f.obj.gz" ] || [ -f "$scenes_dir/$f.ply.gz" ] || { echo "bench_wide: $f absent in $scenes_dir" >&2; exit 1; }
done
names+=(sponza); specs+=("$scenes_dir/dabrovic_sponza.obj.gz --eye -14,3,0 --at 0,4.5,0")
names+=(conference); specs+=("$scenes_dir/conference.obj.gz")
names+=(dragon); specs+=("$scenes_dir/stanford_dragon_vrip.ply.gz")
for round in $(seq 1 "$rounds"); do
  for i in "${!names[@]}"; do
    for builder in sah sbvh; do
      echo "== round $round: ${names[$i]} $builder"
      # shellcheck disable=SC2086
      "$bin" bench ${specs[$i]} --builder "$builder" --methods "$methods" --kinds primary,diffuse \
        --width "$width" --height "$height" --threads-list 1 --repeat 3 --isa "$isa" \
        --json "$out/${names[$i]}-$builder-$round.json" > "$out/${names[$i]}-$builder-$round.txt"
    done
  done
done
