#include <fmt/format.h>

#include "raycode/accel.hpp"
#include "raycode/core/error.hpp"
#include "layout/checked_walk.hpp"

namespace raycode {

NodeArray<Bvh32Node> make_bvh32(const BinaryTree& tree) {
  NodeArray<Bvh32Node> out;
  if (tree.empty()) return out;
  // Depth-first placement: each inner node's children get two adjacent fresh slots, pairs from
  // kFirstPairIndex on (slot kPaddingNode stays an unvisited empty node).
  const bool padded = tree.nodes.size() > 1;
  out.resize(tree.nodes.size() + (padded ? 1 : 0));
  if (padded) out[kPaddingNode] = Bvh32Node{Box3f::empty(), 0, 0};
  struct Item {
    uint32_t src, dst;
  };
  std::vector<Item> todo{{0, 0}};
  uint32_t next = padded ? kFirstPairIndex : 1;
  while (!todo.empty()) {
    const Item it = todo.back();
    todo.pop_back();
    const BinaryNode& n = tree.nodes.at(it.src);
    Bvh32Node& o = out.at(it.dst);
    o.box = n.box;
    if (n.is_leaf()) {
      if (n.ref_count > 0x3FFFFFFFu) throw Error("bvh32: leaf has too many references");
      o.index = n.first_ref;
      o.meta = n.ref_count;
    } else {
      if (next + 2 > out.size()) throw Error("bvh32: build tree is not a binary tree");
      o.index = next;
      o.meta = uint32_t(n.split_axis < 0 ? 0 : n.split_axis) << 30;
      todo.push_back({n.child[1], next + 1});
      todo.push_back({n.child[0], next});
      next += 2;
    }
  }
  if (next != out.size()) throw Error("bvh32: build tree has unreachable nodes");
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
