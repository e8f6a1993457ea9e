#pragma once
#include <cstdint>
#include <span>

#include "raycode/build/sah.hpp"

namespace raycode {

// Spatial-split BVH (Stich, Friedrich, Dietrich, "Spatial Splits in Bounding Volume
// Hierarchies", HPG 2009), on the top-down driver shared with build_sah and build_median.
//
// Each node tries the binned SAH object split (centroid bins: sah.bins, fewer in small nodes,
// min(sah.bins, 4 + N/8)) and, when the children of the best object split overlap by more than
// alpha · A(root) and the node has more than two references, a spatial split: the node box is
// cut into min(spatial_bins, 4 + N/16) slabs per axis, each straddling reference's triangle is
// chopped at the slab planes (pieces cut to its reference box: a conservative estimate), and the
// plane with the best SAH among those whose children fit the node's reference room wins. It is
// performed exactly: references straddling it are cut (triangle ∩ reference box ∩ half-space,
// so reference boxes are exact up to a rounding margin) or unsplit (kept on one side) where
// that is cheaper.
// Leaves: N <= sah.min_leaf_refs, or C_int·N <= the best split cost and N <= sah.max_leaf_refs;
// costs are the true SAH (C_trav + C_int·(A_L·N_L + A_R·N_R) / A).
// The total references never exceed ref_budget × triangles: the free room is handed down to the
// children in proportion to their reference counts, so the tree does not depend on the thread
// count (sah.threads, 0 = all cores); the same input always gives the same tree.
// BinaryTree::ref_boxes holds the chopped box of each reference; peak_bytes the builder's peak
// working memory.
struct SbvhConfig {
  // Object-split binning, leaf sizes, costs, threads. Leaves of up to 16 references: with
  // spatial splits the SAH favours larger leaves than plain SAH does.
  SahConfig sah{.bins = 32, .min_leaf_refs = 1, .max_leaf_refs = 16, .costs = {}, .threads = 0};
  uint32_t spatial_bins = 32;
  float alpha = 1e-5f;     // try spatial splits when overlap area > alpha · A(root)
  float ref_budget = 2.f;  // at most ref_budget × triangles references in all (>= 1)
};
// Throws Error on bad configuration (bins outside [2, 256], non-finite or negative costs,
// ref_budget < 1, negative alpha) or non-finite vertices.
BinaryTree build_sbvh(std::span<const Triangle> triangles, const SbvhConfig& config = {});

}  // namespace raycode
