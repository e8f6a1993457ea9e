// The raycode-sib layout converted from the binary build tree: the sibling-pair placement and the
// geo masks of the ray-code layout, each node also holding its parent's mask; and its check.
#include "raycode/layout/raycode_sib_layout.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "raycode/core/error.hpp"
#include "raycode/layout/raycode_layout.hpp"
#include "layout/checked_walk.hpp"
#include "layout/sibling_pairs.hpp"

namespace raycode {
namespace {

constexpr const char* kWhat = "raycode-sib layout";

}  // namespace

std::string raycode_sib_limit_problem(uint64_t node_count, uint64_t ref_count,
                                      uint32_t max_leaf_refs) {
  if (node_count > kRayCodeSibMaxNodes)
    return fmt::format("{} nodes exceed its limit of {} by {} (24-bit parent index)", node_count,
                       kRayCodeSibMaxNodes, node_count - kRayCodeSibMaxNodes);
  if (ref_count > kRayCodeSibMaxRefs)
    return fmt::format("{} references exceed its limit of {} by {} (23-bit first reference)",
                       ref_count, kRayCodeSibMaxRefs, ref_count - kRayCodeSibMaxRefs);
  if (max_leaf_refs > kMaxLeafRefs)
    return fmt::format("a leaf has {} references, {} over its limit of {} (8-bit count)",
                       max_leaf_refs, max_leaf_refs - kMaxLeafRefs, kMaxLeafRefs);
  return {};
}

NodeArray<RayCodeSibNode> make_raycode_sib_layout(const BinaryTree& tree,
                                                  std::vector<uint32_t>* tree_node,
                                                  std::string* unavailable) {
  NodeArray<RayCodeSibNode> out;
  if (tree_node) tree_node->clear();
  if (unavailable) unavailable->clear();
  if (tree.empty()) return out;
  uint32_t max_leaf = 0;
  for (const BinaryNode& n : tree.nodes) max_leaf = std::max(max_leaf, n.ref_count);
  const uint32_t slots = sibling_pair_slots(tree);
  const std::string problem = raycode_sib_limit_problem(slots, tree.refs.size(), max_leaf);
  if (!problem.empty()) {
    if (!unavailable) throw Error(fmt::format("{}: {}", kWhat, problem));
    *unavailable = problem;
    return out;
  }
  out.resize(slots);
  if (tree_node) tree_node->assign(out.size(), kNoTreeNode);
  // The padding slot: an unvisited empty leaf with the root's link.
  if (out.size() > 1) out[kPaddingNode] = RayCodeSibNode{Box3f::empty(), 0x80000000u, kRayCodeSibRootLink};
  // Pre-order: a parent is placed before its children, so it writes its mask into its
  // children's links (bits 24..31) and each child then adds its parent index (bits 0..23).
  out[0].link = kRayCodeSibRootLink;
  place_sibling_pairs(tree, slots, kWhat,
                      [&](const BinaryNode& n, uint32_t src, uint32_t dst, uint32_t parent_dst,
                          uint32_t first_child) {
    RayCodeSibNode& o = out[dst];
    if (tree_node) (*tree_node)[dst] = src;
    o.box = n.box;
    if (parent_dst != kNoParentSlot) o.link = (o.link & 0xFF000000u) | parent_dst;
    if (n.is_leaf()) {
      o.index = 0x80000000u | (n.ref_count << 23) | n.first_ref;
      return;
    }
    const uint32_t mask = raycode_node_mask(tree, n, src, MaskPolicy::Geo, kWhat);
    o.index = (mask << 23) | (first_child >> 1);
    out[first_child].link = mask << 24;
    out[first_child + 1].link = mask << 24;
  });
  return out;
}

void validate(const NodeArray<RayCodeSibNode>& nodes, uint32_t ref_count) {
  if (nodes.empty()) return;
  const std::string problem = raycode_sib_limit_problem(nodes.size(), ref_count, 0);
  if (!problem.empty()) throw Error(fmt::format("{}: {}", kWhat, problem));
  if (nodes[0].link != kRayCodeSibRootLink)
    throw Error(fmt::format("{}: root has link {:#010x}, not {:#010x}", kWhat, nodes[0].link,
                            kRayCodeSibRootLink));
  checked_walk(nodes.size(), kWhat, padding_node_of(nodes.size()), [&](uint32_t k, auto&& push) {
    const RayCodeSibNode& n = nodes[k];
    if (n.is_leaf()) {
      if (n.count() == 0) throw Error(fmt::format("{}: leaf {} has no references", kWhat, k));
      if (uint64_t(n.first_ref()) + n.count() > ref_count)
        throw Error(fmt::format("{}: leaf {} references past the end", kWhat, k));
      return;
    }
    const uint32_t c = n.child();
    if (c <= k || uint64_t(c) + 1 >= nodes.size())
      throw Error(fmt::format("{}: node {} has child index {} out of range", kWhat, k, c));
    const uint32_t mask = raycode_geo_mask(nodes[c].box, nodes[c + 1].box);
    if (n.mask() != mask)
      throw Error(fmt::format("{}: node {} has mask {:#04x}, not its geo mask {:#04x}", kWhat, k,
                              n.mask(), mask));
    for (uint32_t ch = c; ch < c + 2; ++ch) {
      if (nodes[ch].parent() != k)
        throw Error(fmt::format("{}: node {} names parent {}, its parent is {}", kWhat, ch,
                                nodes[ch].parent(), k));
      if (nodes[ch].parent_mask() != n.mask())
        throw Error(fmt::format("{}: node {} holds parent mask {:#04x}, its parent's is {:#04x}",
                                kWhat, ch, nodes[ch].parent_mask(), n.mask()));
      if (!n.box.contains(nodes[ch].box))
        throw Error(fmt::format("{}: child {} box not inside parent {}", kWhat, ch, k));
      push(ch);
    }
  });
}

}  // namespace raycode
