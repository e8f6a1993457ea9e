#include <fmt/format.h>

#include "raycode/layout/bvh32_layout.hpp"
#include "raycode/core/error.hpp"
#include "layout/checked_walk.hpp"
#include "layout/sibling_pairs.hpp"

namespace raycode {

NodeArray<Bvh32Node> make_bvh32(const BinaryTree& tree) {
  NodeArray<Bvh32Node> out(sibling_pair_slots(tree));
  if (out.size() > 1) out[kPaddingNode] = Bvh32Node{Box3f::empty(), 0, 0};
  place_sibling_pairs(tree, uint32_t(out.size()), "bvh32",
                      [&](const BinaryNode& n, uint32_t, uint32_t dst, uint32_t, uint32_t first_child) {
    Bvh32Node& o = out[dst];
    o.box = n.box;
    if (n.is_leaf()) {
      if (n.ref_count > 0x3FFFFFFFu) throw Error("bvh32: leaf has too many references");
      o.index = n.first_ref;
      o.meta = n.ref_count;
    } else {
      o.index = first_child;
      o.meta = uint32_t(n.split_axis < 0 ? 0 : n.split_axis) << 30;
    }
  });
  return out;
}

void validate(const NodeArray<Bvh32Node>& nodes, uint32_t ref_count) {
  if (nodes.empty()) return;
  checked_walk(nodes.size(), "bvh32", padding_node_of(nodes.size()), [&](uint32_t k, auto&& push) {
    const Bvh32Node& n = nodes[k];
    if (n.is_leaf()) {
      if (uint64_t(n.index) + n.count() > ref_count)
        throw Error(fmt::format("bvh32: leaf {} references past the end", k));
      return;
    }
    if (n.axis() > 2) throw Error(fmt::format("bvh32: node {} has split axis {}", k, n.axis()));
    if (uint64_t(n.index) + 1 >= nodes.size())
      throw Error(fmt::format("bvh32: node {} child index out of range", k));
    for (uint32_t c = n.index; c < n.index + 2; ++c) {
      if (c <= k) throw Error(fmt::format("bvh32: node {} has child {} not after it", k, c));
      if (!n.box.contains(nodes[c].box))
        throw Error(fmt::format("bvh32: child {} box not inside parent {}", c, k));
      push(c);
    }
  });
}

}  // namespace raycode
