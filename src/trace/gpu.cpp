#include "raycode/gpu.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <type_traits>
#include <vector>

#include "raycode/core/error.hpp"

#if defined(RAYCODE_HAVE_CUDA)
#include <cuda_runtime_api.h>

#include "raycode_cuda_launch.hpp"
#endif

namespace raycode {

#if defined(RAYCODE_HAVE_CUDA)
namespace {

void check(cudaError_t e, const char* what) {
  if (e != cudaSuccess) throw Error(fmt::format("CUDA: {}: {}", what, cudaGetErrorString(e)));
}

// A device copy of a host array (bytes), freed on scope exit.
struct DeviceBuffer {
  void* ptr = nullptr;
  explicit DeviceBuffer(size_t bytes, const void* host = nullptr) {
    if (bytes == 0) return;
    check(cudaMalloc(&ptr, bytes), "cudaMalloc");
    if (host) check(cudaMemcpy(ptr, host, bytes, cudaMemcpyHostToDevice), "cudaMemcpy");
  }
  ~DeviceBuffer() {
    if (ptr) cudaFree(ptr);
  }
  DeviceBuffer(const DeviceBuffer&) = delete;
  DeviceBuffer& operator=(const DeviceBuffer&) = delete;
};

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

bool gpu_available(std::string* why) {
  int n = 0;
  const cudaError_t e = cudaGetDeviceCount(&n);
  if (e != cudaSuccess || n == 0) {
    if (why) *why = fmt::format("no CUDA device: {}", e != cudaSuccess ? cudaGetErrorString(e) : "none found");
    return false;
  }
  return true;
}

std::string gpu_name() {
  std::string why;
  if (!gpu_available(&why)) return why;
  cudaDeviceProp p{};
  check(cudaGetDeviceProperties(&p, 0), "cudaGetDeviceProperties");
  return fmt::format("{}, sm_{}{}", p.name, p.major, p.minor);
}

GpuTiming gpu_trace(const Accel& a, std::span<const Ray> rays, std::span<Hit> hits,
                    const TraceOptions& options, int repeat, std::vector<RayCounters>* counters) {
  check_method(a, options.method, Device::Gpu);
  std::string why;
  if (!gpu_available(&why)) throw Error(why);
  if (hits.size() != rays.size()) throw Error("gpu_trace: hits and rays differ in length");
  if (rays.size() > 0xFFFFFFFFu) throw Error("gpu_trace: more than 2^32 rays");
  GpuTiming timing;
  auto t0 = std::chrono::steady_clock::now();
  // Every array of the accel goes to the device; the views point at the copies.
  std::vector<std::unique_ptr<DeviceBuffer>> arrays;
  const TraceViews v = make_trace_views(a, options.seed, [&](const auto& host) {
    using T = std::remove_cv_t<std::remove_reference_t<decltype(host[0])>>;
    arrays.push_back(std::make_unique<DeviceBuffer>(host.size() * sizeof(T), host.data()));
    return static_cast<const T*>(arrays.back()->ptr);
  });
  const DeviceBuffer d_rays(rays.size_bytes(), rays.data());
  const DeviceBuffer d_hits(hits.size_bytes());
  const DeviceBuffer d_counters(counters ? rays.size() * sizeof(RayCounters) : 0);
  timing.upload_ms = ms_since(t0);

  cudaEvent_t start, stop;
  check(cudaEventCreate(&start), "cudaEventCreate");
  check(cudaEventCreate(&stop), "cudaEventCreate");
  timing.kernel_ms = 1e30;
  for (int r = 0; r < std::max(1, repeat); ++r) {
    check(cudaEventRecord(start), "cudaEventRecord");
    if (!rays.empty() &&
        !launch_trace(options.method, options.mode == HitMode::Any, v,
                      static_cast<const Ray*>(d_rays.ptr), static_cast<Hit*>(d_hits.ptr),
                      uint32_t(rays.size()), static_cast<RayCounters*>(d_counters.ptr), nullptr))
      throw_unknown_method(options.method);
    check(cudaGetLastError(), "kernel launch");
    check(cudaEventRecord(stop), "cudaEventRecord");
    check(cudaEventSynchronize(stop), "kernel");
    float ms = 0;
    check(cudaEventElapsedTime(&ms, start, stop), "cudaEventElapsedTime");
    timing.kernel_ms = std::min(timing.kernel_ms, double(ms));
  }
  cudaEventDestroy(start);
  cudaEventDestroy(stop);
  t0 = std::chrono::steady_clock::now();
  if (!hits.empty())
    check(cudaMemcpy(hits.data(), d_hits.ptr, hits.size() * sizeof(Hit), cudaMemcpyDeviceToHost),
          "cudaMemcpy");
  if (counters) {
    counters->assign(rays.size(), RayCounters{});
    if (!rays.empty())
      check(cudaMemcpy(counters->data(), d_counters.ptr, rays.size() * sizeof(RayCounters),
                       cudaMemcpyDeviceToHost),
            "cudaMemcpy");
  }
  timing.download_ms = ms_since(t0);
  return timing;
}

#else  // built without CUDA

bool gpu_available(std::string* why) {
  if (why) *why = "raycode was built without CUDA (no nvcc at configure time)";
  return false;
}
std::string gpu_name() { return "raycode was built without CUDA"; }
GpuTiming gpu_trace(const Accel& a, std::span<const Ray>, std::span<Hit>, const TraceOptions& options,
                    int, std::vector<RayCounters>*) {
  check_method(a, options.method, Device::Gpu);
  throw Error("raycode was built without CUDA (no nvcc at configure time)");
}

#endif

}  // namespace raycode
