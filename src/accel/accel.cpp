#include "raycode/accel.hpp"

#include <chrono>

#include "raycode/build/tree_stats.hpp"
#include "raycode/core/error.hpp"

namespace raycode {

Accel build_accel(const Scene& scene, Builder builder, const BuildOptions& options) {
  check_scene(scene);
  Accel a;
  a.builder = builder;
  a.triangle_count = static_cast<uint32_t>(scene.triangles.size());
  a.triangles = scene.triangles;
  const auto t0 = std::chrono::steady_clock::now();
  switch (builder) {
    case Builder::Sah: a.tree = build_sah(scene.triangles, options.sah); break;
    case Builder::Median: a.tree = build_median(scene.triangles, options.median); break;
    case Builder::Sbvh: a.tree = build_sbvh(scene.triangles, options.sbvh); break;
  }
  const auto t1 = std::chrono::steady_clock::now();
  validate(a.tree, a.triangle_count);
  const SahCosts costs = builder == Builder::Sbvh ? options.sbvh.sah.costs : options.sah.costs;
  // The builder's own figure when it reports one (SBVH), else the SAH builder's estimate.
  const uint64_t peak = a.tree.peak_bytes ? a.tree.peak_bytes
                        : builder == Builder::Sah ? sah_peak_bytes(scene.triangles.size())
                                                  : 0;
  a.stats = compute_tree_stats(a.tree, scene.triangles, costs, options.with_epo);
  a.stats.build_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
  a.stats.peak_bytes = peak;

  a.ref_tris.reserve(a.tree.refs.size());
  a.ref_prims = a.tree.refs;
  for (uint32_t r : a.tree.refs) a.ref_tris.push_back(scene.triangles[r]);
  a.bvh32 = make_bvh32(a.tree);
  validate(a.bvh32, static_cast<uint32_t>(a.ref_tris.size()));
  make_stackless_layouts(a);
  return a;
}

uint64_t Accel::layout_nodes(Method m) const {
  switch (m) {
    case Method::Brute: return 0;
    case Method::StackDist:
    case Method::StackAxis:
    case Method::StackNaive:
    case Method::StackRandom: return bvh32.size();
    default: return stackless_layout_nodes(*this, m);
  }
}

uint64_t Accel::layout_bytes(Method m) const { return layout_nodes(m) * 32u; }

}  // namespace raycode
