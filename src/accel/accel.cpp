#include "raycode/accel.hpp"

#include <fmt/format.h>

#include <chrono>

#include "raycode/build/tree_stats.hpp"
#include "raycode/core/error.hpp"
#include "raycode/layout/layout_table.hpp"

namespace raycode {

namespace {

// Whether one of `methods` traverses layout l (brute: Layout::None, the load-order triangles).
bool needs(const std::vector<Method>& methods, Layout l) {
  for (Method m : methods)
    if (layout_of(m) == l) return true;
  return false;
}

// Whether one of `methods` reads the per-reference triangles while tracing: every method of a
// binary layout does (TriangleLeaf over ref_tris); brute reads the load-order triangles and the
// wide methods their own leaf blocks (WideTriangles4), which are made from ref_tris once.
bool reads_ref_tris(const std::vector<Method>& methods) {
  for (Method m : methods)
    if (m != Method::Brute && wide_width(m) == 0) return true;
  return false;
}

// Frees a vector's memory, not only its elements.
template <class T>
void release(std::vector<T>& v) {
  std::vector<T>().swap(v);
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
  // Each layout asked for (and the one it is made from) is made and checked before the next, in
  // table order, so that a limit or a failed allocation stops the build before the memory of
  // the later ones is spent.
  bool needed[kLayoutCount] = {};
  for (Method m : methods) needed[uint32_t(layout_of(m))] = true;
  for (uint32_t l = kLayoutCount; l-- > 1;)
    if (needed[l]) needed[uint32_t(layout_from(Layout(l)))] = true;
  const LayoutInput input{a.tree, a.ref_tris, a.ref_prims, refs};
  // The wide leaf blocks are the last layout made from ref_tris (the table puts every layout
  // that reads them earlier; the wide node layouts read only the tree and the blocks), so when
  // no method traces ref_tris they go as soon as the blocks exist: the collapse, the peak of a
  // wide-only build, runs without them, and the accel keeps one copy of the triangles.
  const bool keep_ref_tris = reads_ref_tris(methods);
  for_each_layout([&](auto tag) {
    constexpr Layout L = decltype(tag)::value;
    if (needed[uint32_t(L)]) build_layout<L>(a.layouts, input);
    if (L == Layout::WideBlocks && !keep_ref_tris) {
      release(a.ref_tris);
      release(a.ref_prims);
    }
  });
  for_each_layout([&](auto tag) { finish_layout<decltype(tag)::value>(a.layouts); });
  return a;
}

uint64_t Accel::layout_nodes(Method m) const {
  if (!is_known(m)) throw_unknown_method(m);
  return stored_count(layouts, layout_of(m));
}

uint64_t Accel::layout_bytes(Method m) const { return layout_nodes(m) * node_bytes(layout_of(m)); }

uint64_t Accel::triangle_bytes(Method m) const {
  if (!is_known(m)) throw_unknown_method(m);
  if (m == Method::Brute) return triangles.size() * sizeof(Triangle);
  const Layout from = layout_from(layout_of(m));
  if (from != Layout::None) return stored_count(layouts, from) * node_bytes(from);
  return ref_tris.size() * sizeof(Triangle) + ref_prims.size() * sizeof(uint32_t);
}

double Accel::layout_ms(Method m) const {
  if (!is_known(m)) throw_unknown_method(m);
  const Layout l = layout_of(m), from = layout_from(l);
  return l == Layout::None ? 0.0 : layouts[l].build_ms + layouts[from].build_ms;
}

void check_method(const Accel& accel, Method m, Device device) {
  if (!is_known(m)) throw_unknown_method(m);
  check_runs_on(m, device);
  const Layout l = layout_of(m);
  if (l != Layout::None && !accel.tree.empty() && stored_count(accel.layouts, l) == 0) {
    const std::string& why = accel.layouts[l].unavailable;
    throw Error(why.empty() ? fmt::format("method '{}' is unavailable: the accel has no {} layout",
                                          method_id(m), layout_id(l))
                            : fmt::format("method '{}' is unavailable: {}", method_id(m), why));
  }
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
