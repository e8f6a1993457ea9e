#pragma once
#include <span>

#include "raycode/build/sah.hpp"
#include "raycode/layout/binary_tree.hpp"

namespace raycode {

// Nodes, leaves, depth (root = 1), refs (sum of leaf sizes), max_leaf_refs, SAH cost and (when
// with_epo) EPO of a tree; an empty tree gives zeros. build_ms and peak_bytes are left 0 (the
// caller knows them).
//
// SAH = (Σ_inner C_trav·A(n) + Σ_leaf C_int·N(n)·A(n)) / A(root), A the surface area of the
// node box and N(n) the references of leaf n (for a zero-area root every A(n)/A(root) is 1).
//
// EPO (Aila, Karras, Laine, "On quality metrics of bounding volume hierarchies", HPG 2013), the
// variant implemented:
//   EPO = Σ_n C(n) · Σ_{t ∉ T(n)} A(t ∩ box(n)) / Σ_t A(t),
//   C(n) = C_trav for inner nodes and C_int · N(n) for leaves,
// n over every node (the root contributes 0), t over the scene's triangles, T(n) the triangles
// referenced by a leaf of subtree(n) (a triangle referenced anywhere in subtree(n) is excluded
// whole, also with spatial splits), A(t ∩ box) the area of the triangle clipped to the closed
// box (Sutherland–Hodgman), Σ_t A(t) over all triangles once (EPO = 0 when that is 0).
// Candidates come from a box-overlap traversal of the same tree that skips subtree(n); the
// nodes are processed in parallel (oneTBB) and summed in a fixed order (deterministic).
TreeStats compute_tree_stats(const BinaryTree& tree, std::span<const Triangle> triangles,
                             const SahCosts& costs = {}, bool with_epo = false);

// Area of the part of triangle t inside the closed box b (clipping in double precision).
double clipped_triangle_area(const Triangle& t, const Box3f& b);

}  // namespace raycode
