#pragma once
// "closest-trail": closest-stack's order without a stack, as dist-trail (traverse/dist_trail.hpp)
// does stack-dist's for rays. Two 64-bit registers indexed by depth replace the stack:
//   pending bit d: the sibling of the current path node at depth d is still to visit;
//   stale   bit d: the radius has shrunk since that sibling's distance was computed.
// At most one sibling is pending per depth and the deepest pending one is the top of
// closest-stack's stack. When a subtree is done the walk climbs by parent links to the deepest
// pending depth j and goes to the sibling there (k ^ 1: siblings are adjacent pairs). A sibling
// whose stale bit is clear was within the radius when tested and the radius has not changed: it
// is entered without a test. A stale one gets its point–box distance again and is entered or
// culled exactly as closest-stack's pop decides on the stored distance (the distance is
// recomputed bit for bit), so the visit order, and the answer, are closest-stack's. O(1) state
// per query: the two registers and the depth. Layout: the ray-code node (boxes, adjacent
// children, parent links); masks unused.
#include <cstdint>

#include "raycode/core/bits.hpp"
#include "raycode/core/dcheck.hpp"
#include "raycode/geom/closest_point.hpp"
#include "raycode/layout/limits.hpp"
#include "raycode/layout/raycode_node.hpp"
#include "raycode/traverse/closest_stack.hpp"
#include "raycode/traverse/tags.hpp"

namespace raycode {

static_assert(kMaxDepth <= 64, "the pending and stale registers hold one bit per level");

// Per-query state besides the current node: pending, stale and the depth.
inline constexpr uint32_t kClosestTrailStateBytes =
    uint32_t(2 * sizeof(uint64_t) + sizeof(uint32_t));

// node_visits: node records fetched (nodes made current, re-tested siblings culled, and the
// records read for parent links on a climb); box_tests: the root's, two per inner node made
// current, and the re-tests; parent_steps: levels climbed. The step guard (2 × node_count + 2
// fetches), the depth bound and the range check of parent links end the walk on a corrupted
// tree, as in dist-trail.
template <class CountKind, class LeafFn>
RAYCODE_HD void traverse_closest_trail(const RayCodeView rc, Vec3f p, float& best_d2, LeafFn&& leaf,
                                       Counters<CountKind>& ctr) {
  const uint32_t n = rc.node_count;
  if (n == 0) return;
  const bool root_kept = within_radius(box_distance_sq(rc.nodes[0].box, p), best_d2);
  ctr.point_box_test(!root_kept);
  if (!root_kept) return;
  uint32_t steps = 2 * n + 2;
  uint64_t pending = 0, stale = 0;
  uint32_t depth = 0;
  uint32_t cur = 0;
  for (;;) {
    RAYCODE_DCHECK(cur < n);
    const RayCodeNode* node = &rc.nodes[cur];
    ctr.node_visit();
    if (--steps == 0) return;
    if (!node->is_leaf()) {
      const uint32_t c = node->first();
      RAYCODE_DCHECK(uint64_t(c) + 1 < n);
      const float d0 = box_distance_sq(rc.nodes[c].box, p);
      const float d1 = box_distance_sq(rc.nodes[c + 1].box, p);
      const bool k0 = within_radius(d0, best_d2), k1 = within_radius(d1, best_d2);
      ctr.point_box_test(!k0);
      ctr.point_box_test(!k1);
      if (k0 || k1) {
        if (depth + 1 >= kMaxDepth) return;  // deeper than any valid tree: corrupted
        ++depth;
        if (k0 && k1) {
          cur = d1 < d0 ? c + 1 : c;  // ties: child 0 first, as closest-stack
          pending |= uint64_t(1) << depth;
        } else {
          cur = k0 ? c : c + 1;
        }
        continue;
      }
    } else {
      const float before = best_d2;
      leaf(node->first(), node->count(), best_d2);
      if (best_d2 < before) stale |= pending;
    }
    // The subtree of cur is done: climb to the deepest pending sibling.
    for (;;) {
      if (pending == 0) return;
      const uint32_t j = highest_bit(pending);
      const uint64_t bit = uint64_t(1) << j;
      pending &= ~bit;
      const bool was_stale = (stale & bit) != 0;
      stale &= ~bit;
      for (uint32_t up = depth - j; up > 0;) {
        RAYCODE_DCHECK((cur | 1u) < n);
        cur = raycode_parent(rc.nodes, cur);
        ctr.parent_step();
        if ((cur | 1u) >= n) return;  // a parent link out of range: corrupted
        if (--up == 0) break;
        ctr.node_visit();  // the record read for its parent link
        if (--steps == 0) return;
      }
      depth = j;
      cur ^= 1u;
      if (!was_stale) break;
      RAYCODE_DCHECK(cur < n);
      const bool kept = within_radius(box_distance_sq(rc.nodes[cur].box, p), best_d2);
      ctr.point_box_test(!kept);
      if (kept) break;
      ctr.node_visit();  // culled: its record read (its parent link starts the next climb)
      if (--steps == 0) return;
    }
  }
}

}  // namespace raycode
