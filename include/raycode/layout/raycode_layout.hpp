#pragma once
// The ray-code layout (docs/layouts.md) made from a build tree, its two mask policies, and
// its check. Host only; the node itself is layout/raycode_node.hpp.
#include <cstdint>
#include <string>
#include <vector>

#include "raycode/core/box.hpp"
#include "raycode/core/node_array.hpp"
#include "raycode/layout/binary_tree.hpp"
#include "raycode/layout/layout_build.hpp"
#include "raycode/layout/raycode_node.hpp"

namespace raycode {

enum class MaskPolicy {
  // The axis tables: 0xAA / 0xCC / 0xF0 from the split axis (raycode-axis, hapala).
  Axis,
  // Bit c set when dot(centroid(child 1) − centroid(child 0), d_c) < 0, d_c the diagonal of
  // octant c, centroid the box centre (raycode-geo). Needs no split axis, so it works for any
  // builder. When the children are well separated along the split axis a (|Δ_a| larger than
  // the sum of the other two components of Δ, and child 1 on the upper side) the sign of the
  // dot product is the sign of d_c[a], so geo equals the axis mask.
  Geo,
};

// The geo mask of an inner node with children boxes `first` (child 0) and `second` (child 1).
// A tie (dot = 0: centres coincide or Δ is orthogonal to d_c) keeps the stored order.
inline uint32_t raycode_geo_mask(const Box3f& first, const Box3f& second) {
  const Vec3f delta = second.center() - first.center();
  uint32_t mask = 0;
  for (uint32_t c = 0; c < 8; ++c) {
    const Vec3f d{(c & 1u) ? -1.f : 1.f, (c & 2u) ? -1.f : 1.f, (c & 4u) ? -1.f : 1.f};
    if (dot(delta, d) < 0.f) mask |= 1u << c;
  }
  return mask;
}

// The mask `policy` gives the inner build-tree node n (index src in tree): the axis table of its
// split axis, or raycode_geo_mask of its children's boxes. The one mask rule of every layout
// that stores masks (ray-code, raycode-sib). Throws Error "<what>: ..." for Axis on a node
// without a split axis and for a child index out of range.
uint32_t raycode_node_mask(const BinaryTree& tree, const BinaryNode& n, uint32_t src,
                           MaskPolicy policy, const char* what);

// The tree_node entry of the padding node.
inline constexpr uint32_t kNoTreeNode = 0xFFFFFFFFu;

// The nodes, nodes[0] the root, siblings adjacent with child 0 first (the placement of
// make_bvh32). When tree_node is non-null it receives, for each node k, the BinaryTree node
// that node k came from (kNoTreeNode for the padding node; for tests and tools, the tracer
// needs no map). Throws Error on a malformed tree or when a limit of the node is exceeded (see
// check_raycode_limits).
NodeArray<RayCodeNode> make_raycode_layout(const BinaryTree& tree, MaskPolicy policy,
                                           std::vector<uint32_t>* tree_node = nullptr);

// The limits of the 32-byte node, checked before conversion with a one-line Error: at most
// kRayCodeMaxNodes nodes (31-bit child index), at most kRayCodeMaxRefs references (31-bit
// first reference), 1..kMaxLeafRefs (255) references per leaf (8-bit count).
void check_raycode_limits(uint64_t node_count, uint64_t ref_count, uint32_t max_leaf_refs);

// Structural check: each node reached once from the root, children after their parent and
// adjacent, every child's parent index names its parent, the root's is kRayCodeNoParent, leaf
// counts in 1..kMaxLeafRefs and ranges inside [0, ref_count), child boxes inside their parent,
// depth <= kMaxDepth, the limits above. Any mask passes. Throws Error.
void validate(const NodeArray<RayCodeNode>& nodes, uint32_t ref_count);
// The same, and every inner node's mask is what `policy` gives: for Axis one of 0xAA, 0xCC,
// 0xF0; for Geo exactly raycode_geo_mask of its children's boxes.
void validate(const NodeArray<RayCodeNode>& nodes, uint32_t ref_count, MaskPolicy policy);

template <>
struct LayoutBuild<Layout::RaycodeAxis> : NodeArrayStore<RayCodeNode> {
  static Stored build(const LayoutInput& in, std::string*) {
    return make_raycode_layout(in.tree, MaskPolicy::Axis);
  }
  static void validate(const Stored& n, const LayoutInput& in) {
    raycode::validate(n, in.ref_count, MaskPolicy::Axis);
  }
};
template <>
struct LayoutBuild<Layout::RaycodeGeo> : NodeArrayStore<RayCodeNode> {
  static Stored build(const LayoutInput& in, std::string*) {
    return make_raycode_layout(in.tree, MaskPolicy::Geo);
  }
  static void validate(const Stored& n, const LayoutInput& in) {
    raycode::validate(n, in.ref_count, MaskPolicy::Geo);
  }
};

}  // namespace raycode
