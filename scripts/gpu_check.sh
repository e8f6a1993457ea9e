#!/usr/bin/env bash
# One GPU session's work, under 5 minutes on an H100/H200 machine: build with CUDA, run the GPU
# tests (CUDA kernels against the CPU tracer), then time every method on the GPU and on the CPU
# on the same rays. Results: JSON under $OUT (default bench/results/gpu-<date>/).
#   scripts/gpu_check.sh [SCENE]
set -euo pipefail
cd "$(dirname "$0")/.."
SCENE=${1:-proc:atrium}
OUT=${OUT:-bench/results/gpu-$(date +%Y%m%d)}
mkdir -p "$OUT"
B=build/gpu
cmake -S . -B $B -G Ninja -DCMAKE_BUILD_TYPE=Release -DRAYCODE_CUDA=ON -DRAYCODE_BENCH=OFF >/dev/null
cmake --build $B -j "$(nproc)" --target raycode_cli test_gpu
nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv > "$OUT/device.csv" || true
$B/test_gpu --gtest_output=json:"$OUT/test_gpu.json"
R=$B/bin/raycode
for kind in primary diffuse inside; do
  $R rays "$SCENE" --kind $kind --width 1024 --height 1024 --out "$OUT/rays_$kind.npy"
  $R trace --scene "$SCENE" --rays "$OUT/rays_$kind.npy" --method all --device gpu --repeat 5 \
    --stats "$OUT/gpu_$kind.json"
  $R trace --scene "$SCENE" --rays "$OUT/rays_$kind.npy" --method all --device cpu --repeat 2 \
    --stats "$OUT/cpu_$kind.json"
  rm -f "$OUT/rays_$kind.npy"
done
echo "results in $OUT"
