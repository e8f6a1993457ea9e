#pragma once
// Every layout's node header, so that each row of RAYCODE_LAYOUTS (layout_id.hpp) has its
// LayoutTraits here: view<L>, node types and sizes, device side. A new layout's node header is
// included here.
#include <cstdint>

#include "raycode/core/hd.hpp"
#include "raycode/layout/aila_node.hpp"
#include "raycode/layout/bvh32.hpp"
#include "raycode/layout/layout_id.hpp"
#include "raycode/layout/raycode_node.hpp"
#include "raycode/layout/raycode_sib_node.hpp"
#include "raycode/layout/skip_node.hpp"
#include "raycode/layout/wide_node.hpp"

namespace raycode {

// The node type of layout L.
template <Layout L>
using LayoutNode = typename LayoutTraits<L>::Node;

// Bytes of one node of layout l (sizeof its node type); 0 for Layout::None.
RAYCODE_HD constexpr uint32_t node_bytes(Layout l) {
  switch (l) {
    case Layout::None: return 0;
#define RAYCODE_LAYOUT_NODE_BYTES(name, id, from) \
  case Layout::name: return uint32_t(sizeof(LayoutNode<Layout::name>));
    RAYCODE_LAYOUTS(RAYCODE_LAYOUT_NODE_BYTES)
#undef RAYCODE_LAYOUT_NODE_BYTES
  }
  return 0;
}

}  // namespace raycode
