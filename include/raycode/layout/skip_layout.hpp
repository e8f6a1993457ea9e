#pragma once
// The threaded (skip-pointer) layout of Thrane & Simonsen (2005) made from a build tree, and
// its check. Host only; the node itself is layout/skip_node.hpp.
#include <cstdint>
#include <string>
#include <vector>

#include "raycode/core/node_array.hpp"
#include "raycode/layout/binary_tree.hpp"
#include "raycode/layout/layout_build.hpp"
#include "raycode/layout/skip_node.hpp"

namespace raycode {

// Which child of an inner node comes first in depth-first order (and so is visited first by
// every ray, whatever its direction).
enum class SkipOrder {
  Fixed,   // child[0], the lower (negative) side of the split, for every node
  Random,  // a seeded coin per node (Thrane & Simonsen's shuffle): no bias, no best case
};

// The seed of skip-random in every Accel (fixed, so that runs are reproducible).
inline constexpr uint64_t kSkipRandomSeed = 0x5EED;

// The nodes in depth-first order, nodes[0] the root. When tree_node is non-null it receives,
// for each node k, the BinaryTree node that node k came from (for tests and tools; the
// tracer needs no map). Throws Error on a malformed tree or a leaf over kMaxLeafRefs references.
NodeArray<SkipNode> make_skip_layout(const BinaryTree& tree, SkipOrder order,
                                     uint64_t seed = kSkipRandomSeed,
                                     std::vector<uint32_t>* tree_node = nullptr);

// Checks a skip layout: depth-first structure (the first child of an inner node is the next
// node, the second follows the first's subtree, the skip index is the end of the subtree, the
// root's subtree is the whole array), leaf ranges inside [0, ref_count), leaf sizes in
// 1..kMaxLeafRefs, child boxes inside their parent, depth <= kMaxDepth. Throws Error.
void validate(const NodeArray<SkipNode>& nodes, uint32_t ref_count);

template <>
struct LayoutBuild<Layout::SkipFixed> : NodeArrayStore<SkipNode> {
  static Stored build(const LayoutInput& in, std::string*) {
    return make_skip_layout(in.tree, SkipOrder::Fixed);
  }
  static void validate(const Stored& n, const LayoutInput& in) {
    raycode::validate(n, in.ref_count);
  }
};
template <>
struct LayoutBuild<Layout::SkipRandom> : NodeArrayStore<SkipNode> {
  static Stored build(const LayoutInput& in, std::string*) {
    return make_skip_layout(in.tree, SkipOrder::Random, kSkipRandomSeed);
  }
  static void validate(const Stored& n, const LayoutInput& in) {
    raycode::validate(n, in.ref_count);
  }
};

}  // namespace raycode
