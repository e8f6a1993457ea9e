#include "raycode/accel.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>

#include "raycode/build/tree_stats.hpp"
#include "raycode/core/error.hpp"
#include "raycode/layout/layout_table.hpp"
#include "raycode/layout/wide_layout.hpp"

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

// The builder config c, or with `cut` (BuildOptions::cut_at_wide_leaves) one that never splits a
// node of at most kWideLeafRefs references: a node's split depends on its references only, so
// the nodes above are those of the full build.
SahConfig leaf_floor(SahConfig c, bool cut) {
  if (cut) c.min_leaf_refs = std::max(c.min_leaf_refs, std::min(kWideLeafRefs, c.max_leaf_refs));
  return c;
}

// Frees a vector's memory, not only its elements.
template <class T>
void release(std::vector<T>& v) {
  std::vector<T>().swap(v);
}

// Makes the layouts of `methods` that a lacks (and brute's load-order triangles) from its tree
// and the scene's triangles: build_accel on a fresh accel, add_layouts on one traced before.
// A fresh accel keeps ref_tris when a method reads them; one traced before keeps those it has.
void make_layouts(Accel& a, const Scene& scene, const std::vector<Method>& methods, bool fresh) {
  if (needs(methods, Layout::None) && a.triangles.size() != a.triangle_count)
    a.triangles = scene.triangles;
  // Each layout asked for (and the one it is made from) is made and checked before the next, in
  // table order, so that a limit or a failed allocation stops the build before the memory of
  // the later ones is spent. A layout the accel holds, or left out for its limits, is not made
  // again; a From layout is made again for a new layout made from it, since finish() dropped
  // what that needs (the build is deterministic: the same blocks), into `made` and not kept.
  bool needed[kLayoutCount] = {};
  for (Method m : methods) {
    const Layout l = layout_of(m);
    const LayoutStore& s = a.layouts[l];
    if (l != Layout::None && !s.stored.has_value() && s.unavailable.empty())
      needed[uint32_t(l)] = true;
  }
  bool any = false;
  for (uint32_t l = kLayoutCount; l-- > 1;) {
    if (needed[l]) needed[uint32_t(layout_from(Layout(l)))] = true;
    any = any || needed[l];
  }
  if (!any && !fresh) return;
  const bool keep_ref_tris = reads_ref_tris(methods) || !a.ref_tris.empty();
  // An accel that traced only wide methods freed its per-reference triangles: they are made
  // again from the scene (ref_prims are the tree's refs).
  std::vector<Triangle> ref_tris;
  if (a.ref_tris.size() == a.tree.refs.size()) {
    ref_tris = std::move(a.ref_tris);
  } else {
    ref_tris.reserve(a.tree.refs.size());
    for (uint32_t r : a.tree.refs) {
      if (r >= scene.triangles.size())
        throw Error("add_layouts: the scene is not the one the accel was built from");
      ref_tris.push_back(scene.triangles[r]);
    }
  }
  a.ref_prims = a.tree.refs;
  const uint32_t refs = static_cast<uint32_t>(ref_tris.size());
  const LayoutInput input{a.tree, ref_tris, a.ref_prims, refs};
  LayoutStores made;
  // The wide leaf blocks are the last layout made from ref_tris (the table puts every layout
  // that reads them earlier; the wide node layouts read only the tree and the blocks), so when
  // no method traces ref_tris they go as soon as the blocks exist: the collapse, the peak of a
  // wide-only build, runs without them, and the accel keeps one copy of the triangles.
  for_each_layout([&](auto tag) {
    constexpr Layout L = decltype(tag)::value;
    if (needed[uint32_t(L)]) build_layout<L>(made, input);
    if (L == Layout::WideBlocks && !keep_ref_tris) {
      release(ref_tris);
      release(a.ref_prims);
    }
  });
  for_each_layout([&](auto tag) { finish_layout<decltype(tag)::value>(made); });
  for (uint32_t l = 1; l < kLayoutCount; ++l)
    if (needed[l] && !a.layouts.of[l].stored.has_value() && a.layouts.of[l].unavailable.empty())
      a.layouts.of[l] = std::move(made.of[l]);
  if (keep_ref_tris) a.ref_tris = std::move(ref_tris);
}

}  // namespace

bool wide_methods_only(const std::vector<Method>& methods) {
  for (Method m : methods)
    if (wide_width(m) == 0) return false;
  return !methods.empty();
}

void add_layouts(Accel& accel, const Scene& scene, const std::vector<Method>& methods) {
  for (Method m : methods)
    if (!is_known(m)) throw_unknown_method(m);
  if (scene.triangles.size() != accel.triangle_count)
    throw Error(fmt::format("add_layouts: the scene has {} triangles, the accel was built from {}",
                            scene.triangles.size(), accel.triangle_count));
  if (accel.cut_at_wide_leaves)
    for (Method m : methods)
      if (wide_width(m) == 0 && !has_layout(accel, m))
        throw Error(fmt::format(
            "add_layouts: method '{}' is unavailable: this accel's tree stops at the wide leaves "
            "(BuildOptions::cut_at_wide_leaves); build it again without that for other methods",
            method_id(m)));
  make_layouts(accel, scene, methods, false);
}

bool has_layout(const Accel& accel, Method m) {
  const Layout l = layout_of(m);
  if (l == Layout::None) return accel.triangles.size() == accel.triangle_count;
  return accel.tree.empty() || accel.layouts[l].stored.has_value() ||
         !accel.layouts[l].unavailable.empty();
}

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
  const bool cut = options.cut_at_wide_leaves;
  if (cut && !wide_methods_only(methods))
    throw Error("BuildOptions::cut_at_wide_leaves needs methods that are all wide ones");
  a.cut_at_wide_leaves = cut;
  switch (builder) {
    case Builder::Sah: a.tree = build_sah(scene.triangles, leaf_floor(options.sah, cut)); break;
    case Builder::Median: a.tree = build_median(scene.triangles, options.median); break;
    case Builder::Sbvh: {
      SbvhConfig sbvh = options.sbvh;
      sbvh.sah = leaf_floor(sbvh.sah, cut);
      a.tree = build_sbvh(scene.triangles, sbvh);
      break;
    }
  }
  const auto t1 = std::chrono::steady_clock::now();
  validate(a.tree, a.triangle_count);
  const SahCosts costs = builder == Builder::Sbvh ? options.sbvh.sah.costs : options.sah.costs;
  a.stats = compute_tree_stats(a.tree, scene.triangles, costs, options.with_epo);
  a.stats.build_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
  a.stats.peak_bytes = a.tree.peak_bytes;

  make_layouts(a, scene, methods, true);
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
    throw Error(why.empty()
                    ? fmt::format("method '{0}' is unavailable: the accel was built without it; "
                                  "build with '{0}' among the methods (BuildOptions::methods, "
                                  "raycode.build(..., methods=[...])) or add it (add_layouts)",
                                  method_id(m))
                    : fmt::format("method '{}' is unavailable: {}", method_id(m), why));
  }
  if (m == Method::Brute && accel.triangles.size() != accel.triangle_count)
    throw Error(
        fmt::format("method 'brute' is unavailable: the accel has {} of its {} triangles "
                    "in load order (brute was not among the methods it was built for; build "
                    "with 'brute' among them or add it: add_layouts)",
                    accel.triangles.size(), accel.triangle_count));
  // Every traversal keeps per-level state of kMaxDepth entries: the stacks hold kMaxDepth
  // entries, the trail methods one bit per level in 64-bit registers. build_accel's validate()
  // already bounds the depth; this catches an accel assembled by hand with its stats.
  if (l != Layout::None && accel.stats.depth > kMaxDepth)
    throw Error(fmt::format("method '{}' supports trees of at most {} levels; this tree has {}",
                            method_id(m), kMaxDepth, accel.stats.depth));
}

}  // namespace raycode
