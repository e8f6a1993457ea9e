#pragma once
// "stack-dist": the usual baseline. Child boxes are tested at the parent; the nearer child
// (by box entry distance) is visited first, the farther pushed with its entry distance so
// that it is skipped on pop once a closer hit is known (as in Aila & Laine, HPG 2009).
#include <cstdint>

#include "raycode/core/dcheck.hpp"
#include "raycode/geom/slab.hpp"
#include "raycode/layout/bvh32.hpp"
#include "raycode/layout/limits.hpp"
#include "raycode/traverse/recording.hpp"
#include "raycode/traverse/tags.hpp"

namespace raycode {

// A pushed child and its entry distance (the farther child is resumed nearer-first).
struct StackDistEntry {
  uint32_t node;
  float tnear;
};
// Per-ray state besides the current node: the stack of kMaxDepth entries and its pointer.
inline constexpr uint32_t kStackDistStateBytes =
    uint32_t(kMaxDepth * sizeof(StackDistEntry) + sizeof(uint32_t));

// node_visits: nodes made current (root, descended and popped children).
// box_tests: the root's test plus two per inner node visited. The record_* hooks are no-ops
// unless the counters are Recording (the tests compare dist-trail's visit order with this one).
template <class HitKind, class CountKind, class LeafFn>
RAYCODE_HD void traverse_stack_dist(const Bvh32View bvh, const BoxRay& ray, float tmin,
                                    float& tmax, LeafFn&& leaf, Counters<CountKind>& ctr) {
  if (bvh.node_count == 0) return;
  ctr.box_test(bvh.nodes[0].box, ray, tmin, tmax);
  record_box_test(ctr, 0);
  if (!intersect_box(bvh.nodes[0].box, ray, tmin, tmax).hit) return;
  using Entry = StackDistEntry;
  Entry stack[kMaxDepth];
  uint32_t sp = 0;
  uint32_t cur = 0;
  for (;;) {
    ctr.node_visit();
    record_visit(ctr, cur);
    record_fetch(ctr, cur);
    RAYCODE_DCHECK(cur < bvh.node_count);
    const Bvh32Node& n = bvh.nodes[cur];
    if (n.is_leaf()) {
      // Leaf: hand its references to the callback; any-hit ends at the first hit.
      if (leaf(n.index, n.count(), tmax) && is_any_hit<HitKind>) return;
    } else {
      // Inner: test both children, descend into the nearer, push the farther.
      const uint32_t c = n.index;
      RAYCODE_DCHECK(uint64_t(c) + 1 < bvh.node_count);
      ctr.box_test(bvh.nodes[c].box, ray, tmin, tmax);
      ctr.box_test(bvh.nodes[c + 1].box, ray, tmin, tmax);
      record_box_test(ctr, c);
      record_box_test(ctr, c + 1);
      record_fetch_more(ctr, c);
      record_fetch_more(ctr, c + 1);
      const SlabHit h0 = intersect_box(bvh.nodes[c].box, ray, tmin, tmax);
      const SlabHit h1 = intersect_box(bvh.nodes[c + 1].box, ray, tmin, tmax);
      if (h0.hit && h1.hit) {
        const bool second_nearer = h1.tnear < h0.tnear;
        RAYCODE_DCHECK(sp < kMaxDepth);
        stack[sp++] = {second_nearer ? c : c + 1, second_nearer ? h0.tnear : h1.tnear};
        record_push(ctr);
        cur = second_nearer ? c + 1 : c;
        continue;
      }
      if (h0.hit || h1.hit) {
        cur = h0.hit ? c : c + 1;
        continue;
      }
    }
    // Pop, skipping entries that start beyond the closest hit found since they were pushed.
    for (;;) {
      if (sp == 0) return;
      const Entry e = stack[--sp];
      record_pop(ctr);
      if (entry_within(e.tnear, tmax)) {
        cur = e.node;
        break;
      }
    }
  }
}

}  // namespace raycode
