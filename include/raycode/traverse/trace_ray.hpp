#pragma once
// One ray through one method: the body shared unchanged by the CPU batch tracer
// (src/trace/trace.cpp) and the CUDA kernels (cuda/), instantiated per method by
// dispatch_method (method_id.hpp). Each method's traversal is its own header under traverse/.
#include <cstdint>

#include "raycode/geom/ray.hpp"
#include "raycode/geom/slab.hpp"
#include "raycode/layout/layouts.hpp"
#include "raycode/traverse/brute.hpp"
#include "raycode/traverse/dist_trail.hpp"
#include "raycode/traverse/hapala.hpp"
#include "raycode/traverse/method_id.hpp"
#include "raycode/traverse/raycode.hpp"
#include "raycode/traverse/raycode_sib.hpp"
#include "raycode/traverse/raycode_trail.hpp"
#include "raycode/traverse/skip.hpp"
#include "raycode/traverse/stack_aila.hpp"
#include "raycode/traverse/stack_axis.hpp"
#include "raycode/traverse/stack_dist.hpp"
#include "raycode/traverse/stack_naive.hpp"
#include "raycode/traverse/tags.hpp"
#include "raycode/traverse/triangle_leaf.hpp"
#include "raycode/traverse/wide_leaf.hpp"
#include "raycode/traverse/wide_ops.hpp"
#include "raycode/traverse/wide_raycode.hpp"
#include "raycode/traverse/wide_stack.hpp"

namespace raycode {

// Device-copyable pointers to everything a method may need.
struct TraceViews {
  LayoutViews layouts;                  // every layout's nodes: view<L>(layouts) (layouts.hpp)
  const Triangle* ref_tris = nullptr;   // per reference
  const uint32_t* ref_prims = nullptr;  // per reference
  uint32_t ref_count = 0;               // entries of ref_tris and ref_prims
  const Triangle* tris = nullptr;       // load order (brute)
  uint32_t triangle_count = 0;
  uint64_t seed = 1;                    // stack-random
};

// Ops: the SIMD operations of the wide methods (traverse/wide_ops.hpp); the scalar ones unless
// the CPU tracer's per-ISA code passes its own (src/trace/wide_kernels.hpp).
template <Method M, class HitKind, class CountKind, class Ops = ScalarWideOps>
RAYCODE_HD inline void trace_ray(const TraceViews& v, const Ray& ray, uint64_t ray_index, Hit& hit,
                                 Counters<CountKind>& ctr) {
  hit = Hit{};
  if (ray_problem(ray)) return;  // an unusable ray is a miss (geom/ray.hpp)
  float tmax = ray.tmax;
  if constexpr (wide_width(M) != 0) {
    constexpr uint32_t N = wide_width(M);
    const WideView<N> wv = view<layout_of(M)>(v.layouts);
    const WatertightRay wr = make_watertight_ray(ray);
    WideTriangleLeaf<HitKind, CountKind, typename Ops::Triangles> leaf{
        wv.blocks, wv.block_count, typename Ops::Triangles(wr), ray.tmin, &hit, &ctr};
    const BoxRay br = make_box_ray(ray);
    const typename Ops::template Boxes<N> boxes(br);
    if constexpr (method_row(M).state == TraversalState::Stack)
      traverse_wide_stack<N, HitKind>(wv, boxes, br, ray.tmin, tmax, leaf, ctr);
    else
      traverse_wide_raycode<N, HitKind>(wv, boxes, br, ray.tmin, tmax, leaf, ctr);
    return;
  }
  const bool by_ref = M != Method::Brute;
  TriangleLeaf<HitKind, CountKind> leaf{by_ref ? v.ref_tris : v.tris, by_ref ? v.ref_prims : nullptr,
                                        by_ref ? v.ref_count : v.triangle_count,
                                        make_watertight_ray(ray), ray.tmin, &hit, &ctr};
  const BoxRay br = make_box_ray(ray);
  [[maybe_unused]] const auto nodes = view<layout_of(M)>(v.layouts);  // the layout M traverses
  if constexpr (M == Method::Brute) {
    traverse_brute<HitKind>(v.triangle_count, tmax, leaf, ctr);
  } else if constexpr (M == Method::StackDist) {
    traverse_stack_dist<HitKind>(nodes, br, ray.tmin, tmax, leaf, ctr);
  } else if constexpr (M == Method::StackAxis) {
    traverse_stack_own_box<HitKind>(nodes, br, ray.tmin, tmax, leaf, ctr, AxisOrder{});
  } else if constexpr (M == Method::StackNaive) {
    traverse_stack_own_box<HitKind>(nodes, br, ray.tmin, tmax, leaf, ctr, FixedOrder{});
  } else if constexpr (M == Method::StackRandom) {
    traverse_stack_own_box<HitKind>(nodes, br, ray.tmin, tmax, leaf, ctr,
                                    RandomOrder(v.seed, ray_index));
  } else if constexpr (M == Method::SkipFixed) {
    traverse_skip<HitKind>(nodes, br, ray.tmin, tmax, leaf, ctr);
  } else if constexpr (M == Method::SkipRandom) {
    traverse_skip<HitKind>(nodes, br, ray.tmin, tmax, leaf, ctr);
  } else if constexpr (M == Method::RaycodeAxis) {
    traverse_raycode<HitKind>(nodes, br, ray.tmin, tmax, leaf, ctr);
  } else if constexpr (M == Method::RaycodeGeo) {
    traverse_raycode<HitKind>(nodes, br, ray.tmin, tmax, leaf, ctr);
  } else if constexpr (M == Method::RaycodeTrail) {
    traverse_raycode_trail<HitKind>(nodes, br, ray.tmin, tmax, leaf, ctr);
  } else if constexpr (M == Method::DistTrail) {
    traverse_dist_trail<HitKind>(nodes, br, ray.tmin, tmax, leaf, ctr);
  } else if constexpr (M == Method::DistTrailShort) {
    traverse_dist_trail_short<HitKind>(nodes, br, ray.tmin, tmax, leaf, ctr);
  } else if constexpr (M == Method::RaycodeSib) {
    traverse_raycode_sib<HitKind>(nodes, br, ray.tmin, tmax, leaf, ctr);
  } else if constexpr (M == Method::Hapala) {
    traverse_hapala<HitKind>(nodes, br, ray.tmin, tmax, leaf, ctr);
  } else if constexpr (M == Method::GpuStackAila) {
    traverse_stack_aila<HitKind>(nodes, br, ray.tmin, tmax, leaf, ctr);
  } else if constexpr (wide_width(M) != 0) {
    // traced above
  } else {
    static_assert(sizeof(MethodTag<M>) == 0, "a row of RAYCODE_METHODS has no traversal here");
  }
}

}  // namespace raycode
