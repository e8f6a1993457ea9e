// The ray-code layout converted from the binary build tree (the sibling-pair placement of the
// standard layout, plus parent indices and swap masks), and its checks.
#include "raycode/layout/raycode_layout.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "raycode/core/error.hpp"
#include "layout/checked_walk.hpp"
#include "layout/sibling_pairs.hpp"

namespace raycode {

void check_raycode_limits(uint64_t node_count, uint64_t ref_count, uint32_t max_leaf_refs) {
  if (node_count > kRayCodeMaxNodes)
    throw Error(
        fmt::format("ray-code layout: {} nodes exceed the limit of {} by {} (31-bit child index)",
                    node_count, kRayCodeMaxNodes, node_count - kRayCodeMaxNodes));
  if (ref_count > kRayCodeMaxRefs)
    throw Error(fmt::format(
        "ray-code layout: {} references exceed the limit of {} by {} (31-bit first reference)",
        ref_count, kRayCodeMaxRefs, ref_count - kRayCodeMaxRefs));
  if (max_leaf_refs > kMaxLeafRefs)
    throw Error(fmt::format(
        "ray-code layout: a leaf has {} references, {} over the limit of {} (8-bit count)",
        max_leaf_refs, max_leaf_refs - kMaxLeafRefs, kMaxLeafRefs));
}

uint32_t raycode_node_mask(const BinaryTree& tree, const BinaryNode& n, uint32_t src,
                           MaskPolicy policy, const char* what) {
  if (policy == MaskPolicy::Axis) {
    if (n.split_axis < 0 || n.split_axis > 2)
      throw Error(fmt::format("{}: inner node {} has no split axis (use geo)", what, src));
    return raycode_axis_mask(uint32_t(n.split_axis));
  }
  return raycode_geo_mask(tree_node_at(tree, n.child[0], what).box,
                          tree_node_at(tree, n.child[1], what).box);
}

NodeArray<RayCodeNode> make_raycode_layout(const BinaryTree& tree, MaskPolicy policy,
                                           std::vector<uint32_t>* tree_node) {
  NodeArray<RayCodeNode> out;
  if (tree_node) tree_node->clear();
  if (tree.empty()) return out;
  uint32_t max_leaf = 0;
  for (const BinaryNode& n : tree.nodes) max_leaf = std::max(max_leaf, n.ref_count);
  check_raycode_limits(tree.nodes.size(), tree.refs.size(), max_leaf);
  out.resize(sibling_pair_slots(tree));
  if (tree_node) tree_node->assign(out.size(), kNoTreeNode);
  // The padding slot is an unvisited empty leaf; with the root it holds kRayCodeNoParent.
  if (out.size() > 1) {
    out[kPaddingNode] = RayCodeNode{Box3f::empty(), 0x80000000u, 0};
    set_raycode_parent(out.data(), 0, kRayCodeNoParent);
  }
  place_sibling_pairs(
      tree, uint32_t(out.size()), "ray-code layout",
      [&](const BinaryNode& n, uint32_t src, uint32_t dst, uint32_t, uint32_t first_child) {
        RayCodeNode& o = out[dst];
        if (tree_node) (*tree_node)[dst] = src;
        o.box = n.box;
        // The parent halves are written with the pair (below, by the parent), so keep them here.
        const uint32_t half = dst == 0 ? (kRayCodeNoParent & 0x00FFFFFFu) : o.parent_half();
        if (n.is_leaf()) {
          o.index = 0x80000000u | n.first_ref;
          o.link = (n.ref_count << 24) | half;
          return;
        }
        const uint32_t mask = raycode_node_mask(tree, n, src, policy, "ray-code layout");
        o.index = first_child;
        o.link = (mask << 24) | half;
        // Pre-order: the children are placed after this node, so their pair gets its parent now.
        set_raycode_parent(out.data(), first_child, dst);
      });
  return out;
}

void validate(const NodeArray<RayCodeNode>& nodes, uint32_t ref_count) {
  if (nodes.empty()) return;
  check_raycode_limits(nodes.size(), 0, 0);
  // A lone root leaf has no padding node, so only its own half.
  const uint32_t root_parent =
      nodes.size() == 1 ? nodes[0].parent_half() | 0xFF000000u : raycode_parent(nodes.data(), 0);
  if (root_parent != kRayCodeNoParent)
    throw Error(fmt::format("ray-code layout: root has parent {}", root_parent));
  if (nodes.size() % 2 != 0 && nodes.size() > 1)
    throw Error(fmt::format("ray-code layout: {} nodes, not root, padding and sibling pairs",
                            nodes.size()));
  checked_walk(nodes.size(), "ray-code layout", padding_node_of(nodes.size()),
               [&](uint32_t k, auto&& push) {
    const RayCodeNode& n = nodes[k];
    if (n.is_leaf()) {
      if (n.count() == 0) throw Error(fmt::format("ray-code layout: leaf {} has no references", k));
      if (uint64_t(n.first()) + n.count() > ref_count)
        throw Error(fmt::format("ray-code layout: leaf {} references past the end", k));
      return;
    }
    const uint32_t c = n.first();
    if (c <= k || uint64_t(c) + 1 >= nodes.size())
      throw Error(fmt::format("ray-code layout: node {} has child index {} out of range", k, c));
    if (c % 2 != 0)
      throw Error(fmt::format("ray-code layout: node {} has child index {}, not even", k, c));
    if (nodes[c + 1].parent_half() >> (32 - kRayCodeParentLowBits) != 0)
      throw Error(fmt::format("ray-code layout: node {} holds parent bits past 32", c + 1));
    for (uint32_t ch = c; ch < c + 2; ++ch) {
      if (raycode_parent(nodes.data(), ch) != k)
        throw Error(fmt::format("ray-code layout: node {} names parent {}, its parent is {}", ch,
                                raycode_parent(nodes.data(), ch), k));
      if (!n.box.contains(nodes[ch].box))
        throw Error(fmt::format("ray-code layout: child {} box not inside parent {}", ch, k));
      push(ch);
    }
  });
}

void validate(const NodeArray<RayCodeNode>& nodes, uint32_t ref_count, MaskPolicy policy) {
  validate(nodes, ref_count);
  for (size_t k = 0; k < nodes.size(); ++k) {
    const RayCodeNode& n = nodes[k];
    if (n.is_leaf() || k == padding_node_of(nodes.size())) continue;
    const uint32_t m = n.mask();
    const bool ok = policy == MaskPolicy::Axis
                        ? (m == 0xAAu || m == 0xCCu || m == 0xF0u)
                        : m == raycode_geo_mask(nodes[n.first()].box, nodes[n.first() + 1].box);
    if (!ok)
      throw Error(fmt::format("ray-code layout: node {} has mask {:#04x}, not a {} mask", k, m,
                              policy == MaskPolicy::Axis ? "split-axis" : "geo"));
  }
}

}  // namespace raycode
