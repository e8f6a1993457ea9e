#!/usr/bin/env bash
# One GPU session's work, under 5 minutes on an H100/H200 machine: build with CUDA, run the GPU
# tests (every method's kernel against the CPU tracer, hits and counters), then time every method
# (gpu-stack-aila included) on the GPU on Dabrovic Sponza and Conference, primary / diffuse /
# inside rays, 1024x1024 (1,048,576 rays) each, with the counting kernel's counters. Results: JSON
# under $OUT (default bench/results/gpu-<date>-<gpu>/).
#   scripts/gpu_check.sh [SCENE_DIR]
# SCENE_DIR (default build/gpu-scenes, git-ignored; name it in the device tool's `carry`) holds
# conference.obj.gz and dabrovic_sponza.obj.gz, copied there beforehand from /work/shared/scenes:
#   mkdir -p build/gpu-scenes && cp /work/shared/scenes/{conference,dabrovic_sponza}.obj.gz build/gpu-scenes/
# DRY_RUN=1 skips the CUDA build requirement, the GPU tests and the GPU timings (the CPU parts:
# scene loading, ray generation, the warp model at a small size) to check the script without a GPU.
set -euo pipefail
cd "$(dirname "$0")/.."
SCENES=${1:-build/gpu-scenes}
DRY=${DRY_RUN:-0}
SIDE=${SIDE:-1024}            # rays per kind: SIDE x SIDE
WARP_SIDE=${WARP_SIDE:-256}   # the warp model's rays per kind
for s in conference dabrovic_sponza; do
  [[ -f "$SCENES/$s.obj.gz" ]] || { echo "gpu_check: $SCENES/$s.obj.gz is missing" >&2; exit 2; }
done
GPU=cpu
if [[ $DRY != 1 ]]; then
  GPU=$(nvidia-smi --query-gpu=name --format=csv,noheader | head -1 | tr -c 'A-Za-z0-9\n' '-' | tr -s '-')
fi
OUT=${OUT:-bench/results/gpu-$(date +%Y%m%d)-${GPU%-}}
mkdir -p "$OUT"
B=${BUILD:-build/gpu}
CUDA=ON
[[ $DRY == 1 ]] && CUDA=AUTO
GEN=()
command -v ninja >/dev/null && GEN=(-G Ninja)
if [[ -z ${SKIP_BUILD:-} ]]; then  # SKIP_BUILD=1 with BUILD=<an existing build>: no configure
  cmake -S . -B "$B" "${GEN[@]}" -DCMAKE_BUILD_TYPE=Release -DRAYCODE_CUDA=$CUDA -DRAYCODE_BENCH=OFF \
    -DRAYCODE_EMBREE=OFF >/dev/null
  cmake --build "$B" -j "$(nproc)" --target raycode_cli test_gpu test_aila
fi
R=$B/bin/raycode
export RAYCODE_CACHE=${RAYCODE_CACHE:-$B/scene-cache}
if [[ $DRY != 1 ]]; then
  nvidia-smi --query-gpu=name,driver_version,memory.total,clocks.max.sm --format=csv > "$OUT/device.csv"
  "$B/test_gpu" --gtest_output=json:"$OUT/test_gpu.json"
fi
"$B/test_aila" --gtest_brief=1 --gtest_output=json:"$OUT/test_aila.json"
lscpu | grep -E 'Model name|^CPU\(s\)' > "$OUT/host.txt" || true
for scene in dabrovic_sponza conference; do
  for kind in primary diffuse inside; do
    rays="$OUT/rays_${scene}_$kind.npy"
    $R rays "$SCENES/$scene.obj.gz" --kind $kind --width "$SIDE" --height "$SIDE" --out "$rays"
    if [[ $DRY != 1 ]]; then
      # Kernel time, best of 5 after a warm-up, then the counting kernel's counters (--count).
      $R trace --scene "$SCENES/$scene.obj.gz" --rays "$rays" --method all --device gpu --repeat 5 \
        --count --stats "$OUT/gpu_${scene}_$kind.json"
    fi
    rm -f "$rays"
  done
  # The warp model of the same rays (CPU, 256x256: its ranking next to the measured rays/s).
  $R bench "$SCENES/$scene.obj.gz" --methods all --kinds primary,diffuse,inside --width "$WARP_SIDE" \
    --height "$WARP_SIDE" --repeat 1 --threads-list all --warp-model --no-embree \
    --json "$OUT/warp_${scene}.json" > "$OUT/warp_${scene}.txt"
done
echo "results in $OUT"
