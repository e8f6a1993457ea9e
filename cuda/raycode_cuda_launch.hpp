#pragma once
// The launcher the host side (src/gpu.cpp) calls; defined in trace_kernels.cu.
#include <cuda_runtime_api.h>

#include <cstdint>

#include "raycode/traverse/trace_ray.hpp"

namespace raycode {
bool launch_trace(Method m, bool any_hit, const TraceViews& v, const Ray* rays, Hit* hits,
                  uint32_t n, cudaStream_t stream);
}  // namespace raycode
