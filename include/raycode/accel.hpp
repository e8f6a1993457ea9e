#pragma once
// A scene's BVH: the build tree and the traversal layouts made from it (every layout, or those
// of the methods asked for). Host only.
#include <cstdint>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "raycode/build/median.hpp"
#include "raycode/build/sah.hpp"
#include "raycode/build/sbvh.hpp"
#include "raycode/core/node_array.hpp"
#include "raycode/geom/triangle.hpp"
#include "raycode/layout/binary_tree.hpp"
#include "raycode/layout/layout_table.hpp"
#include "raycode/method.hpp"
#include "raycode/scene.hpp"

namespace raycode {

struct BuildOptions {
  SahConfig sah{};
  MedianConfig median{};
  SbvhConfig sbvh{};
  bool with_epo = false;  // EPO costs a second pass over the tree; off by default
  // The methods the accel must serve: build_accel makes the layouts they traverse (layout_of)
  // and no other, and keeps the load-order triangles only for brute. Every method by default.
  // oracle_counts and the secondary kinds of generate_rays trace the standard layout: include
  // stack-dist for them. Nothing is built later unless add_layouts is called, so the accel can
  // be traced from many threads at once. (Python's raycode.build makes auto's layout alone and
  // the others on first use: python/src/accel.cpp.)
  std::vector<Method> methods = all_methods();
  // Stop the build at nodes of at most kWideLeafRefs (4) references, each of which the wide
  // layouts make one leaf whatever lies below it (layout/wide_layout.hpp): the same wide layouts,
  // bit for bit on SAH and median trees, from a tree of about 40% fewer nodes, so the build and
  // the collapse take less time and memory. Only when every method is a wide one (an Error
  // otherwise); such an accel holds no binary layout, add_layouts refuses one, and its stats
  // are those of the cut tree. raycode trace, render and query make their accels so when every
  // method they run is wide.
  bool cut_at_wide_leaves = false;
};

// Whether every one of `methods` traverses a wide layout (and there is one).
bool wide_methods_only(const std::vector<Method>& methods);

struct Accel {
  Builder builder = Builder::Sah;
  uint32_t triangle_count = 0;
  BinaryTree tree;
  TreeStats stats;
  std::vector<Triangle> triangles;  // the scene's triangles, load order (brute; else empty)
  std::vector<Triangle> ref_tris;   // the triangle of each reference, in refs order
  std::vector<uint32_t> ref_prims;  // the prim id of each reference
  bool cut_at_wide_leaves = false;  // built with BuildOptions::cut_at_wide_leaves
  // Every layout of the table (layout/layout_table.hpp), those asked for made: layouts[l]. A
  // layout past its limits is left empty, with the reason in layouts[l].unavailable.
  LayoutStores layouts;

  // The nodes of layout L (empty when it was not made); the non-const one makes an empty array
  // to be filled when there is none (tests assemble accels by hand).
  template <Layout L>
  const NodeArray<LayoutNode<L>>& nodes() const {
    return stored_nodes<L>(layouts[L]);
  }
  template <Layout L>
  NodeArray<LayoutNode<L>>& nodes() {
    return stored_nodes<L>(layouts[L]);
  }
  // Every layout's host nodes, as trace_ray sees them (make_trace_views adds the rest).
  LayoutViews host_views() const {
    LayoutViews v;
    for_each_layout([&](auto tag) {
      const auto& n = nodes<decltype(tag)::value>();
      v[decltype(tag)::value] = {n.data(), static_cast<uint32_t>(n.size())};
    });
    return v;
  }
  // The typed view of layout L over the host nodes.
  template <Layout L>
  typename LayoutTraits<L>::View view() const {
    return raycode::view<L>(host_views());
  }
  // The view of a node array of one of the flat layouts (nodes and count), e.g. one made in a
  // test with make_raycode_layout.
  template <class Node>
  static auto view(const NodeArray<Node>& v) {
    return flat_view_of<Node>{v.data(), static_cast<uint32_t>(v.size())};
  }
  // Nodes and bytes of the node layout a method traverses (layout_of(m); not counting
  // triangles; node_bytes(layout_of(m)) each). Throws Error for an unknown method.
  uint64_t layout_nodes(Method m) const;
  uint64_t layout_bytes(Method m) const;
  // Bytes of the triangle data method m reads: the load-order triangles for brute, the layout its
  // layout is made from for those made from one (the wide methods' leaf blocks), the
  // per-reference triangles and prim ids for the others.
  uint64_t triangle_bytes(Method m) const;
  // Milliseconds spent making and checking the layout method m traverses and the one it is made
  // from (the wide methods: the leaf blocks and the collapse).
  double layout_ms(Method m) const;

 private:
  // The view type of the first flat layout whose node type is Node.
  template <class Node>
  struct FlatView;
  template <class Node>
  using flat_view_of = typename FlatView<Node>::type;
};

// Finds the first row of the table whose node type is Node and whose view is {nodes, count}.
template <class Node>
struct Accel::FlatView {
  static constexpr Layout find() {
    Layout found = Layout::None;
    for_each_layout([&](auto tag) {
      using T = LayoutTraits<decltype(tag)::value>;
      if constexpr (std::is_same_v<typename T::Node, Node> &&
                    std::is_aggregate_v<typename T::View> &&
                    sizeof(typename T::View) == sizeof(NodeSpan))
        if (found == Layout::None) found = decltype(tag)::value;
    });
    return found;
  }
  static_assert(find() != Layout::None, "no flat layout has this node type");
  using type = typename LayoutTraits<find()>::View;
};

Accel build_accel(const Scene& scene, Builder builder, const BuildOptions& options = {});

// Makes the layouts of `methods` that the accel lacks (and brute's load-order triangles), as
// build_accel would have, from its tree and `scene`, the scene it was built from (its triangles
// again where the accel freed them). Layouts it holds, or left out past their limits, stay as
// they are. Not while the accel is traced: the caller excludes tracing meanwhile. Error for an
// unknown method or a scene of another triangle count.
void add_layouts(Accel& accel, const Scene& scene, const std::vector<Method>& methods);
// Whether the accel holds what method m traces (its layout, or brute's triangles), or left its
// layout out past its limits (so add_layouts would make nothing); true for an empty tree.
bool has_layout(const Accel& accel, Method m);

// The accel as bytes (a pickled raycode.Accel): its tree, statistics and every layout it holds,
// each by its id in the layout table, node arrays as stored; not the triangles, which are those
// of `scene`, the one it was built from (accel_from_bytes takes it again and checks it is the
// one: count and checksum).
// Format: src/accel/accel_bytes.cpp. accel_from_bytes rebuilds nothing: it checks the tree
// (validate) and each layout (its LayoutBuild validate), and throws Error for bytes of another
// format or version, truncated or corrupted ones, a layout id this build lacks and a scene that
// is not the accel's.
std::string accel_to_bytes(const Accel& accel, const Scene& scene);
Accel accel_from_bytes(std::string_view bytes, const Scene& scene);

// node_bytes(Layout): raycode/layout/layouts.hpp (sizeof the layout's node type).

// What trace() and gpu_trace() check before anything else, so that both devices fail alike
// (each names its device: a GpuOnly method on Device::Cpu is Error "method 'gpu-stack-aila' runs
// on the GPU only (--device gpu)", before any other check but the unknown value):
// throws Error for a value outside the method table (throw_unknown_method) and for a method
// whose layout the accel lacks while its tree is not empty ("method 'skip-fixed' is
// unavailable: the accel was built without it; build with 'skip-fixed' among the methods
// (BuildOptions::methods, raycode.build(..., methods=[...])) or add it (add_layouts)", e.g. one
// not among BuildOptions::methods),
// for brute on an accel without its load-order triangles, and for every method but brute on a tree
// of more than kMaxDepth (64) levels by stats.depth.
// raycode-sib on an accel whose tree is past that layout's limits names the limit
// (layouts[Layout::RaycodeSib].unavailable): "method 'raycode-sib' is unavailable: 9000000
// references exceed its limit of 8388608 (23-bit first reference)". The same holds for every layout
// past its limits, or past those of the layout it is made from (the wide layouts' leaf blocks):
// "method 'X' is unavailable: <layouts[l].unavailable>".
void check_method(const Accel& accel, Method m, Device device = Device::Cpu);

// make_bvh32 and validate(NodeArray<Bvh32Node>): raycode/layout/bvh32_layout.hpp.

}  // namespace raycode
