#pragma once
// The stack traversal that tests a node's own box when it reaches it (pbrt style), shared by
// stack-axis, stack-naive and stack-random, which differ only in the child order policy:
// Order::first_child_bit(node, ray) is 0 to visit child 0 first, 1 for child 1.
#include <cstdint>

#include "raycode/core/dcheck.hpp"
#include "raycode/geom/slab.hpp"
#include "raycode/layout/bvh32.hpp"
#include "raycode/layout/limits.hpp"
#include "raycode/traverse/recording.hpp"
#include "raycode/traverse/tags.hpp"

namespace raycode {

// Per-ray state besides the current node: kMaxDepth second children and the stack pointer.
inline constexpr uint32_t kStackOwnBoxStateBytes =
    uint32_t(kMaxDepth * sizeof(uint32_t) + sizeof(uint32_t));

// node_visits = box_tests: nodes made current (root, first children, popped second children).
// The stack holds second children only, so kMaxDepth entries suffice (builders bound the depth).
template <class HitKind, class Order, class CountKind, class LeafFn>
RAYCODE_HD void traverse_stack_own_box(const Bvh32View bvh, const BoxRay& ray, float tmin,
                                       float& tmax, LeafFn&& leaf, Counters<CountKind>& ctr,
                                       Order order) {
  if (bvh.node_count == 0) return;
  uint32_t stack[kMaxDepth];
  uint32_t sp = 0;
  uint32_t cur = 0;
  for (;;) {
    RAYCODE_DCHECK(cur < bvh.node_count);
    const Bvh32Node& n = bvh.nodes[cur];
    ctr.node_visit();
    record_fetch(ctr, cur);
    ctr.box_test(n.box, ray, tmin, tmax);
    record_box_test(ctr, cur);
    if (intersect_box(n.box, ray, tmin, tmax).hit) {
      if (!n.is_leaf()) {
        // Visit the order's first child now, push the other.
        const uint32_t s = order.first_child_bit(n, ray);
        RAYCODE_DCHECK(sp < kMaxDepth && uint64_t(n.index) + 1 < bvh.node_count);
        stack[sp++] = n.index + (s ^ 1u);
        record_push(ctr);
        cur = n.index + s;
        continue;
      }
      if (leaf(n.index, n.count(), tmax) && is_any_hit<HitKind>) return;
    }
    if (sp == 0) return;
    cur = stack[--sp];
    record_pop(ctr);
  }
}

}  // namespace raycode
