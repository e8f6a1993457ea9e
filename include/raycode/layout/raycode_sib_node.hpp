#pragma once
#include <cstdint>

#include "raycode/core/box.hpp"
#include "raycode/core/dcheck.hpp"
#include "raycode/layout/layout_id.hpp"
#include "raycode/layout/limits.hpp"
#include "raycode/layout/raycode_node.hpp"

namespace raycode {

// The sibling-resident ray-code node of raycode-sib (docs/layouts.md, docs/raycode-method.md):
// 32 bytes, no side arrays, the placement of the ray-code layout (siblings adjacent at even
// indices, node 1 padding). Each node carries, besides its own swap mask, its PARENT's mask, so
// a node knows from its own record whether it is its parent's first child for octant c.
//   offset  0: float lo[3]     box minimum
//   offset 12: float hi[3]     box maximum
//   offset 24: uint32 index    bit 31: 1 = leaf
//                              inner: bits 23..30 own swap mask (bit c set = rays of octant c
//                                     visit child 1 first), bits 0..22 child 0 / 2 (children
//                                     are at even indices, so child 0 = 2 × bits 0..22)
//                              leaf:  bits 23..30 reference count (1..255),
//                                     bits 0..22 first reference
//   offset 28: uint32 link     bits 0..23: parent index (kRayCodeSibNoParent for the root)
//                              bits 24..31: the parent's swap mask; 0xFF for the root and the
//                                     padding node (see below)
// Node k (k >= 2) is the first child of its parent for octant c iff
//   ((link >> (24 + c)) & 1) == (k & 1)
// (child 0 sits at the even index, child 1 at the odd one). Siblings share parent and parent
// mask, so the record of either member of a pair answers the question for both. The root (index
// 0, even) stores 0xFF: it reads as a second child for every octant, so leaving the root climbs
// to kRayCodeSibNoParent and ends the walk with no special case.
// Limits: at most kRayCodeSibMaxNodes layout nodes (24-bit parent index with its sentinel, and
// child 0 / 2 in 23 bits), at most kRayCodeSibMaxRefs references (first reference in 23 bits),
// 255 references per leaf.
struct RayCodeSibNode {
  Box3f box;
  uint32_t index;
  uint32_t link;

  RAYCODE_HD constexpr bool is_leaf() const { return (index >> 31) != 0; }
  RAYCODE_HD constexpr uint32_t mask() const { return (index >> 23) & 0xFFu; }   // inner
  RAYCODE_HD constexpr uint32_t count() const { return (index >> 23) & 0xFFu; }  // leaf
  RAYCODE_HD constexpr uint32_t first_ref() const { return index & 0x007FFFFFu; }  // leaf
  RAYCODE_HD constexpr uint32_t child() const { return (index & 0x007FFFFFu) << 1; }  // inner
  RAYCODE_HD constexpr uint32_t parent() const { return link & 0x00FFFFFFu; }
  RAYCODE_HD constexpr uint32_t parent_mask() const { return link >> 24; }
  // The child visited first by rays of octant `code`: child 0 + the own swap bit. Inner only.
  RAYCODE_HD constexpr uint32_t first_child(uint32_t code) const {
    RAYCODE_DCHECK(code < 8);
    return child() | ((index >> (23 + code)) & 1u);
  }
  // Whether node k, whose record this is (or its sibling's: they share the parent's mask), is
  // the first child of its parent for octant `code`.
  RAYCODE_HD constexpr bool is_first(uint32_t k, uint32_t code) const {
    RAYCODE_DCHECK(code < 8);
    return (((link >> (24 + code)) ^ k) & 1u) == 0;
  }
};
static_assert(sizeof(RayCodeSibNode) == 32, "the sibling ray-code node is the size of the standard node");

inline constexpr uint32_t kRayCodeSibNoParent = 0x00FFFFFFu;  // the root's (past every index)
inline constexpr uint32_t kRayCodeSibMaxNodes = 0x00FFFFFFu;  // 24-bit parent, 0xFFFFFF sentinel
inline constexpr uint32_t kRayCodeSibMaxRefs = 0x00800000u;   // first reference in 23 bits
// The link of the root and of the padding node: no parent, "second child" for every octant.
inline constexpr uint32_t kRayCodeSibRootLink = 0xFF000000u | kRayCodeSibNoParent;

struct RayCodeSibView {
  const RayCodeSibNode* nodes = nullptr;
  uint32_t node_count = 0;
};

// The layout table's row RaycodeSib (layout_id.hpp).
template <>
struct LayoutTraits<Layout::RaycodeSib>
    : FlatLayoutTraits<Layout::RaycodeSib, RayCodeSibNode, RayCodeSibView> {};

}  // namespace raycode
