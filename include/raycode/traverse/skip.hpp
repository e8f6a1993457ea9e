#pragma once
// "skip-fixed" and "skip-random": the threaded traversal of Thrane & Simonsen (2005). The
// layout is depth-first, so the walk is a single forward scan: a hit box leads to the next
// node, a missed inner box to its skip index. The child order is baked into the layout (fixed
// or shuffled at build time), the same for every ray direction (docs/raycode-method.md).
#include <cstdint>

#include "raycode/core/dcheck.hpp"
#include "raycode/geom/slab.hpp"
#include "raycode/layout/skip_node.hpp"
#include "raycode/traverse/recording.hpp"
#include "raycode/traverse/tags.hpp"

namespace raycode {

// Per-ray state besides the current node: none, the skip links are in the nodes.
inline constexpr uint32_t kSkipStateBytes = 0;

// node_visits = box_tests: nodes made current. Every step moves forward (validate() checks
// skip > k), so a valid layout takes at most node_count steps; the guard of 2 × node_count + 2
// steps ends the walk on a corrupted one.
template <class HitKind, class CountKind, class LeafFn>
RAYCODE_HD void traverse_skip(const SkipView skip, const BoxRay& ray, float tmin, float& tmax,
                              LeafFn&& leaf, Counters<CountKind>& ctr) {
  const uint32_t n = skip.node_count;
  uint32_t k = 0;
  for (uint32_t steps = 2 * n + 2; k < n && steps != 0; --steps) {
    const SkipNode& node = skip.nodes[k];
    // The loop bound keeps k in range; an inner node's skip index may end the walk (= n).
    RAYCODE_DCHECK(node.is_leaf() || node.index <= n);
    ctr.node_visit();
    record_fetch(ctr, k);
    ctr.box_test(node.box, ray, tmin, tmax);
    record_box_test(ctr, k);
    const bool hit = intersect_box(node.box, ray, tmin, tmax).hit;
    if (hit && node.is_leaf() && leaf(node.index, node.count, tmax) && is_any_hit<HitKind>) return;
    // Hit: descend (the first child is next) or, for a leaf, go on; miss: skip the subtree.
    k = hit ? k + 1 : node.skip(k);
  }
}

}  // namespace raycode
