#pragma once
// The host side of a layout's row: LayoutBuild<L>, specialized in each layout's header next to
// its make_* function, says how build_accel makes it from the build tree and checks it. Host only.
#include <cstdint>
#include <span>
#include <string>

#include "raycode/core/node_array.hpp"
#include "raycode/geom/triangle.hpp"
#include "raycode/layout/binary_tree.hpp"
#include "raycode/layout/layout_id.hpp"

namespace raycode {

// What every layout is made from: the build tree and its references.
struct LayoutInput {
  const BinaryTree& tree;
  std::span<const Triangle> ref_tris;   // the triangle of each reference, in refs order
  std::span<const uint32_t> ref_prims;  // the prim id of each reference
  uint32_t ref_count = 0;
};

// Per layout L (a row of RAYCODE_LAYOUTS):
//   using Stored: what the accel keeps (by default NodeArray<Node>: NodeArrayStore below);
//   static NodeArray<Node>& nodes(Stored&), and the const one: its node array;
//   From None:  static Stored build(const LayoutInput&, std::string* unavailable) and
//               static void validate(const Stored&, const LayoutInput&);
//   else:       static Stored build(const LayoutInput&, const LayoutBuild<From>::Stored&) and
//               static void validate(const Stored&, const LayoutInput&, const ...Stored& from).
// build throws Error on a malformed tree. A layout with limits narrower than the tree's
// (kMaxDepth, ...) returns an empty array past them and sets *unavailable to the limit it is
// past (check_method reports it), so that only that layout is left out, not the whole accel.
// Optionally static void finish(Stored&): drops what only the layouts made from it needed,
// once they are made.
template <Layout L>
struct LayoutBuild;

// The Stored of a layout kept as its node array.
template <class Node>
struct NodeArrayStore {
  using Stored = NodeArray<Node>;
  static NodeArray<Node>& nodes(Stored& s) { return s; }
  static const NodeArray<Node>& nodes(const Stored& s) { return s; }
};

}  // namespace raycode
