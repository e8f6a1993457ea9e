#pragma once
#include <cstdint>

#include "raycode/core/box.hpp"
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
//   offset 28: uint32 link     bits 0..23: parent index (kRayCodeNoParent for the root)
//                              bits 24..31: inner: swap mask; leaf: reference count (1..255)
// Limits: at most kRayCodeMaxNodes nodes, 2^31 references, 255 references per leaf.
struct RayCodeNode {
  Box3f box;
  uint32_t index;
  uint32_t link;

  RAYCODE_HD constexpr bool is_leaf() const { return (index >> 31) != 0; }
  RAYCODE_HD constexpr uint32_t first() const { return index & 0x7FFFFFFFu; }  // child or ref
  RAYCODE_HD constexpr uint32_t parent() const { return link & 0x00FFFFFFu; }
  RAYCODE_HD constexpr uint32_t mask() const { return link >> 24; }   // inner nodes
  RAYCODE_HD constexpr uint32_t count() const { return link >> 24; }  // leaves
  // Index of the child visited first by rays of octant `code`: child(k) + ((mask(k) >> c) & 1)
  // (the swap bit added to the child index, no branch). Inner nodes only.
  RAYCODE_HD constexpr uint32_t first_child(uint32_t code) const {
    return first() + ((link >> (24 + code)) & 1u);
  }
};
static_assert(sizeof(RayCodeNode) == 32, "the ray-code node is the size of the standard node");

inline constexpr uint32_t kRayCodeNoParent = 0x00FFFFFFu;
inline constexpr uint32_t kRayCodeMaxNodes = 0x00FFFFFFu;  // parent field must fit in 24 bits
inline constexpr uint32_t kRayCodeMaxRefs = 0x80000000u;   // first ref must fit in 31 bits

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

}  // namespace raycode
