#pragma once
#include <cstdint>

#include "raycode/core/box.hpp"
#include "raycode/layout/layout_id.hpp"

namespace raycode {

// The threaded (skip-pointer) node of Thrane & Simonsen (2005): nodes in depth-first order, the
// first child of an inner node is the next node, and an inner node's skip index is the node
// that follows its subtree. A leaf's skip is always its own index + 1, so it is not stored.
//   offset  0: float lo[3]     box minimum
//   offset 12: float hi[3]     box maximum
//   offset 24: uint32 index    inner: skip index (node_count ends the traversal); leaf: first ref
//   offset 28: uint32 count    reference count of a leaf; 0 for inner nodes
struct SkipNode {
  Box3f box;
  uint32_t index;
  uint32_t count;

  RAYCODE_HD constexpr bool is_leaf() const { return count != 0; }
  // The node that follows node k's subtree: the skip index of an inner node, k + 1 for a leaf.
  RAYCODE_HD constexpr uint32_t skip(uint32_t k) const { return count != 0 ? k + 1 : index; }
};
static_assert(sizeof(SkipNode) == 32, "the skip node is the size of the standard node");

struct SkipView {
  const SkipNode* nodes = nullptr;
  uint32_t node_count = 0;
};

// The layout table's rows SkipFixed and SkipRandom (layout_id.hpp): one node type, two orders.
template <>
struct LayoutTraits<Layout::SkipFixed> : FlatLayoutTraits<Layout::SkipFixed, SkipNode, SkipView> {};
template <>
struct LayoutTraits<Layout::SkipRandom> : FlatLayoutTraits<Layout::SkipRandom, SkipNode, SkipView> {
};

}  // namespace raycode
