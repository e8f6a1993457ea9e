#pragma once
#include <cstdint>
#include <span>

#include "raycode/build/sah.hpp"

namespace raycode {

// Spatial-split BVH (Stich, Friedrich, Dietrich, "Spatial Splits in Bounding Volume
// Hierarchies", HPG 2009). Implemented in src/sbvh.cpp.
struct SbvhConfig {
  SahConfig sah{};              // object-split binning, leaf sizes, costs, threads
  uint32_t spatial_bins = 32;
  float alpha = 1e-5f;          // try spatial splits when overlap area > alpha · A(root)
  float ref_budget = 2.f;       // at most ref_budget × triangles references in all
};
BinaryTree build_sbvh(std::span<const Triangle> triangles, const SbvhConfig& config = {});

}  // namespace raycode
