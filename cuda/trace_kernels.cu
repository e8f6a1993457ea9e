// Thin __global__ wrappers: one thread per ray, the body is trace_ray (traverse/trace_ray.hpp), the
// same code the CPU batch tracer runs.
#include <cuda_runtime.h>

#include "raycode/traverse/trace_ray.hpp"
#include "raycode_cuda_launch.hpp"

namespace raycode {

template <Method M, class HitKind>
__global__ void trace_kernel(TraceViews v, const Ray* rays, Hit* hits, uint32_t n) {
  const uint32_t i = blockIdx.x * blockDim.x + threadIdx.x;
  if (i >= n) return;
  Counters<Plain> ctr;
  Hit h;
  trace_ray<M, HitKind, Plain>(v, rays[i], i, h, ctr);
  hits[i] = h;
}

template <Method M>
static void launch(bool any_hit, const TraceViews& v, const Ray* rays, Hit* hits, uint32_t n,
                   cudaStream_t s) {
  const uint32_t block = 128, grid = (n + block - 1) / block;
  if (any_hit)
    trace_kernel<M, AnyHit><<<grid, block, 0, s>>>(v, rays, hits, n);
  else
    trace_kernel<M, ClosestHit><<<grid, block, 0, s>>>(v, rays, hits, n);
}

bool launch_trace(Method m, bool any_hit, const TraceViews& v, const Ray* rays, Hit* hits,
                  uint32_t n, cudaStream_t stream) {
  return dispatch_method(m, [&](auto method) {
    launch<decltype(method)::value>(any_hit, v, rays, hits, n, stream);
  });
}

}  // namespace raycode
