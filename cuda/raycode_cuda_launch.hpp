#pragma once
// The launcher the host side (src/trace/gpu.cpp) calls; defined in trace_kernels.cu.
#include <cuda_runtime_api.h>

#include <cstdint>

#include "raycode/traverse/trace_ray.hpp"

namespace raycode {
// Launches trace_ray<m> over n rays; false (nothing launched) when m is not in the method table.
// counters non-null: the counting kernel, which writes each ray's counters there.
bool launch_trace(Method m, bool any_hit, const TraceViews& v, const Ray* rays, Hit* hits,
                  uint32_t n, RayCounters* counters, cudaStream_t stream);
}  // namespace raycode
