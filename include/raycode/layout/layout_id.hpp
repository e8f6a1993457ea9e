#pragma once
// The traversal layouts: one table, RAYCODE_LAYOUTS, from which the Layout enum, the layout ids
// and the order in which build_accel makes them come. What a layout is, beyond its row, is its
// LayoutTraits (node type and view, in its node header, device side: layouts.hpp collects them)
// and its LayoutBuild (build from the tree, validate, limits; in its layout header, host side:
// layout_table.hpp collects them). Plain C++, no std: the CUDA side includes it.
#include <cstdint>

#include "raycode/core/hd.hpp"

namespace raycode {

// X(Enum, "id", From): one row per layout, in the order build_accel makes them. From: the layout
// it is made from (None: from the build tree alone); that one is made first, so it comes earlier
// in the table, and a limit it is past makes this one unavailable too.
#define RAYCODE_LAYOUTS(X)                                                                        \
  X(Bvh32, "bvh32", None)               /* stack-*: Bvh32Node (bvh32.hpp) */                      \
  X(SkipFixed, "skip-fixed", None)      /* SkipNode, child 0 first (skip_node.hpp) */             \
  X(SkipRandom, "skip-random", None)    /* SkipNode, children shuffled */                         \
  X(RaycodeAxis, "raycode-axis", None)  /* RayCodeNode, axis masks (raycode_node.hpp) */          \
  X(RaycodeGeo, "raycode-geo", None)    /* RayCodeNode, geo masks */                              \
  X(RaycodeSib, "raycode-sib", None)    /* RayCodeSibNode (raycode_sib_node.hpp) */               \
  X(Aila64, "aila64", None)             /* AilaNode, both child boxes (aila_node.hpp) */          \
  X(WideBlocks, "wide-blocks", None)    /* WideTriangles4, the leaves of both wide layouts */     \
  X(Wide4, "wide4", WideBlocks)         /* WideNode<4>, 128 bytes (wide_node.hpp) */              \
  X(Wide8, "wide8", WideBlocks)         /* WideNode<8>, 256 bytes */

// The node arrays of an accel; each method traverses one (brute none: Layout::None, no row).
enum class Layout : uint32_t {
  None,
#define RAYCODE_LAYOUT_ENUM(name, id, from) name,
  RAYCODE_LAYOUTS(RAYCODE_LAYOUT_ENUM)
#undef RAYCODE_LAYOUT_ENUM
};

// The values of Layout, None included: the size of an array indexed by layout.
#define RAYCODE_LAYOUT_COUNT(...) +1
inline constexpr uint32_t kLayoutCount = 1 RAYCODE_LAYOUTS(RAYCODE_LAYOUT_COUNT);
#undef RAYCODE_LAYOUT_COUNT

// "bvh32", ...; "none" for Layout::None, "?" for a value outside the table.
RAYCODE_HD constexpr const char* layout_name(Layout l) {
  switch (l) {
    case Layout::None: return "none";
#define RAYCODE_LAYOUT_NAME(name, id, from) \
  case Layout::name: return id;
    RAYCODE_LAYOUTS(RAYCODE_LAYOUT_NAME)
#undef RAYCODE_LAYOUT_NAME
  }
  return "?";
}

// The layout l is made from (the From column); None for the others and for Layout::None.
RAYCODE_HD constexpr Layout layout_from(Layout l) {
  switch (l) {
    case Layout::None: return Layout::None;
#define RAYCODE_LAYOUT_FROM(name, id, from) \
  case Layout::name: return Layout::from;
    RAYCODE_LAYOUTS(RAYCODE_LAYOUT_FROM)
#undef RAYCODE_LAYOUT_FROM
  }
  return Layout::None;
}

#define RAYCODE_LAYOUT_ORDER(name, id, from) \
  static_assert(uint32_t(Layout::from) < uint32_t(Layout::name), "a layout follows its From");
RAYCODE_LAYOUTS(RAYCODE_LAYOUT_ORDER)
#undef RAYCODE_LAYOUT_ORDER

// A layout as a type, for compile-time loops over the table: LayoutTag<L>::value == L.
template <Layout L>
struct LayoutTag {
  static constexpr Layout value = L;
};

// One layout's nodes as the tracer sees them, type-erased: the array (host or device copy) and
// its length. view<L> (layouts.hpp) gives the typed view.
struct NodeSpan {
  const void* nodes = nullptr;
  uint32_t count = 0;
};
// Every layout's NodeSpan, indexed by Layout (Layout::None's stays empty). Device-copyable.
struct LayoutViews {
  NodeSpan of[kLayoutCount];
  RAYCODE_HD constexpr const NodeSpan& operator[](Layout l) const { return of[uint32_t(l)]; }
  RAYCODE_HD constexpr NodeSpan& operator[](Layout l) { return of[uint32_t(l)]; }
};

// Per layout: using Node (the node type), using View (what its traversals take) and
// `static View view(const LayoutViews&)`; specialized in each layout's node header.
template <Layout L>
struct LayoutTraits;

// Layout::None (brute): no nodes; its view is empty.
struct NoNodes {};
template <>
struct LayoutTraits<Layout::None> {
  using View = NoNodes;
  RAYCODE_HD static constexpr View view(const LayoutViews&) { return {}; }
};

// The traits of a layout whose view is its nodes and their count ({nodes, node_count}).
template <Layout L, class N, class V>
struct FlatLayoutTraits {
  using Node = N;
  using View = V;
  RAYCODE_HD static constexpr View view(const LayoutViews& v) {
    return {static_cast<const Node*>(v[L].nodes), v[L].count};
  }
};

// The typed view of layout L in v.
template <Layout L>
RAYCODE_HD constexpr typename LayoutTraits<L>::View view(const LayoutViews& v) {
  return LayoutTraits<L>::view(v);
}

}  // namespace raycode
