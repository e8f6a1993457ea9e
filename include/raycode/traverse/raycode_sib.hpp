#pragma once
// "raycode-sib": the next-node rule of raycode-geo (docs/raycode-method.md) on the
// sibling-resident node (layout/raycode_sib_node.hpp), where every node holds its parent's mask
// and so knows from its own record whether it is its parent's first child for the ray's octant.
//   N(k) = L(k)       when k is inner and its box is hit;
//   S(k) = k ^ 1      when k is the first child of its parent (read from k's own record: the
//                     sibling is the other member of k's pair, no parent fetch);
//   S(k) = S(P(k))    when k is the second child: climb. Whether P = P(k) is itself a first
//                     child is in the record of P's sibling P ^ 1 (siblings share the parent's
//                     mask and parent index), and that sibling is exactly the node to go to
//                     when P is first. So each climb level fetches one record, P ^ 1: it is
//                     either the next current node (no further fetch) or gives the next parent.
// The root's link reads as "second child, parent kRayCodeNoParent", so leaving it ends the walk,
// and a climb ends at the root (index 0) without fetching its padding sibling.
// Same masks and same rule as raycode-geo: the same boxes in the same order, on the same
// node numbering (tests/test_raycode_sib.cpp).
#include <cstdint>

#include "raycode/core/dcheck.hpp"
#include "raycode/geom/slab.hpp"
#include "raycode/layout/raycode_sib_node.hpp"
#include "raycode/traverse/recording.hpp"
#include "raycode/traverse/tags.hpp"

namespace raycode {

// Per-ray state besides the current node: none, as raycode-geo (the parent links and the
// parent's mask are in the nodes).
inline constexpr uint32_t kRaycodeSibStateBytes = 0;

// node_visits: every record fetched: the nodes made current, plus the P ^ 1 records of climbs
// that go on past P (P a second child too); box_tests: one per node made current;
// parent_steps: climbs, counted as raycode-geo counts them (one per second child left,
// the root excepted). On a valid tree each node is made current at most once and each extra
// fetch belongs to one inner node's climb, so node_visits <= 2 × node_count − 1; the step
// guard (2 × node_count + 2 fetches) ends the walk on a corrupted tree (e.g. a parent cycle),
// and a parent index at or past node_count ends it too. The layout must have an even node count
// when it has more than one node (the conversion makes it so: root, padding, pairs), so that
// P ^ 1 of a parent index in range is in range.
template <class HitKind, class CountKind, class LeafFn>
RAYCODE_HD void traverse_raycode_sib(const RayCodeSibView rc, const BoxRay& ray, float tmin,
                                     float& tmax, LeafFn&& leaf, Counters<CountKind>& ctr) {
  if (rc.node_count == 0) return;
  const uint32_t code = ray.code;
  uint32_t steps = 2 * rc.node_count + 2;
  uint32_t cur = 0;
  const RayCodeSibNode* node = &rc.nodes[0];
  ctr.node_visit();
  record_fetch(ctr, 0);
  for (;;) {
    // Arrive at cur (its record `node` already fetched): test its own box against
    // [tmin, tmax] (tmax = closest hit so far).
    ctr.box_test(node->box, ray, tmin, tmax);
    record_box_test(ctr, cur);
    if (--steps == 0) return;
    if (intersect_box(node->box, ray, tmin, tmax).hit) {
      if (!node->is_leaf()) {
        cur = node->first_child(code);  // L(k)
        RAYCODE_DCHECK(cur < rc.node_count);
        node = &rc.nodes[cur];
        ctr.node_visit();
        record_fetch(ctr, cur);
        continue;
      }
      if (leaf(node->first_ref(), node->count(), tmax) && is_any_hit<HitKind>) return;
    }
    if (node->is_first(cur, code)) {  // S(k) = k ^ 1: the sibling, same cache line
      cur ^= 1u;
      RAYCODE_DCHECK(cur < rc.node_count);
      node = &rc.nodes[cur];
      ctr.node_visit();
      record_fetch(ctr, cur);
      continue;
    }
    // cur is a second child: climb. p is the node whose subtree is done.
    uint32_t p = node->parent();
    for (;;) {
      if (p >= rc.node_count) return;  // left the root (or a corrupt parent index)
      ctr.parent_step();
      if (p == 0) return;              // the root's subtree is done
      RAYCODE_DCHECK((p ^ 1u) < rc.node_count);
      node = &rc.nodes[p ^ 1u];
      ctr.node_visit();
      record_fetch(ctr, p ^ 1u);
      if (--steps == 0) return;
      if (node->is_first(p, code)) {   // p was first: its sibling is next, already fetched
        cur = p ^ 1u;
        break;
      }
      p = node->parent();              // p was second: its parent's subtree is done too
    }
  }
}

}  // namespace raycode
