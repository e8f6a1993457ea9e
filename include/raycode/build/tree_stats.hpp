#pragma once
#include <span>

#include "raycode/build/sah.hpp"
#include "raycode/layout/binary_tree.hpp"

namespace raycode {

// Nodes, leaves, depth, refs, SAH cost and (when with_epo) EPO of a tree.
// EPO = Σ_n C(n) · Σ_{t not referenced in subtree(n)} A(t ∩ box(n)) / Σ_t A(t),
// C(n) = C_trav for inner nodes and C_int · N(n) for leaves (Aila, Karras, Laine 2013).
TreeStats compute_tree_stats(const BinaryTree& tree, std::span<const Triangle> triangles,
                             const SahCosts& costs = {}, bool with_epo = false);

}  // namespace raycode
