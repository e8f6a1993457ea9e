#pragma once
// The raycode-sib layout (docs/layouts.md) made from a build tree, its limits and its check.
// Host only; the node itself is layout/raycode_sib_node.hpp.
#include <cstdint>
#include <string>
#include <vector>

#include "raycode/core/node_array.hpp"
#include "raycode/layout/binary_tree.hpp"
#include "raycode/layout/layout_build.hpp"
#include "raycode/layout/raycode_sib_node.hpp"

namespace raycode {

// Why a tree of `node_count` layout nodes, `ref_count` references and at most `max_leaf_refs`
// references per leaf does not fit the node, as "<value> <what> exceed its limit of <limit> by <excess>
// (<field>)"; empty when it fits. Limits: kRayCodeSibMaxNodes layout nodes, kRayCodeSibMaxRefs
// references, kMaxLeafRefs references per leaf.
std::string raycode_sib_limit_problem(uint64_t node_count, uint64_t ref_count,
                                      uint32_t max_leaf_refs);

// The nodes, in the placement of the ray-code layout (place_sibling_pairs: same indices as
// make_raycode_layout(tree, MaskPolicy::Geo), so the two layouts number nodes alike), with the
// geo masks of raycode-geo (raycode_node_mask). When tree_node is non-null it receives, for each
// node k, the BinaryTree node it came from (kNoTreeNode for the padding node).
// A tree past a limit: when `unavailable` is null, Error "raycode-sib layout: <problem>";
// otherwise an empty layout and *unavailable = the problem (so build_accel can keep every other
// method of a large scene). *unavailable is cleared when the tree fits. A malformed tree is
// always an Error.
NodeArray<RayCodeSibNode> make_raycode_sib_layout(const BinaryTree& tree,
                                                  std::vector<uint32_t>* tree_node = nullptr,
                                                  std::string* unavailable = nullptr);

// Structural check: each node reached once from the root, children after their parent, at even
// indices and adjacent, every child's parent index names its parent, every child's parent mask
// is its parent's mask, the root's link is kRayCodeSibRootLink, leaf counts 1..kMaxLeafRefs and
// ranges inside [0, ref_count), child boxes inside their parent, depth <= kMaxDepth, the limits
// above, and every inner node's mask is raycode_geo_mask of its children's boxes. Throws Error.
void validate(const NodeArray<RayCodeSibNode>& nodes, uint32_t ref_count);

// Past its (narrower) limits raycode-sib is left out, not the whole accel.
template <>
struct LayoutBuild<Layout::RaycodeSib> : NodeArrayStore<RayCodeSibNode> {
  static Stored build(const LayoutInput& in, std::string* unavailable) {
    return make_raycode_sib_layout(in.tree, nullptr, unavailable);
  }
  static void validate(const Stored& n, const LayoutInput& in) {
    raycode::validate(n, in.ref_count);
  }
};

}  // namespace raycode
