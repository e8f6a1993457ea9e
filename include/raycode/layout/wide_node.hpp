#pragma once
// The nodes of the wide layouts (wide4-*, wide8-*; docs/layouts.md): a node of N = 4 or 8
// children whose boxes are stored axis by axis so that one SIMD test covers all of them, with the
// per-octant visiting order of its children (the ray code generalized to N children) and a link
// to its parent, so that the same node serves a stack traversal and a stackless one. Leaves are
// child words naming runs of WideTriangles4 blocks. Plain C++, no std: the CUDA side includes it.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "raycode/core/box.hpp"
#include "raycode/core/hd.hpp"
#include "raycode/geom/triangle.hpp"
#include "raycode/layout/layout_id.hpp"

namespace raycode {

// A child word: an inner node, a leaf, or an empty slot.
//   bit 31 = 0: an inner node, bits 0..30 its index in the node array (kWideEmpty excepted);
//   bit 31 = 1: a leaf of blocks [first, first + count): bits 0..25 first (kWideMaxBlocks),
//               bits 26..30 count - 1 (1..kWideMaxLeafBlocks blocks of 4 triangles).
// An empty slot has the word kWideEmpty and the empty box (lo = +inf, hi = -inf), which no slab
// test ever enters, so traversal needs no test of its own for it.
inline constexpr uint32_t kWideLeafBit = 0x80000000u;
inline constexpr uint32_t kWideEmpty = 0x7FFFFFFFu;
inline constexpr uint32_t kWideMaxNodes = kWideEmpty;  // inner indices stay below kWideEmpty
inline constexpr uint32_t kWideMaxBlocks = 1u << 26;
inline constexpr uint32_t kWideMaxLeafBlocks = 32;

RAYCODE_HD constexpr bool wide_is_leaf(uint32_t word) {
  return (word & kWideLeafBit) != 0;
}
RAYCODE_HD constexpr uint32_t wide_leaf_word(uint32_t first_block, uint32_t block_count) {
  return kWideLeafBit | ((block_count - 1) << 26) | first_block;
}
RAYCODE_HD constexpr uint32_t wide_leaf_first(uint32_t word) {
  return word & (kWideMaxBlocks - 1);
}
RAYCODE_HD constexpr uint32_t wide_leaf_count(uint32_t word) {
  return ((word >> 26) & 31u) + 1;
}

// The bits of one slot index in an octant order: 2 for N = 4, 3 for N = 8.
template <uint32_t N>
inline constexpr uint32_t kWideSlotBits = N == 4 ? 2 : 3;

// The order word (WideNode::order_word) that lists the slots in slot order: position p holds p.
template <uint32_t N>
inline constexpr uint32_t kWideSlotOrder = [] {
  uint32_t w = 0;
  for (uint32_t p = 0; p < N; ++p) w |= p << (kWideSlotBits<N> * p);
  return w;
}();

// N = 4: 128 bytes (two cache lines); N = 8: 256 bytes (four). Byte offsets for N = 4 / N = 8:
//     0 / 0    float lo_x[N], then hi_x, lo_y, hi_y, lo_z, hi_z at +4N bytes each: child boxes
//                    by axis (a ray reads the near plane of an axis at lo or hi by its sign)
//    96 / 192  uint32 child[N]   child words (above); empty slots last
//   112 / 224  uint8 order[N*bits]  the visiting order per octant c (the ray code of
//                    geom/ray.hpp): bits [c*N*b, (c+1)*N*b) hold N slot indices of b bits
//                    (kWideSlotBits), position 0 lowest, visited in increasing position.
//                    N = 4: one byte per octant; N = 8: three bytes per octant, little endian
//   120 / 248  uint32 parent     (parent node << 3) | the slot of this node in its parent;
//                    0 for the root (which no traversal climbs past)
//   124 / 252  uint32 child_count  the non-empty slots, 1..N (slots 0..child_count-1)
// Node 0 is the root. The order of octant c lists the children as raycode-geo visits the
// binary subtree the node was collapsed from (layout/wide_layout.hpp).
template <uint32_t N>
struct alignas(64) WideNode {
  static_assert(N == 4 || N == 8, "wide nodes have 4 or 8 children");
  static constexpr uint32_t kOrderBytes = 8 * N * kWideSlotBits<N> / 8;  // 8 octants
  float bounds[6][N];  // lo_x, hi_x, lo_y, hi_y, lo_z, hi_z
  uint32_t child[N];
  uint8_t order[kOrderBytes];
  uint32_t parent;
  uint32_t child_count;

  // The slot visited at position p by rays of octant c.
  RAYCODE_HD uint32_t order_slot(uint32_t c, uint32_t p) const {
    const uint32_t bits = kWideSlotBits<N>;
    const uint32_t bit = (c * N + p) * bits;
    const uint32_t two = uint32_t(order[bit / 8]) |
                         (bit / 8 + 1 < kOrderBytes ? uint32_t(order[bit / 8 + 1]) << 8 : 0u);
    return (two >> (bit % 8)) & ((1u << bits) - 1u);
  }
  // All N slot indices of octant c, position 0 in the lowest bits (N * bits bits).
  RAYCODE_HD uint32_t order_word(uint32_t c) const {
    if constexpr (N == 4) {
      return order[c];
    } else {
      // One 4-byte load (the byte past the last octant's three is parent's, inside the node).
      uint32_t w;
      memcpy(&w, order + 3 * c, sizeof w);
      return w & 0xFFFFFFu;  // little endian (x86-64, CUDA)
    }
  }
  // The child word at position p of an order word.
  RAYCODE_HD uint32_t child_at(uint32_t order_bits, uint32_t p) const {
    return child[(order_bits >> (kWideSlotBits<N> * p)) & (N - 1)];
  }
  RAYCODE_HD uint32_t parent_node() const { return parent >> 3; }
  RAYCODE_HD uint32_t slot_in_parent() const { return parent & 7u; }
  RAYCODE_HD Box3f box(uint32_t slot) const {
    return {{bounds[0][slot], bounds[2][slot], bounds[4][slot]},
            {bounds[1][slot], bounds[3][slot], bounds[5][slot]}};
  }
};
using WideNode4 = WideNode<4>;
using WideNode8 = WideNode<8>;
static_assert(sizeof(WideNode4) == 128, "wide4 node: two cache lines");
static_assert(sizeof(WideNode8) == 256, "wide8 node: four cache lines");
static_assert(offsetof(WideNode4, child) == 96 && offsetof(WideNode4, order) == 112 &&
              offsetof(WideNode4, parent) == 120 && offsetof(WideNode4, child_count) == 124);
static_assert(offsetof(WideNode8, child) == 192 && offsetof(WideNode8, order) == 224 &&
              offsetof(WideNode8, parent) == 248 && offsetof(WideNode8, child_count) == 252);

// Four triangles of one leaf, vertex coordinates by lane, so that a ray meets all four with one
// SIMD test: 160 bytes.
//     0  float v[9][4]   v[3*i + a][lane]: coordinate a (x, y, z) of vertex i (v0, v1, v2)
//   144  uint32 prim[4]  the prim id (load order) of each lane; kWideNoPrim for an unused lane,
//                        whose vertices are NaN; used lanes come first
// A leaf's run of blocks holds its references, and in the block it shares with other leaves'
// tails (layout/wide_layout.hpp, make_wide_leaves) also theirs: every lane is a real triangle,
// so testing a whole run keeps the hits exact.
inline constexpr uint32_t kWideNoPrim = 0xFFFFFFFFu;
struct alignas(16) WideTriangles4 {
  float v[9][4];
  uint32_t prim[4];

  RAYCODE_HD Triangle triangle(uint32_t lane) const {
    return {{v[0][lane], v[1][lane], v[2][lane]},
            {v[3][lane], v[4][lane], v[5][lane]},
            {v[6][lane], v[7][lane], v[8][lane]}};
  }
};
static_assert(sizeof(WideTriangles4) == 160, "four triangles and their prims");

// Device-copyable view; node_count == 0 for an empty scene.
template <uint32_t N>
struct WideView {
  const WideNode<N>* nodes = nullptr;
  uint32_t node_count = 0;
  const WideTriangles4* blocks = nullptr;
  uint32_t block_count = 0;
};

// The leaf blocks of both wide layouts, as a view of their own.
struct WideBlocksView {
  const WideTriangles4* nodes = nullptr;
  uint32_t node_count = 0;
};

// The layout table's rows WideBlocks, Wide4 and Wide8 (layout_id.hpp): a wide view holds its
// nodes and the blocks (the row it is made from).
template <>
struct LayoutTraits<Layout::WideBlocks>
    : FlatLayoutTraits<Layout::WideBlocks, WideTriangles4, WideBlocksView> {};
template <Layout L, uint32_t N>
struct WideLayoutTraits {
  using Node = WideNode<N>;
  using View = WideView<N>;
  static constexpr uint32_t width = N;
  RAYCODE_HD static constexpr View view(const LayoutViews& v) {
    return {static_cast<const Node*>(v[L].nodes), v[L].count,
            static_cast<const WideTriangles4*>(v[Layout::WideBlocks].nodes),
            v[Layout::WideBlocks].count};
  }
};
template <>
struct LayoutTraits<Layout::Wide4> : WideLayoutTraits<Layout::Wide4, 4> {};
template <>
struct LayoutTraits<Layout::Wide8> : WideLayoutTraits<Layout::Wide8, 8> {};

}  // namespace raycode
