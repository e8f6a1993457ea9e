#pragma once
// "raycode-trail": ray-code order with one 64-bit trail register and parent pointers
// (docs/raycode-method.md). The visit order is raycode-geo's (the same masks, the same box
// sequence); what changes is how the walk finds the next node after a subtree is done. Bit d
// of the trail is set while the current path goes through the first child at depth d (root
// depth 0), i.e. while that child's sibling is still to visit. When a subtree ends, the deepest
// set bit j (one bit scan) says where the walk resumes: at the sibling of the path node at depth
// j. Getting there takes depth − j parent links and no decision per level: the parent index of
// the current node is in its own record, so only the records of the depth − j − 1 nodes in
// between are fetched, and leaving a first child (j = depth) fetches nothing. O(1) state per
// ray, in the sense of the stackless literature (Laine, "Restart trail for stackless BVH
// traversal", HPG 2010; Áfra and Szirmay-Kalos, "Stackless multi-BVH traversal for CPU, MIC and
// GPU ray tracing", CGF 2014), with parent pointers instead of a restart from the root.
#include <cstdint>

#include "raycode/core/bits.hpp"
#include "raycode/core/dcheck.hpp"
#include "raycode/geom/slab.hpp"
#include "raycode/layout/limits.hpp"
#include "raycode/layout/raycode_node.hpp"
#include "raycode/traverse/recording.hpp"
#include "raycode/traverse/tags.hpp"

namespace raycode {

// The trail has one bit per depth below the root: trees of at most kMaxDepth = 64 levels.
static_assert(kMaxDepth <= 64, "the trail register holds one bit per level");
// Per-ray state besides the current node: the trail register and the current depth.
inline constexpr uint32_t kRaycodeTrailStateBytes = uint32_t(sizeof(uint64_t) + sizeof(uint32_t));

// node_visits: nodes made current plus the ancestor records fetched on a climb; parent_steps:
// levels climbed; box_tests: one per node made current. On a valid tree every node is made
// current at most once and every ancestor record is fetched at most once per climb through
// it, which happens once per inner node, so node_visits <= 2 × node_count. The step guard
// (2 × node_count + 2 fetches) and the depth bound end the walk on a corrupted tree.
template <class HitKind, class CountKind, class LeafFn>
RAYCODE_HD void traverse_raycode_trail(const RayCodeView rc, const BoxRay& ray, float tmin,
                                       float& tmax, LeafFn&& leaf, Counters<CountKind>& ctr) {
  if (rc.node_count == 0) return;
  const uint32_t code = ray.code;
  uint32_t steps = 2 * rc.node_count + 2;
  uint64_t trail = 0;
  uint32_t depth = 0;
  uint32_t cur = 0;
  for (;;) {
    RAYCODE_DCHECK(cur < rc.node_count);
    const RayCodeNode* node = &rc.nodes[cur];
    ctr.node_visit();
    record_fetch(ctr, cur);
    ctr.box_test(node->box, ray, tmin, tmax);
    record_box_test(ctr, cur);
    if (--steps == 0) return;
    if (intersect_box(node->box, ray, tmin, tmax).hit) {
      if (!node->is_leaf()) {
        if (depth + 1 >= kMaxDepth) return;  // deeper than any valid tree: corrupted
        cur = node->first_child(code);
        trail |= uint64_t(1) << ++depth;
        continue;
      }
      if (leaf(node->first(), node->count(), tmax) && is_any_hit<HitKind>) return;
    }
    if (trail == 0) return;  // no sibling pending anywhere: done
    const uint32_t j = highest_bit(trail);
    // Climb to the path node at depth j; the records of the nodes strictly between are fetched
    // (a parent index is read from the pair's two link fields, one cache line).
    while (depth > j) {
      RAYCODE_DCHECK((cur | 1u) < rc.node_count);
      cur = raycode_parent(rc.nodes, cur);  // node is cur's record
      ctr.parent_step();
      if (--depth > j) {
        if ((cur | 1u) >= rc.node_count) return;  // corrupted parent link (or its pair)
        node = &rc.nodes[cur];
        ctr.node_visit();
        record_fetch(ctr, cur);
        if (--steps == 0) return;
      }
    }
    trail &= ~(uint64_t(1) << j);
    cur ^= 1u;  // siblings are adjacent: the pending second child
    // On a valid tree cur is a node here; a corrupted parent link can lead past the root (its
    // parent field is kRayCodeNoParent) or past the last pair.
    if (cur >= rc.node_count) return;
  }
}

}  // namespace raycode
