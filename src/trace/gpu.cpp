#include "raycode/gpu.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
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

// A device copy of a host array, freed on scope exit.
template <class T>
struct DeviceArray {
  T* ptr = nullptr;
  size_t n = 0;
  DeviceArray() = default;
  explicit DeviceArray(size_t count) : n(count) {
    if (n) check(cudaMalloc(reinterpret_cast<void**>(&ptr), n * sizeof(T)), "cudaMalloc");
  }
  DeviceArray(const T* host, size_t count) : DeviceArray(count) {
    if (n) check(cudaMemcpy(ptr, host, n * sizeof(T), cudaMemcpyHostToDevice), "cudaMemcpy");
  }
  ~DeviceArray() {
    if (ptr) cudaFree(ptr);
  }
  DeviceArray(const DeviceArray&) = delete;
  DeviceArray& operator=(const DeviceArray&) = delete;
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
                    const TraceOptions& options, int repeat) {
  std::string why;
  if (!gpu_available(&why)) throw Error(why);
  if (hits.size() != rays.size()) throw Error("gpu_trace: hits and rays differ in length");
  if (rays.size() > 0xFFFFFFFFu) throw Error("gpu_trace: more than 2^32 rays");
  GpuTiming timing;
  auto t0 = std::chrono::steady_clock::now();
  DeviceArray<Bvh32Node> bvh32(a.bvh32.data(), a.bvh32.size());
  DeviceArray<SkipNode> skip_fixed(a.skip_fixed.data(), a.skip_fixed.size());
  DeviceArray<SkipNode> skip_random(a.skip_random.data(), a.skip_random.size());
  DeviceArray<RayCodeNode> rc_axis(a.raycode_axis.data(), a.raycode_axis.size());
  DeviceArray<RayCodeNode> rc_geo(a.raycode_geo.data(), a.raycode_geo.size());
  DeviceArray<Triangle> ref_tris(a.ref_tris.data(), a.ref_tris.size());
  DeviceArray<uint32_t> ref_prims(a.ref_prims.data(), a.ref_prims.size());
  DeviceArray<Triangle> tris(a.triangles.data(), a.triangles.size());
  DeviceArray<Ray> d_rays(rays.data(), rays.size());
  DeviceArray<Hit> d_hits(hits.size());
  timing.upload_ms = ms_since(t0);

  TraceViews v;
  v.bvh32 = {bvh32.ptr, uint32_t(bvh32.n)};
  v.skip_fixed = {skip_fixed.ptr, uint32_t(skip_fixed.n)};
  v.skip_random = {skip_random.ptr, uint32_t(skip_random.n)};
  v.raycode_axis = {rc_axis.ptr, uint32_t(rc_axis.n)};
  v.raycode_geo = {rc_geo.ptr, uint32_t(rc_geo.n)};
  v.ref_tris = ref_tris.ptr;
  v.ref_prims = ref_prims.ptr;
  v.tris = tris.ptr;
  v.triangle_count = a.triangle_count;
  v.seed = options.seed;

  cudaEvent_t start, stop;
  check(cudaEventCreate(&start), "cudaEventCreate");
  check(cudaEventCreate(&stop), "cudaEventCreate");
  timing.kernel_ms = 1e30;
  for (int r = 0; r < std::max(1, repeat); ++r) {
    check(cudaEventRecord(start), "cudaEventRecord");
    if (!rays.empty())
      launch_trace(options.method, options.mode == HitMode::Any, v, d_rays.ptr, d_hits.ptr,
                   uint32_t(rays.size()), nullptr);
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
  timing.download_ms = ms_since(t0);
  return timing;
}

#else  // built without CUDA

bool gpu_available(std::string* why) {
  if (why) *why = "raycode was built without CUDA (no nvcc at configure time)";
  return false;
}
std::string gpu_name() { return "raycode was built without CUDA"; }
GpuTiming gpu_trace(const Accel&, std::span<const Ray>, std::span<Hit>, const TraceOptions&, int) {
  throw Error("raycode was built without CUDA (no nvcc at configure time)");
}

#endif

}  // namespace raycode
