#pragma once
// The tree walk the layout converters share (host only): checked access to a build-tree node,
// and the sibling-pair placement of the standard and ray-code layouts.
#include <fmt/format.h>

#include <cstdint>
#include <vector>

#include "raycode/core/error.hpp"
#include "raycode/layout/binary_tree.hpp"
#include "raycode/layout/limits.hpp"

namespace raycode {

// tree.nodes[k], or Error "<what>: tree node index k out of range".
inline const BinaryNode& tree_node_at(const BinaryTree& tree, uint32_t k, const char* what) {
  if (k >= tree.nodes.size()) throw Error(fmt::format("{}: tree node index {} out of range", what, k));
  return tree.nodes[k];
}

// Slots of a paired layout of `tree`: one per node, plus the padding slot kPaddingNode when
// the tree has more than one node (a lone root leaf has no pairs, so no padding).
inline uint32_t sibling_pair_slots(const BinaryTree& tree) {
  return static_cast<uint32_t>(tree.nodes.size() + (tree.nodes.size() > 1 ? 1 : 0));
}

inline constexpr uint32_t kNoParentSlot = 0xFFFFFFFFu;

// The placement of the paired layouts: depth-first from the root at slot 0, each inner node's
// children in the next two fresh adjacent slots (child 0 first), pairs from kFirstPairIndex on
// (the padding slot is the caller's). So siblings share a cache-line pair and a node's subtree
// lies near it. Calls visit(node, src, dst, parent_dst, first_child_dst) once per node in that
// order (first_child_dst: the slot of child 0 for an inner node; the next free slot for a leaf;
// parent_dst: kNoParentSlot for the root). Throws Error "<what>: build tree is not a binary
// tree" / "... has unreachable nodes" when the tree does not fill exactly `slots` slots.
template <class Visit>
void place_sibling_pairs(const BinaryTree& tree, uint32_t slots, const char* what, Visit&& visit) {
  if (tree.empty()) return;
  struct Item {
    uint32_t src, dst, parent;
  };
  std::vector<Item> todo{{0, 0, kNoParentSlot}};
  uint32_t next = tree.nodes.size() > 1 ? kFirstPairIndex : 1;
  while (!todo.empty()) {
    const Item it = todo.back();
    todo.pop_back();
    const BinaryNode& n = tree_node_at(tree, it.src, what);
    if (!n.is_leaf() && uint64_t(next) + 2 > slots)
      throw Error(fmt::format("{}: build tree is not a binary tree", what));
    visit(n, it.src, it.dst, it.parent, next);
    if (n.is_leaf()) continue;
    todo.push_back({n.child[1], next + 1, it.dst});
    todo.push_back({n.child[0], next, it.dst});
    next += 2;
  }
  if (next != slots) throw Error(fmt::format("{}: build tree has unreachable nodes", what));
}

}  // namespace raycode
