#pragma once
// "hapala": Hapala, Davidovič, Wald, Havran, Slusallek, "Efficient Stack-less BVH Traversal for
// Ray Tracing", SCCG 2011. Parent pointers and a three-state automaton:
//   fromParent:  just descended to the near child; on miss / leaf go to its sibling (the far
//                child) without touching the parent;
//   fromSibling: at the far child; on miss / leaf climb to the parent;
//   fromChild:   a subtree is done; if it was the near child go to the far one, else climb.
// Near = child(k) + ((mask(k) >> c) & 1) with the axis masks (the ray-code layout of
// raycode-axis), so it visits the same nodes in the same order as raycode-axis and stack-axis;
// it saves the parent fetch after a near child that raycode-axis makes. Each node's own box is
// tested when it becomes current, as in the other stackless methods here.
#include <cstdint>

#include "raycode/core/dcheck.hpp"
#include "raycode/geom/slab.hpp"
#include "raycode/layout/raycode_node.hpp"
#include "raycode/traverse/recording.hpp"
#include "raycode/traverse/tags.hpp"

namespace raycode {

// The automaton's state: how the current node was reached.
enum class HapalaState : uint32_t { FromParent, FromSibling, FromChild };
// Per-ray state besides the current node: the automaton's state and the first index of the
// current sibling pair.
inline constexpr uint32_t kHapalaStateBytes = uint32_t(sizeof(HapalaState) + sizeof(uint32_t));

// Counters as in traverse_raycode: node_visits = nodes made current + parent records fetched,
// parent_steps = climbs; the same guard (2 × node_count + 2 fetches after the root's).
template <class HitKind, class CountKind, class LeafFn>
RAYCODE_HD void traverse_hapala(const RayCodeView rc, const BoxRay& ray, float tmin, float& tmax,
                                LeafFn&& leaf, Counters<CountKind>& ctr) {
  if (rc.node_count == 0) return;
  const uint32_t code = ray.code;
  uint32_t steps = 2 * rc.node_count + 2;
  // The root has no sibling: test it, then start the automaton at its near child.
  const RayCodeNode* node = &rc.nodes[0];
  ctr.node_visit();
  record_fetch(ctr, 0);
  ctr.box_test(node->box, ray, tmin, tmax);
  record_box_test(ctr, 0);
  if (!intersect_box(node->box, ray, tmin, tmax).hit) return;
  if (node->is_leaf()) {
    leaf(node->first(), node->count(), tmax);
    return;
  }
  using State = HapalaState;
  State state = State::FromParent;
  uint32_t pair = node->first();  // first index of cur's sibling pair (kept from the descent)
  uint32_t cur = node->first_child(code);
  for (;;) {
    if (--steps == 0) return;
    if (state == State::FromChild) {
      // node is cur's record and cur's subtree is done.
      if (cur == 0) return;
      RAYCODE_DCHECK((cur | 1u) < rc.node_count);
      const uint32_t p = raycode_parent(rc.nodes, cur);
      RAYCODE_DCHECK(p < rc.node_count);
      node = &rc.nodes[p];
      ctr.node_visit();
      record_fetch(ctr, p);
      if (cur == node->first_child(code)) {  // near child done: on to the far child
        cur = 2 * node->first() + 1 - cur;
        state = State::FromSibling;
      } else {                                // far child done: climb
        cur = p;
        ctr.parent_step();
      }
      continue;
    }
    RAYCODE_DCHECK(cur < rc.node_count);
    node = &rc.nodes[cur];
    ctr.node_visit();
    record_fetch(ctr, cur);
    ctr.box_test(node->box, ray, tmin, tmax);
    record_box_test(ctr, cur);
    const bool hit = intersect_box(node->box, ray, tmin, tmax).hit;
    if (hit && !node->is_leaf()) {
      pair = node->first();
      cur = node->first_child(code);
      state = State::FromParent;
      continue;
    }
    if (hit && leaf(node->first(), node->count(), tmax) && is_any_hit<HitKind>) return;
    if (state == State::FromParent) {
      cur = 2 * pair + 1 - cur;  // the sibling, from the pair we descended into
      state = State::FromSibling;
    } else {
      // fromSibling done: climb to the parent (fetched, for its own parent index).
      if (--steps == 0) return;
      RAYCODE_DCHECK((cur | 1u) < rc.node_count);
      cur = raycode_parent(rc.nodes, cur);
      RAYCODE_DCHECK(cur < rc.node_count);
      node = &rc.nodes[cur];
      ctr.node_visit();
      record_fetch(ctr, cur);
      ctr.parent_step();
      state = State::FromChild;
    }
  }
}

}  // namespace raycode
