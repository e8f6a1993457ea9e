#pragma once
// The gpu-stack-aila layout (layout/aila_node.hpp) made from a build tree, and its check. Host
// only.
#include <cstdint>
#include <string>
#include <vector>

#include "raycode/core/node_array.hpp"
#include "raycode/layout/aila_node.hpp"
#include "raycode/layout/binary_tree.hpp"
#include "raycode/layout/layout_build.hpp"

namespace raycode {

// Why a tree of `inner_nodes` inner nodes and `ref_count` references does not fit the node
// ("<value> references exceed its limit of 8388608 (23-bit first reference)"); empty when it fits.
std::string aila_limit_problem(uint64_t inner_nodes, uint64_t ref_count);

// The inner nodes of the tree, depth-first from the root at 0 (child 0's subtree first, so a
// node's near descendants follow it in memory). When tree_node is non-null it receives, for each
// node k, the BinaryTree node it came from. A tree past a limit: when `unavailable` is null,
// Error "aila64 layout: <problem>"; otherwise an empty layout and *unavailable = the problem
// (cleared when the tree fits). A malformed tree is always an Error.
NodeArray<AilaNode> make_aila_layout(const BinaryTree& tree,
                                     std::vector<uint32_t>* tree_node = nullptr,
                                     std::string* unavailable = nullptr);

// Structural check: each node reached once from the root, inner children after their parent,
// leaf counts 0..kMaxLeafRefs (0 only for the empty box of a lone root leaf) and ranges inside
// [0, ref_count), depth <= kMaxDepth, zero padding. Throws Error.
void validate(const NodeArray<AilaNode>& nodes, uint32_t ref_count);

// Past its limits gpu-stack-aila's layout is left out, not the whole accel.
template <>
struct LayoutBuild<Layout::Aila64> : NodeArrayStore<AilaNode> {
  static Stored build(const LayoutInput& in, std::string* unavailable) {
    return make_aila_layout(in.tree, nullptr, unavailable);
  }
  static void validate(const Stored& n, const LayoutInput& in) {
    raycode::validate(n, in.ref_count);
  }
};

}  // namespace raycode
