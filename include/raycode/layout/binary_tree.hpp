#pragma once
// The binary build tree every builder returns and every layout converts (host only).
#include <cstdint>
#include <string>
#include <vector>

#include "raycode/core/box.hpp"
#include "raycode/layout/limits.hpp"

namespace raycode {


struct BinaryNode {
  Box3f box;
  uint32_t child[2] = {0, 0};   // inner: child[0] is the lower side of the split, child[1] the upper
  uint32_t first_ref = 0;       // leaf: refs[first_ref .. first_ref + ref_count)
  uint32_t ref_count = 0;       // 0 for inner nodes
  int32_t split_axis = -1;      // inner: axis of the split (0,1,2); -1 for leaves
  bool is_leaf() const { return ref_count > 0; }
};

// nodes[0] is the root; an empty scene has no nodes. refs[i] is a triangle index (load order);
// spatial-split builders may reference one triangle from several leaves.
struct BinaryTree {
  std::vector<BinaryNode> nodes;
  std::vector<uint32_t> refs;
  std::vector<Box3f> ref_boxes;  // optional (SBVH): the clipped box of each reference
  uint64_t peak_bytes = 0;       // optional: the builder's peak working memory (0 = not reported)
  bool empty() const { return nodes.empty(); }
};

// Statistics of a tree, with the cost constants used for SAH and EPO.
struct TreeStats {
  uint32_t nodes = 0, leaves = 0, depth = 0, refs = 0, max_leaf_refs = 0;
  double sah_cost = 0.0;  // (Σ_inner C_trav·A(n) + Σ_leaf C_int·N(n)·A(n)) / A(root)
  double epo = 0.0;       // Aila, Karras, Laine, "On quality metrics of BVHs", HPG 2013
  double build_ms = 0.0;
  uint64_t peak_bytes = 0;
};

// Checks the structure (every node reachable once, children boxes inside parents, leaf ranges
// inside refs, refs valid triangle indices, depth <= kMaxDepth, leaf sizes); throws Error.
void validate(const BinaryTree& tree, uint32_t triangle_count);

}  // namespace raycode
