#pragma once
#include <cstdint>
#include <span>

#include "raycode/geom/triangle.hpp"
#include "raycode/layout/binary_tree.hpp"

namespace raycode {

// The naive reference: object median of the centroids along the largest centroid extent (ties
// by triangle id), down to leaves of at most max_leaf_refs references.
struct MedianConfig {
  uint32_t max_leaf_refs = 4;
  uint32_t threads = 0;  // 0 = all cores
};
BinaryTree build_median(std::span<const Triangle> triangles, const MedianConfig& config = {});

}  // namespace raycode
