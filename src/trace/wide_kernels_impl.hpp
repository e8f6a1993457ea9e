#pragma once
// The body of each ISA's table (wide_kernels.hpp): trace_ray (traverse/trace_ray.hpp) with that
// ISA's operations, per method, hit mode and counting kind. Included once by each per-ISA
// translation unit; unnamed namespace, so each unit's instances are its own.
#include "raycode/trace.hpp"
#include "raycode/traverse/trace_ray.hpp"
#include "trace/wide_kernels.hpp"

namespace raycode {
namespace {

// flatten: everything the traversal calls is inlined here, compiled for this unit's ISA, so no
// out-of-line copy of a shared inline function is emitted from a unit built for a wider ISA.
template <Method M, class HitKind, class CountKind, class Ops>
__attribute__((flatten)) void trace_wide_run(const TraceViews& v, const Ray* rays, Hit* hits,
                                             RayCounters* counters, size_t n) {
  for (size_t i = 0; i < n; ++i) {
    Counters<CountKind> ctr;
    trace_ray<M, HitKind, CountKind, Ops>(v, rays[i], i, hits[i], ctr);
    if constexpr (!is_plain<CountKind>) counters[i] = ctr.c;
  }
}

template <Method M, class Ops>
void fill_wide_kernels(WideKernels& k) {
  auto& row = k.fn[wide_method_index(M)];
  row[0][0] = &trace_wide_run<M, ClosestHit, Plain, Ops>;
  row[0][1] = &trace_wide_run<M, ClosestHit, Counting, Ops>;
  row[1][0] = &trace_wide_run<M, AnyHit, Plain, Ops>;
  row[1][1] = &trace_wide_run<M, AnyHit, Counting, Ops>;
}

template <class Ops>
WideKernels make_wide_kernels() {
  WideKernels k{};
  // Every wide method of the table.
#define RAYCODE_WIDE_KERNELS(name, ...) \
  if constexpr (wide_width(Method::name) != 0) fill_wide_kernels<Method::name, Ops>(k);
  RAYCODE_METHODS(RAYCODE_WIDE_KERNELS)
#undef RAYCODE_WIDE_KERNELS
  return k;
}

}  // namespace
}  // namespace raycode
