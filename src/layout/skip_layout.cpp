// The threaded skip-pointer layout (Thrane & Simonsen 2005) converted from the binary build
// tree, and its check.
#include "raycode/layout/skip_layout.hpp"

#include <fmt/format.h>

#include "raycode/core/error.hpp"
#include "raycode/core/rng.hpp"
#include "layout/sibling_pairs.hpp"

namespace raycode {

NodeArray<SkipNode> make_skip_layout(const BinaryTree& tree, SkipOrder order, uint64_t seed,
                                     std::vector<uint32_t>* tree_node) {
  NodeArray<SkipNode> out;
  if (tree_node) tree_node->clear();
  if (tree.empty()) return out;
  out.reserve(tree.nodes.size());
  if (tree_node) tree_node->reserve(tree.nodes.size());
  // Depth-first with an explicit stack; an inner node's skip index is patched when the walk
  // leaves its subtree (the marker entry below).
  struct Item {
    uint32_t src;    // the tree node to visit (when patch is kNoPatch)
    uint32_t patch;  // kNoPatch: visit src; else: set out[patch].index = current size
  };
  constexpr uint32_t kNoPatch = 0xFFFFFFFFu;
  std::vector<Item> todo{{0, kNoPatch}};
  while (!todo.empty()) {
    const Item it = todo.back();
    todo.pop_back();
    if (it.patch != kNoPatch) {
      out[it.patch].index = static_cast<uint32_t>(out.size());
      continue;
    }
    if (out.size() >= tree.nodes.size())
      throw Error("skip layout: build tree is not a tree (a node is reached twice)");
    const BinaryNode& n = tree_node_at(tree, it.src, "skip layout");
    const uint32_t k = static_cast<uint32_t>(out.size());
    if (tree_node) tree_node->push_back(it.src);
    if (n.is_leaf()) {
      if (n.ref_count > kMaxLeafRefs)
        throw Error(fmt::format("skip layout: leaf with {} references (limit {})", n.ref_count,
                                kMaxLeafRefs));
      out.push_back({n.box, n.first_ref, n.ref_count});
      continue;
    }
    out.push_back({n.box, 0u, 0u});
    const bool swap = order == SkipOrder::Random && (splitmix64(seed ^ splitmix64(it.src)) & 1u);
    todo.push_back({0, k});                                  // after both subtrees: patch skip
    todo.push_back({n.child[swap ? 0 : 1], kNoPatch});       // second in depth-first order
    todo.push_back({n.child[swap ? 1 : 0], kNoPatch});       // first: the next node
  }
  if (out.size() != tree.nodes.size())
    throw Error("skip layout: build tree has unreachable nodes");
  return out;
}

void validate(const NodeArray<SkipNode>& nodes, uint32_t ref_count) {
  if (nodes.empty()) return;
  const uint64_t n = nodes.size();
  // Recursive descent over the depth-first array: subtree(k) returns the index after the
  // subtree rooted at k. Depth is limited, so a corrupted array cannot recurse deeply.
  struct Walker {
    const NodeArray<SkipNode>& nodes;
    uint32_t ref_count;
    uint64_t subtree(uint64_t k, uint32_t depth) const {
      if (k >= nodes.size())
        throw Error(fmt::format("skip layout: node index {} out of range", k));
      if (depth > kMaxDepth) throw Error(fmt::format("skip layout: depth exceeds {}", kMaxDepth));
      const SkipNode& node = nodes[k];
      if (node.is_leaf()) {
        if (node.count > kMaxLeafRefs)
          throw Error(fmt::format("skip layout: leaf {} has {} references (limit {})", k,
                                  node.count, kMaxLeafRefs));
        if (uint64_t(node.index) + node.count > ref_count)
          throw Error(fmt::format("skip layout: leaf {} references past the end", k));
        return k + 1;
      }
      const uint64_t second = subtree(k + 1, depth + 1);
      const uint64_t end = subtree(second, depth + 1);
      if (node.index != end)
        throw Error(fmt::format("skip layout: node {} skips to {}, its subtree ends at {}", k,
                                node.index, end));
      for (uint64_t c : {k + 1, second})
        if (!node.box.contains(nodes[c].box))
          throw Error(fmt::format("skip layout: child {} box not inside parent {}", c, k));
      return end;
    }
  };
  const uint64_t end = Walker{nodes, ref_count}.subtree(0, 1);
  if (end != n)
    throw Error(fmt::format("skip layout: the root's subtree ends at {} of {} nodes", end, n));
}

}  // namespace raycode
