#pragma once
// "closest-stack": the closest point on the mesh to a query point as a BVH traversal ordered by
// distance (the nearest-neighbour search of Friedman, Bentley & Finkel, ACM TOMS 1977, over
// bounding boxes). The search radius is the best squared distance so far; it shrinks as the leaf
// callback finds nearer points, as tmax does for rays. At an inner node both child boxes get a
// point–box distance; the nearer kept child is visited first, the farther pushed with its
// distance and skipped on pop once the radius has shrunk below it (stack-dist's order with
// distance to the point in place of entry distance along the ray).
#include <cstdint>

#include "raycode/core/dcheck.hpp"
#include "raycode/geom/closest_point.hpp"
#include "raycode/layout/bvh32.hpp"
#include "raycode/layout/limits.hpp"
#include "raycode/traverse/tags.hpp"

namespace raycode {

// A pushed child and its squared distance to the query point.
struct ClosestStackEntry {
  uint32_t node;
  float d2;
};
// Per-query state besides the current node: the stack of kMaxDepth entries and its pointer.
inline constexpr uint32_t kClosestStackStateBytes =
    uint32_t(kMaxDepth * sizeof(ClosestStackEntry) + sizeof(uint32_t));

// A box is kept while its distance is within the radius: equal distances are kept so that the
// leaf callback's tie rule (the smaller prim) decides, whatever the order.
RAYCODE_HD RAYCODE_FORCEINLINE bool within_radius(float d2, float best_d2) {
  return d2 <= best_d2;
}

// node_visits: nodes made current; box_tests: the root's and two per inner node visited
// (box_beyond: those beyond the radius). leaf(first, count, best_d2) shrinks best_d2.
template <class CountKind, class LeafFn>
RAYCODE_HD void traverse_closest_stack(const Bvh32View bvh, Vec3f p, float& best_d2, LeafFn&& leaf,
                                       Counters<CountKind>& ctr) {
  if (bvh.node_count == 0) return;
  const bool root_kept = within_radius(box_distance_sq(bvh.nodes[0].box, p), best_d2);
  ctr.point_box_test(!root_kept);
  if (!root_kept) return;
  ClosestStackEntry stack[kMaxDepth];
  uint32_t sp = 0;
  uint32_t cur = 0;
  for (;;) {
    ctr.node_visit();
    RAYCODE_DCHECK(cur < bvh.node_count);
    const Bvh32Node& n = bvh.nodes[cur];
    if (n.is_leaf()) {
      leaf(n.index, n.count(), best_d2);
    } else {
      const uint32_t c = n.index;
      RAYCODE_DCHECK(uint64_t(c) + 1 < bvh.node_count);
      const float d0 = box_distance_sq(bvh.nodes[c].box, p);
      const float d1 = box_distance_sq(bvh.nodes[c + 1].box, p);
      const bool k0 = within_radius(d0, best_d2), k1 = within_radius(d1, best_d2);
      ctr.point_box_test(!k0);
      ctr.point_box_test(!k1);
      if (k0 && k1) {
        const bool second_nearer = d1 < d0;  // ties: child 0 first
        RAYCODE_DCHECK(sp < kMaxDepth);
        stack[sp++] = {second_nearer ? c : c + 1, second_nearer ? d0 : d1};
        cur = second_nearer ? c + 1 : c;
        continue;
      }
      if (k0 || k1) {
        cur = k0 ? c : c + 1;
        continue;
      }
    }
    // Pop, skipping children beyond the radius found since they were pushed.
    for (;;) {
      if (sp == 0) return;
      const ClosestStackEntry e = stack[--sp];
      if (within_radius(e.d2, best_d2)) {
        cur = e.node;
        break;
      }
    }
  }
}

}  // namespace raycode
