#pragma once
// The node of gpu-stack-aila: Aila & Laine's 64-byte BVH node (HPG 2009; Aila, Laine, Karras,
// NVR-2012-02), which holds the boxes of both children so that one node fetch serves both box
// tests of a traversal step. Only inner nodes are nodes; a leaf is a child word. Plain C++, no
// std: the CUDA side includes it.
#include <cstdint>

#include "raycode/core/box.hpp"
#include "raycode/core/hd.hpp"
#include "raycode/layout/layout_id.hpp"

namespace raycode {

// 64 bytes, four 16-byte vectors as in the paper's kernels (x and y slabs per child, then z):
//   offset  0: float c0_xy[4]  child 0: lo.x, hi.x, lo.y, hi.y
//   offset 16: float c1_xy[4]  child 1: lo.x, hi.x, lo.y, hi.y
//   offset 32: float cz[4]     child 0 lo.z, hi.z, child 1 lo.z, hi.z
//   offset 48: int32 child[2]  >= 0: index of an inner node in this array;
//                              <  0: a leaf, ~(first_ref << 8 | ref_count) (aila_leaf_word)
//   offset 56: uint32 pad[2]   zero; keeps the node one aligned 64-byte line
// Node 0 is the root. A lone root leaf becomes a root whose child 1 is an empty box (never hit).
struct alignas(16) AilaNode {
  float c0_xy[4];
  float c1_xy[4];
  float cz[4];
  int32_t child[2];
  uint32_t pad[2];

  RAYCODE_HD Box3f box0() const {
    return {{c0_xy[0], c0_xy[2], cz[0]}, {c0_xy[1], c0_xy[3], cz[1]}};
  }
  RAYCODE_HD Box3f box1() const {
    return {{c1_xy[0], c1_xy[2], cz[2]}, {c1_xy[1], c1_xy[3], cz[3]}};
  }
};
static_assert(sizeof(AilaNode) == 64, "the Aila-Laine node is 64 bytes");
static_assert(alignof(AilaNode) == 16, "four 16-byte loads");

// The leaf word packs the leaf's first reference (23 bits) and count (8 bits, kMaxLeafRefs).
inline constexpr uint32_t kAilaMaxRefs = 1u << 23;
// Inner node indices stay below the traversal's sentinel (traverse/stack_aila.hpp).
inline constexpr uint32_t kAilaMaxNodes = 0x7FFFFFFEu;

RAYCODE_HD constexpr int32_t aila_leaf_word(uint32_t first_ref, uint32_t ref_count) {
  return int32_t(~((first_ref << 8) | ref_count));
}
RAYCODE_HD constexpr uint32_t aila_leaf_first(int32_t word) {
  return uint32_t(~word) >> 8;
}
RAYCODE_HD constexpr uint32_t aila_leaf_count(int32_t word) {
  return uint32_t(~word) & 0xFFu;
}

// Device-copyable view; node_count == 0 for an empty scene.
struct AilaView {
  const AilaNode* nodes = nullptr;
  uint32_t node_count = 0;
};

// The layout table's row Aila64 (layout_id.hpp).
template <>
struct LayoutTraits<Layout::Aila64> : FlatLayoutTraits<Layout::Aila64, AilaNode, AilaView> {};

}  // namespace raycode
