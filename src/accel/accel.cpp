#include "raycode/accel.hpp"

#include <fmt/format.h>

#include <chrono>

#include "raycode/build/tree_stats.hpp"
#include "raycode/core/error.hpp"
#include "raycode/layout/aila_layout.hpp"
#include "raycode/layout/raycode_layout.hpp"
#include "raycode/layout/raycode_sib_layout.hpp"
#include "raycode/layout/skip_layout.hpp"
#include "raycode/layout/wide_layout.hpp"

namespace raycode {

namespace {

// Whether one of `methods` traverses layout l (brute: Layout::None, the load-order triangles).
bool needs(const std::vector<Method>& methods, Layout l) {
  for (Method m : methods)
    if (layout_of(m) == l) return true;
  return false;
}

}  // namespace

Accel build_accel(const Scene& scene, Builder builder, const BuildOptions& options) {
  // The builder checks the triangles (build/top_down.hpp), so a scene made in code gets the
  // same error as one loaded from a file.
  const std::vector<Method>& methods = options.methods;
  for (Method m : methods)
    if (!is_known(m)) throw_unknown_method(m);  // before the build, not after it
  Accel a;
  a.builder = builder;
  a.triangle_count = static_cast<uint32_t>(scene.triangles.size());
  const auto t0 = std::chrono::steady_clock::now();
  switch (builder) {
    case Builder::Sah: a.tree = build_sah(scene.triangles, options.sah); break;
    case Builder::Median: a.tree = build_median(scene.triangles, options.median); break;
    case Builder::Sbvh: a.tree = build_sbvh(scene.triangles, options.sbvh); break;
  }
  const auto t1 = std::chrono::steady_clock::now();
  validate(a.tree, a.triangle_count);
  const SahCosts costs = builder == Builder::Sbvh ? options.sbvh.sah.costs : options.sah.costs;
  a.stats = compute_tree_stats(a.tree, scene.triangles, costs, options.with_epo);
  a.stats.build_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
  a.stats.peak_bytes = a.tree.peak_bytes;

  if (needs(methods, Layout::None)) a.triangles = scene.triangles;
  a.ref_tris.reserve(a.tree.refs.size());
  a.ref_prims = a.tree.refs;
  for (uint32_t r : a.tree.refs) a.ref_tris.push_back(scene.triangles[r]);
  const uint32_t refs = static_cast<uint32_t>(a.ref_tris.size());
  // Each layout asked for is made and checked before the next, so that a limit or a failed
  // allocation stops the build before the memory of the later ones is spent.
  if (needs(methods, Layout::Bvh32)) {
    a.bvh32 = make_bvh32(a.tree);
    validate(a.bvh32, refs);
  }
  if (needs(methods, Layout::SkipFixed)) {
    a.skip_fixed = make_skip_layout(a.tree, SkipOrder::Fixed);
    validate(a.skip_fixed, refs);
  }
  if (needs(methods, Layout::SkipRandom)) {
    a.skip_random = make_skip_layout(a.tree, SkipOrder::Random, kSkipRandomSeed);
    validate(a.skip_random, refs);
  }
  if (needs(methods, Layout::RaycodeAxis)) {
    a.raycode_axis = make_raycode_layout(a.tree, MaskPolicy::Axis);
    validate(a.raycode_axis, refs, MaskPolicy::Axis);
  }
  if (needs(methods, Layout::RaycodeGeo)) {
    a.raycode_geo = make_raycode_layout(a.tree, MaskPolicy::Geo);
    validate(a.raycode_geo, refs, MaskPolicy::Geo);
  }
  if (needs(methods, Layout::RaycodeSib)) {
    // Past its (narrower) limits raycode-sib is left out, not the whole accel.
    a.raycode_sib = make_raycode_sib_layout(a.tree, nullptr, &a.raycode_sib_unavailable);
    validate(a.raycode_sib, refs);
  }
  if (needs(methods, Layout::Aila64)) {
    a.aila = make_aila_layout(a.tree, nullptr, &a.aila_unavailable);
    validate(a.aila, refs);
  }
  const bool wide4 = needs(methods, Layout::Wide4), wide8 = needs(methods, Layout::Wide8);
  if (wide4 || wide8) {
    // Past the blocks' limits the wide methods are left out, not the whole accel.
    const auto w0 = std::chrono::steady_clock::now();
    WideLeaves leaves = make_wide_leaves(a.tree, a.ref_tris, a.ref_prims, &a.wide_unavailable);
    if (a.wide_unavailable.empty()) {
      if (wide4) {
        a.wide4 = make_wide_layout<4>(a.tree, leaves);
        validate(a.wide4, leaves.blocks, refs);
      }
      if (wide8) {
        a.wide8 = make_wide_layout<8>(a.tree, leaves);
        validate(a.wide8, leaves.blocks, refs);
      }
      a.wide_blocks = std::move(leaves.blocks);
    }
    a.wide_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - w0).count();
  }
  return a;
}

namespace {

// The nodes of layout l of a (0 for Layout::None).
uint64_t layout_size(const Accel& a, Layout l) {
  switch (l) {
    case Layout::None: return 0;
    case Layout::Bvh32: return a.bvh32.size();
    case Layout::SkipFixed: return a.skip_fixed.size();
    case Layout::SkipRandom: return a.skip_random.size();
    case Layout::RaycodeAxis: return a.raycode_axis.size();
    case Layout::RaycodeGeo: return a.raycode_geo.size();
    case Layout::RaycodeSib: return a.raycode_sib.size();
    case Layout::Aila64: return a.aila.size();
    case Layout::Wide4: return a.wide4.size();
    case Layout::Wide8: return a.wide8.size();
  }
  return 0;
}

}  // namespace

uint64_t Accel::layout_nodes(Method m) const {
  if (!is_known(m)) throw_unknown_method(m);
  return layout_size(*this, layout_of(m));
}

uint32_t node_bytes(Layout l) {
  switch (l) {
    case Layout::None: return 0;
    case Layout::Aila64: return sizeof(AilaNode);
    case Layout::Wide4: return sizeof(WideNode4);
    case Layout::Wide8: return sizeof(WideNode8);
    default: return 32;
  }
}

uint64_t Accel::layout_bytes(Method m) const { return layout_nodes(m) * node_bytes(layout_of(m)); }

uint64_t Accel::triangle_bytes(Method m) const {
  if (!is_known(m)) throw_unknown_method(m);
  if (m == Method::Brute) return triangles.size() * sizeof(Triangle);
  if (wide_width(m) != 0) return wide_blocks.size() * sizeof(WideTriangles4);
  return ref_tris.size() * sizeof(Triangle) + ref_prims.size() * sizeof(uint32_t);
}

void check_method(const Accel& accel, Method m, Device device) {
  if (!is_known(m)) throw_unknown_method(m);
  check_runs_on(m, device);
  const Layout l = layout_of(m);
  if (l == Layout::Aila64 && !accel.tree.empty() && accel.aila.empty() &&
      !accel.aila_unavailable.empty())
    throw Error(
        fmt::format("method '{}' is unavailable: {}", method_id(m), accel.aila_unavailable));
  if (wide_width(m) != 0 && !accel.tree.empty() && !accel.wide_unavailable.empty())
    throw Error(
        fmt::format("method '{}' is unavailable: {}", method_id(m), accel.wide_unavailable));
  if (l == Layout::RaycodeSib && !accel.tree.empty() && accel.raycode_sib.empty() &&
      !accel.raycode_sib_unavailable.empty())
    throw Error(fmt::format("method '{}' is unavailable: {}", method_id(m),
                            accel.raycode_sib_unavailable));
  if (l != Layout::None && !accel.tree.empty() && layout_size(accel, l) == 0)
    throw Error(fmt::format("method '{}' is unavailable: the accel has no {} layout", method_id(m),
                            layout_id(l)));
  if (m == Method::Brute && accel.triangles.size() != accel.triangle_count)
    throw Error(
        fmt::format("method 'brute' is unavailable: the accel has {} of its {} triangles "
                    "in load order (brute was not among the methods it was built for)",
                    accel.triangles.size(), accel.triangle_count));
  // Every traversal keeps per-level state of kMaxDepth entries: the stacks hold kMaxDepth
  // entries, the trail methods one bit per level in 64-bit registers. build_accel's validate()
  // already bounds the depth; this catches an accel assembled by hand with its stats.
  if (l != Layout::None && accel.stats.depth > kMaxDepth)
    throw Error(fmt::format("method '{}' supports trees of at most {} levels; this tree has {}",
                            method_id(m), kMaxDepth, accel.stats.depth));
}

}  // namespace raycode
