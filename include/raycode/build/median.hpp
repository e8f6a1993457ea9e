#pragma once
#include <cstdint>
#include <span>

#include "raycode/geom/triangle.hpp"
#include "raycode/layout/binary_tree.hpp"

namespace raycode {

// The naive reference: object median of the centroids along the largest centroid extent.
struct MedianConfig {
  uint32_t max_leaf_refs = 4;
};
BinaryTree build_median(std::span<const Triangle> triangles, const MedianConfig& config = {});

}  // namespace raycode
