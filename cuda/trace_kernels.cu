// One thin __global__ wrapper: one thread per ray, the body is trace_ray (traverse/trace_ray.hpp),
// the same code the CPU batch tracer runs (trace_one; the counting build with Counting). Every
// method runs as Aila & Laine's persistent warps (persistent_kernel), so that the methods'
// kernel times compare traversals, not launch shapes.
#include <cuda_runtime.h>

#include <type_traits>

#include "raycode/traverse/trace_ray.hpp"
#include "raycode_cuda_launch.hpp"

namespace raycode {

// One ray: the body of every kernel. Counting also writes the ray's counters.
template <Method M, class HitKind, class CountKind>
__device__ void trace_one(const TraceViews& v, const Ray* rays, Hit* hits, RayCounters* counters,
                          uint32_t i) {
  Counters<CountKind> ctr;
  Hit h;
  trace_ray<M, HitKind, CountKind>(v, rays[i], i, h, ctr);
  hits[i] = h;
  if constexpr (std::is_same_v<CountKind, Counting>) counters[i] = ctr.c;
}

// The next unclaimed ray of a persistent launch.
__device__ uint32_t g_next_ray;

// Persistent threads (Aila & Laine, HPG 2009, section 4): only as many warps as the device holds
// at once are launched; each claims the next 32 rays whenever all its lanes are done, so warps
// that finish early take more work instead of idling until the grid drains. The claim is
// warp-uniform, so every lane leaves the loop together.
template <Method M, class HitKind, class CountKind>
__global__ void persistent_kernel(TraceViews v, const Ray* rays, Hit* hits, RayCounters* counters,
                                  uint32_t n) {
  const uint32_t lane = threadIdx.x & 31u;
  for (;;) {
    uint32_t base = 0;
    if (lane == 0) base = atomicAdd(&g_next_ray, 32u);
    base = __shfl_sync(0xFFFFFFFFu, base, 0);
    if (base >= n) return;
    const uint32_t i = base + lane;
    if (i < n) trace_one<M, HitKind, CountKind>(v, rays, hits, counters, i);
    __syncwarp();
  }
}

template <Method M, class HitKind, class CountKind>
static void launch_persistent(const TraceViews& v, const Ray* rays, Hit* hits, uint32_t n,
                              RayCounters* counters, cudaStream_t s) {
  constexpr int block = 128;  // a multiple of the warp size: every warp is whole
  int device = 0, sms = 1, per_sm = 1;
  cudaGetDevice(&device);
  cudaDeviceGetAttribute(&sms, cudaDevAttrMultiProcessorCount, device);
  cudaOccupancyMaxActiveBlocksPerMultiprocessor(&per_sm, persistent_kernel<M, HitKind, CountKind>,
                                                block, 0);
  const uint32_t zero = 0;
  cudaMemcpyToSymbolAsync(g_next_ray, &zero, sizeof zero, 0, cudaMemcpyHostToDevice, s);
  const uint32_t grid = uint32_t(sms) * uint32_t(per_sm > 0 ? per_sm : 1);
  persistent_kernel<M, HitKind, CountKind><<<grid, block, 0, s>>>(v, rays, hits, counters, n);
}

template <Method M, class HitKind>
static void launch_kind(const TraceViews& v, const Ray* rays, Hit* hits, uint32_t n,
                        RayCounters* counters, cudaStream_t s) {
  if (counters)
    launch_persistent<M, HitKind, Counting>(v, rays, hits, n, counters, s);
  else
    launch_persistent<M, HitKind, Plain>(v, rays, hits, n, counters, s);
}

bool launch_trace(Method m, bool any_hit, const TraceViews& v, const Ray* rays, Hit* hits,
                  uint32_t n, RayCounters* counters, cudaStream_t stream) {
  return dispatch_method(m, [&](auto method) {
    constexpr Method M = decltype(method)::value;
    if (any_hit)
      launch_kind<M, AnyHit>(v, rays, hits, n, counters, stream);
    else
      launch_kind<M, ClosestHit>(v, rays, hits, n, counters, stream);
  });
}

}  // namespace raycode
