#pragma once
#include <cstdint>

#include "raycode/core/box.hpp"
#include "raycode/core/dcheck.hpp"
#include "raycode/layout/layout_id.hpp"
#include "raycode/layout/limits.hpp"

namespace raycode {

// The ray-code node (docs/layouts.md, docs/raycode-method.md): 32 bytes, the size of the
// standard node, no side arrays. Siblings are adjacent; every node knows its parent; inner
// nodes carry the 8-bit swap mask (bit c set = visit the second child first for rays of
// octant c).
//   offset  0: float lo[3]     box minimum
//   offset 12: float hi[3]     box maximum
//   offset 24: uint32 index    bit 31: 1 = leaf
//                              bits 0..30: inner: first child (the second is +1); leaf: first ref
//   offset 28: uint32 link     bits 0..23: half of the parent index, which both siblings share,
//                                    so a pair stores it once across its two link fields:
//                                    even node (child 0): parent bits 0..23,
//                                    odd node (child 1):  parent bits 24..31 (bits 8..23 zero)
//                              bits 24..31: inner: swap mask; leaf: reference count (1..255)
// The parent of node k is read from its pair (k & ~1, k | 1), one 64-byte line (pairs start at
// even indices in a cache-line-aligned array): raycode_parent below. The root and the padding
// node form pair (0, 1) and hold kRayCodeNoParent; a lone root leaf (no padding) holds the low
// half only and its parent is never read.
// Limits: at most kRayCodeMaxNodes nodes (31-bit child index), kRayCodeMaxRefs references (31-bit
// first reference), 255 references per leaf.
struct RayCodeNode {
  Box3f box;
  uint32_t index;
  uint32_t link;

  RAYCODE_HD constexpr bool is_leaf() const { return (index >> 31) != 0; }
  RAYCODE_HD constexpr uint32_t first() const { return index & 0x7FFFFFFFu; }  // child or ref
  // This node's half of its pair's parent index (see raycode_parent).
  RAYCODE_HD constexpr uint32_t parent_half() const { return link & 0x00FFFFFFu; }
  RAYCODE_HD constexpr uint32_t mask() const { return link >> 24; }   // inner nodes
  RAYCODE_HD constexpr uint32_t count() const { return link >> 24; }  // leaves
  // Index of the child visited first by rays of octant `code`: child(k) + ((mask(k) >> c) & 1)
  // (the swap bit added to the child index, no branch). Inner nodes only.
  RAYCODE_HD constexpr uint32_t first_child(uint32_t code) const {
    RAYCODE_DCHECK(code < 8);
    return first() + ((link >> (24 + code)) & 1u);
  }
};
static_assert(sizeof(RayCodeNode) == 32, "the ray-code node is the size of the standard node");

inline constexpr uint32_t kRayCodeNoParent = 0xFFFFFFFFu;  // the root's (past every index)
inline constexpr uint32_t kRayCodeMaxNodes = 0x7FFFFFFFu;  // child index in 31 bits
inline constexpr uint32_t kRayCodeMaxRefs = 0x80000000u;   // first ref must fit in 31 bits
inline constexpr uint32_t kRayCodeParentLowBits = 24;      // parent bits in the even node

// The parent index of node k: the low 24 bits from the even member of k's pair, the high 8 from
// the odd one (the same cache line). k >= 1, or k = 0 when the padding node exists.
RAYCODE_HD RAYCODE_FORCEINLINE uint32_t raycode_parent(const RayCodeNode* nodes, uint32_t k) {
  return nodes[k & ~1u].parent_half() | (nodes[k | 1u].parent_half() << kRayCodeParentLowBits);
}

// Stores parent index p for the pair of node k (both siblings: they share it), keeping the
// mask / count bits.
RAYCODE_HD inline void set_raycode_parent(RayCodeNode* nodes, uint32_t k, uint32_t p) {
  RayCodeNode& even = nodes[k & ~1u];
  RayCodeNode& odd = nodes[k | 1u];
  even.link = (even.link & 0xFF000000u) | (p & 0x00FFFFFFu);
  odd.link = (odd.link & 0xFF000000u) | (p >> kRayCodeParentLowBits);
}

// The per-node table for a node split along `axis`: bit c is set when the
// direction component along the split axis is negative in octant c, i.e. bit c = (c >> axis) & 1:
// X → 10101010 = 0xAA, Y → 11001100 = 0xCC, Z → 11110000 = 0xF0.
RAYCODE_HD constexpr uint32_t raycode_axis_mask(uint32_t axis) {
  return axis == 0 ? 0xAAu : (axis == 1 ? 0xCCu : 0xF0u);
}
static_assert(raycode_axis_mask(0) == 0b10101010u && raycode_axis_mask(1) == 0b11001100u &&
              raycode_axis_mask(2) == 0b11110000u);

struct RayCodeView {
  const RayCodeNode* nodes = nullptr;
  uint32_t node_count = 0;
};

// The layout table's rows RaycodeAxis and RaycodeGeo (layout_id.hpp): one node type, two mask
// policies.
template <>
struct LayoutTraits<Layout::RaycodeAxis>
    : FlatLayoutTraits<Layout::RaycodeAxis, RayCodeNode, RayCodeView> {};
template <>
struct LayoutTraits<Layout::RaycodeGeo>
    : FlatLayoutTraits<Layout::RaycodeGeo, RayCodeNode, RayCodeView> {};

}  // namespace raycode
