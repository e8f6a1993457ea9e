#pragma once
#include <cstdint>
#include <span>

#include "raycode/geom/triangle.hpp"
#include "raycode/layout/binary_tree.hpp"

namespace raycode {

// Cost constants of the surface area heuristic, shared by every builder and by the stats.
struct SahCosts {
  float traversal = 1.f;     // C_trav
  float intersection = 1.f;  // C_int
};

// Binned SAH (Wald, "On fast construction of SAH-based bounding volume hierarchies", 2007),
// parallel with oneTBB. Centroid binning; a node becomes a leaf when the SAH says so and it has
// at most max_leaf_refs references, or when it cannot be split.
// bins (2..256) is the bin count of big nodes; nodes of n references use min(bins, 4 + n/20).
// Throws Error on bad configuration (bins outside [2, 256], non-finite or negative costs) and
// on non-finite vertices. BinaryTree::peak_bytes is the builder's peak working memory.
struct SahConfig {
  uint32_t bins = 32;
  uint32_t min_leaf_refs = 1;   // never split a node with this many references or fewer
  uint32_t max_leaf_refs = 8;   // always split a node with more references (while depth allows)
  SahCosts costs{};
  uint32_t threads = 0;         // 0 = all cores
};
BinaryTree build_sah(std::span<const Triangle> triangles, const SahConfig& config = {});

}  // namespace raycode
