#pragma once
#include <cstdint>

#include "raycode/core/box.hpp"
#include "raycode/layout/layout_id.hpp"
#include "raycode/layout/limits.hpp"

namespace raycode {

// The standard 32-byte BVH node; the two children of an inner node are adjacent in memory.
//   offset  0: float lo[3]     box minimum
//   offset 12: float hi[3]     box maximum
//   offset 24: uint32 index    inner: index of the first child (the second is index + 1)
//                              leaf:  index of the first reference
//   offset 28: uint32 meta     bits 0..29: reference count (0 = inner node)
//                              bits 30..31: split axis of an inner node (0 = x, 1 = y, 2 = z)
struct Bvh32Node {
  Box3f box;
  uint32_t index;
  uint32_t meta;

  RAYCODE_HD constexpr bool is_leaf() const { return (meta & 0x3FFFFFFFu) != 0; }
  RAYCODE_HD constexpr uint32_t count() const { return meta & 0x3FFFFFFFu; }
  RAYCODE_HD constexpr uint32_t axis() const { return meta >> 30; }
};
static_assert(sizeof(Bvh32Node) == 32, "the standard node is 32 bytes");

// Device-copyable view; nodes[0] is the root, node_count == 0 for an empty scene.
struct Bvh32View {
  const Bvh32Node* nodes = nullptr;
  uint32_t node_count = 0;
};

// The layout table's row Bvh32 (layout_id.hpp).
template <>
struct LayoutTraits<Layout::Bvh32> : FlatLayoutTraits<Layout::Bvh32, Bvh32Node, Bvh32View> {};

}  // namespace raycode
