#pragma once
// "stack-axis": the order of pbrt (Pharr, Jakob, Humphreys, PBRT 3rd ed., §4.4): a node's own
// box is tested when it is reached; of an inner node's children, child 0 (the lower side of the
// split) is visited first unless the direction along the split axis is negative (its bit in the
// ray code, so −0 counts as negative), and the other child is pushed. The same node sequence as
// raycode-axis and hapala on the same tree (tests/test_stackless.cpp checks it).
#include <cstdint>

#include "raycode/geom/slab.hpp"
#include "raycode/layout/limits.hpp"
#include "raycode/layout/bvh32.hpp"
#include "raycode/traverse/recording.hpp"
#include "raycode/traverse/tags.hpp"

namespace raycode {

// node_visits = box_tests: nodes made current (root, near children, popped far children).
// The stack holds far children only, so kMaxDepth entries suffice (builders bound the depth).
template <class HitKind, class CountKind, class LeafFn>
RAYCODE_HD void traverse_stack_axis(const Bvh32View bvh, const BoxRay& ray, float tmin,
                                    float& tmax, LeafFn&& leaf, Counters<CountKind>& ctr) {
  if (bvh.node_count == 0) return;
  uint32_t stack[kMaxDepth];
  uint32_t sp = 0;
  uint32_t cur = 0;
  for (;;) {
    const Bvh32Node& n = bvh.nodes[cur];
    ctr.node_visit();
    ctr.box_test();
    record_box_test(ctr, cur);
    if (intersect_box(n.box, ray, tmin, tmax).hit) {
      if (!n.is_leaf()) {
        // Swap bit: the ray code's bit for the split axis (1 = negative direction).
        const uint32_t s = (ray.code >> n.axis()) & 1u;
        stack[sp++] = n.index + (s ^ 1u);
        cur = n.index + s;
        continue;
      }
      if (leaf(n.index, n.count(), tmax) && is_any_hit<HitKind>) return;
    }
    if (sp == 0) return;
    cur = stack[--sp];
  }
}

}  // namespace raycode
