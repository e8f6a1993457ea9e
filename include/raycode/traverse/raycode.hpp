#pragma once
// "raycode-axis" and "raycode-geo": stackless traversal without skip pointers
// (docs/raycode-method.md). One ray code c per ray; at node k the first child for octant c is
// child(k) + ((mask(k) >> c) & 1). The next node after k is
//   N(k,d) = L(k,d)  when k is inner and its box is hit,
//   N(k,d) = S(k,d)  after a leaf, a missed box, or a box beyond the closest hit so far;
//   S(k,d) = S(P(k),d) when k = R(P(k),d), else R(P(k),d); done when S climbs past the root.
// The two methods are this one traversal on two layouts (axis and geo masks).
#include <cstdint>

#include "raycode/core/dcheck.hpp"
#include "raycode/geom/slab.hpp"
#include "raycode/layout/raycode_node.hpp"
#include "raycode/traverse/recording.hpp"
#include "raycode/traverse/tags.hpp"

namespace raycode {

// Per-ray state besides the current node: none. The next node follows from the current one, its
// parent link and the ray's code (part of the ray, not of the traversal).
inline constexpr uint32_t kRaycodeStateBytes = 0;

// node_visits: nodes made current plus every parent record fetched in S (the parent's mask and
// child index decide between climbing and the sibling; the parent index itself comes from the
// link fields of the current pair, one cache line, not counted again); parent_steps: climbs;
// box_tests: one per node made current. On a valid tree each node is made current at most once and
// each parent fetch either climbs (at most once per inner node) or moves to a second child (once
// per pair), so node_visits <= 2 × node_count − 1; the step guard (2 × node_count + 2) ends the
// walk on a corrupted tree (e.g. a parent cycle) instead of looping.
template <class HitKind, class CountKind, class LeafFn>
RAYCODE_HD void traverse_raycode(const RayCodeView rc, const BoxRay& ray, float tmin, float& tmax,
                                 LeafFn&& leaf, Counters<CountKind>& ctr) {
  if (rc.node_count == 0) return;
  const uint32_t code = ray.code;
  uint32_t steps = 2 * rc.node_count + 2;
  uint32_t cur = 0;
  for (;;) {
    // Arrive at cur: fetch, test its own box against [tmin, tmax] (tmax = closest hit so far).
    RAYCODE_DCHECK(cur < rc.node_count);
    const RayCodeNode* node = &rc.nodes[cur];
    ctr.node_visit();
    record_fetch(ctr, cur);
    ctr.box_test(node->box, ray, tmin, tmax);
    record_box_test(ctr, cur);
    if (--steps == 0) return;
    if (intersect_box(node->box, ray, tmin, tmax).hit) {
      if (!node->is_leaf()) {
        cur = node->first_child(code);  // L(k,d)
        continue;
      }
      if (leaf(node->first(), node->count(), tmax) && is_any_hit<HitKind>) return;
    }
    // S(cur,d): one parent fetch per step; that record also holds the next parent index.
    for (;;) {
      if (cur == 0) return;  // climbed past the root
      RAYCODE_DCHECK((cur | 1u) < rc.node_count);
      const uint32_t p = raycode_parent(rc.nodes, cur);
      RAYCODE_DCHECK(p < rc.node_count);
      node = &rc.nodes[p];
      ctr.node_visit();
      record_fetch(ctr, p);
      if (--steps == 0) return;
      const uint32_t first = node->first_child(code);
      if (cur == first) {               // cur = L(P,d): go to R(P,d), its sibling
        cur = 2 * node->first() + 1 - cur;
        break;
      }
      cur = p;                          // cur = R(P,d): P's subtree is done too
      ctr.parent_step();
    }
  }
}

}  // namespace raycode
