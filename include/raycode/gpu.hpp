#pragma once
// Tracing on an NVIDIA GPU: the same per-ray body (traverse/trace_ray.hpp) as the CPU tracer, launched
// by the thin kernels in cuda/. Host only.
#include <span>
#include <string>
#include <vector>

#include "raycode/accel.hpp"
#include "raycode/geom/ray.hpp"
#include "raycode/trace.hpp"

namespace raycode {

// True when raycode was built with CUDA and a device is present; otherwise false with the
// reason in *why (e.g. "built without CUDA", "no CUDA device: ...").
bool gpu_available(std::string* why = nullptr);
// A description of device 0 ("NVIDIA H100 80GB HBM3, sm_90"), or the reason there is none.
std::string gpu_name();

struct GpuTiming {
  double upload_ms = 0, kernel_ms = 0, download_ms = 0;  // kernel_ms: best of `repeat`
};

// Uploads the accel's layouts and the rays, traces with options.method/mode (threads ignored),
// downloads the hits. When counters is non-null the counting kernel runs instead of the plain
// one and the per-ray counters come back too (as trace() gives them on the CPU; gpu-stack-aila's
// depend on the warp, its speculation). Throws Error when no GPU is available or a CUDA call
// fails, and check_method's errors for Device::Gpu.
GpuTiming gpu_trace(const Accel& accel, std::span<const Ray> rays, std::span<Hit> hits,
                    const TraceOptions& options, int repeat = 1,
                    std::vector<RayCounters>* counters = nullptr);

}  // namespace raycode
