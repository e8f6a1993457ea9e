#include "raycode/layout/aila_layout.hpp"

#include <fmt/format.h>

#include "layout/checked_walk.hpp"
#include "layout/sibling_pairs.hpp"
#include "raycode/core/error.hpp"
#include "raycode/layout/limits.hpp"

namespace raycode {
namespace {

void set_box(AilaNode& n, int side, const Box3f& b) {
  float* xy = side == 0 ? n.c0_xy : n.c1_xy;
  xy[0] = b.lo.x;
  xy[1] = b.hi.x;
  xy[2] = b.lo.y;
  xy[3] = b.hi.y;
  n.cz[2 * side] = b.lo.z;
  n.cz[2 * side + 1] = b.hi.z;
}

}  // namespace

std::string aila_limit_problem(uint64_t inner_nodes, uint64_t ref_count) {
  if (ref_count > kAilaMaxRefs)
    return fmt::format("{} references exceed its limit of {} (23-bit first reference)", ref_count,
                       kAilaMaxRefs);
  if (inner_nodes > kAilaMaxNodes)
    return fmt::format("{} nodes exceed its limit of {} (31-bit child index)", inner_nodes,
                       kAilaMaxNodes);
  return {};
}

NodeArray<AilaNode> make_aila_layout(const BinaryTree& tree, std::vector<uint32_t>* tree_node,
                                     std::string* unavailable) {
  if (unavailable) unavailable->clear();
  if (tree_node) tree_node->clear();
  NodeArray<AilaNode> out;
  if (tree.empty()) return out;
  uint64_t inner = 0;
  for (const BinaryNode& n : tree.nodes) inner += !n.is_leaf();
  if (const std::string why = aila_limit_problem(inner, tree.refs.size()); !why.empty()) {
    if (!unavailable) throw Error("aila64 layout: " + why);
    *unavailable = why;
    return out;
  }
  const BinaryNode& root = tree_node_at(tree, 0, "aila64");
  if (root.is_leaf()) {
    // A lone root leaf: child 0 is the leaf under the root's box, child 1 an empty box.
    if (root.ref_count > kMaxLeafRefs) throw Error("aila64: leaf has too many references");
    out.resize(1);
    AilaNode& n = out[0];
    n = AilaNode{};
    set_box(n, 0, root.box);
    set_box(n, 1, Box3f::empty());
    n.child[0] = aila_leaf_word(root.first_ref, root.ref_count);
    n.child[1] = aila_leaf_word(0, 0);
    if (tree_node) tree_node->push_back(0);
    return out;
  }
  out.reserve(inner);
  // Depth-first, child 0's subtree first: each inner node gets the next slot when it is reached.
  struct Item {
    uint32_t src, parent;
    int side;
  };
  std::vector<Item> todo{{0, 0, -1}};
  uint64_t reached = 0;
  while (!todo.empty()) {
    const Item it = todo.back();
    todo.pop_back();
    const BinaryNode& n = tree_node_at(tree, it.src, "aila64");
    if (++reached > tree.nodes.size()) throw Error("aila64: build tree is not a tree");
    int32_t word;
    if (n.is_leaf()) {
      if (n.ref_count > kMaxLeafRefs) throw Error("aila64: leaf has too many references");
      word = aila_leaf_word(n.first_ref, n.ref_count);
    } else {
      word = int32_t(out.size());
      out.push_back(AilaNode{});
      if (tree_node) tree_node->push_back(it.src);
      todo.push_back({n.child[1], uint32_t(word), 1});
      todo.push_back({n.child[0], uint32_t(word), 0});
    }
    if (it.side >= 0) {
      set_box(out[it.parent], it.side, n.box);
      out[it.parent].child[it.side] = word;
    }
  }
  if (reached != tree.nodes.size()) throw Error("aila64: build tree has unreachable nodes");
  return out;
}

void validate(const NodeArray<AilaNode>& nodes, uint32_t ref_count) {
  if (nodes.empty()) return;
  checked_walk(nodes.size(), "aila64", kNoUnreachedNode, [&](uint32_t k, auto&& push) {
    const AilaNode& n = nodes[k];
    if (n.pad[0] != 0 || n.pad[1] != 0)
      throw Error(fmt::format("aila64: node {} has non-zero padding", k));
    for (int side = 0; side < 2; ++side) {
      const int32_t c = n.child[side];
      const Box3f b = side == 0 ? n.box0() : n.box1();
      if (c >= 0) {
        if (uint32_t(c) <= k || uint32_t(c) >= nodes.size())
          throw Error(fmt::format("aila64: node {} child {} out of order or range", k, c));
        const AilaNode& ch = nodes[c];
        if (!b.contains(ch.box0()) || !b.contains(ch.box1()))
          throw Error(fmt::format("aila64: node {} child {} boxes not inside its box", k, c));
        push(uint32_t(c));
        continue;
      }
      const uint32_t first = aila_leaf_first(c), count = aila_leaf_count(c);
      const bool lone_empty = nodes.size() == 1 && side == 1 && count == 0 && b.is_empty();
      if (count == 0 && !lone_empty)
        throw Error(fmt::format("aila64: node {} has an empty leaf", k));
      if (uint64_t(first) + count > ref_count)
        throw Error(fmt::format("aila64: node {} leaf references past the end", k));
    }
  });
}

}  // namespace raycode
