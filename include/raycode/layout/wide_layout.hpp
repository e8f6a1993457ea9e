#pragma once
// The wide layouts (layout/wide_node.hpp) collapsed from a build tree, their leaf blocks, and
// their checks. Host only.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "raycode/core/node_array.hpp"
#include "raycode/geom/triangle.hpp"
#include "raycode/layout/binary_tree.hpp"
#include "raycode/layout/layout_build.hpp"
#include "raycode/layout/wide_node.hpp"

namespace raycode {

// A build-tree subtree of at most this many references is one wide leaf (one block of lanes).
inline constexpr uint32_t kWideLeafRefs = 4;

// The leaves of both wide layouts. A build-tree node is a wide leaf when it is a leaf or its
// subtree holds at most kWideLeafRefs references (one block: testing four triangles costs one SIMD test, as
// one does), and its parent is not; its references are those of the subtree's leaves in
// depth-first order, each prim once. Each wide leaf, in depth-first order (child 0's subtree
// first), becomes a run of ceil(refs / 4) blocks: refs / 4 full blocks and, for the refs mod 4
// left, a block that it shares with the tails of other leaves (best fit by free lanes; a leaf
// with full blocks shares the block before them, so only one that ends the array so far). A
// leaf's run may thus hold other leaves' references: they are real triangles of the scene, so
// testing them too leaves the closest hit and any hit exact, and fills lanes that would
// otherwise be padding. Unused lanes (kWideNoPrim, NaN vertices) remain only where no tail fit.
// ref_tris and ref_prims are the triangle and prim id of each reference (Accel::ref_tris,
// ref_prims).
struct WideLeaves {
  NodeArray<WideTriangles4> blocks;
  std::vector<uint32_t> first_block;  // per tree node: its first block when a wide leaf
  std::vector<uint32_t> block_count;  // per tree node: its blocks when a wide leaf, else 0
};
// Past a limit (blocks beyond kWideMaxBlocks, a leaf of more than 4 * kWideMaxLeafBlocks
// references): when `unavailable` is null, Error "wide layouts: <problem>"; otherwise no blocks
// and *unavailable = the problem.
WideLeaves make_wide_leaves(const BinaryTree& tree, std::span<const Triangle> ref_tris,
                            std::span<const uint32_t> ref_prims,
                            std::string* unavailable = nullptr);

// The wide layout of N = 4 or 8 children, collapsed from the tree by the SAH-optimal dynamic
// program of Ylitie, Karras & Laine (HPG 2017): each wide node's children are the cut of its
// binary subtree, of 2..N nodes, that minimises the surface area of the wide nodes below it
// (the SAH's node term; the wide leaves, which make_wide_leaves fixes and the collapse never
// opens, cost the same in every cut). A node may thus keep slots free. Nodes are numbered
// depth-first from the root at 0. The order of octant c is the order in which raycode-geo
// (raycode_geo_mask) visits the children in the collapsed binary subtree for rays of that
// octant. A malformed tree is an Error.
template <uint32_t N>
NodeArray<WideNode<N>> make_wide_layout(const BinaryTree& tree, const WideLeaves& leaves);

// Structural check: each node reached once from the root, depth <= kMaxDepth, 1..N children in
// the first slots and empty slots with the empty box, each child box inside the node's box in its
// parent, parent links and slots right, each octant order a permutation with empty slots last,
// leaf runs inside the blocks (they may share blocks: make_wide_leaves), covering every block,
// used lanes first in each block and at most ref_count of them in all. Throws Error.
template <uint32_t N>
void validate(const NodeArray<WideNode<N>>& nodes, std::span<const WideTriangles4> blocks,
              uint32_t ref_count);

// The blocks are kept with their per-tree-node runs until both wide layouts are made from them
// (finish drops the runs); past the blocks' limits both wide layouts are left out, not the
// whole accel. The blocks are checked with each wide layout (its validate).
template <>
struct LayoutBuild<Layout::WideBlocks> {
  using Stored = WideLeaves;
  static NodeArray<WideTriangles4>& nodes(Stored& s) { return s.blocks; }
  static const NodeArray<WideTriangles4>& nodes(const Stored& s) { return s.blocks; }
  static Stored build(const LayoutInput& in, std::string* unavailable) {
    return make_wide_leaves(in.tree, in.ref_tris, in.ref_prims, unavailable);
  }
  static void validate(const Stored&, const LayoutInput&) {}
  static void finish(Stored& s) {
    s.first_block = {};
    s.block_count = {};
  }
};
template <Layout L, uint32_t N>
struct WideLayoutBuild : NodeArrayStore<WideNode<N>> {
  using Stored = NodeArray<WideNode<N>>;
  static Stored build(const LayoutInput& in, const WideLeaves& from) {
    return make_wide_layout<N>(in.tree, from);
  }
  static void validate(const Stored& n, const LayoutInput& in, const WideLeaves& from) {
    raycode::validate(n, std::span<const WideTriangles4>(from.blocks), in.ref_count);
  }
};
template <>
struct LayoutBuild<Layout::Wide4> : WideLayoutBuild<Layout::Wide4, 4> {};
template <>
struct LayoutBuild<Layout::Wide8> : WideLayoutBuild<Layout::Wide8, 8> {};

}  // namespace raycode
