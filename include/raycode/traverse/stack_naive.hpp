#pragma once
// "stack-naive" and "stack-random" (seed notes §1.3): the naive traversal that tests the node
// itself and pushes the children in an order that ignores the ray, fixed (child 0 first, for
// every ray) or random per push. The notes expect the first to be direction-dependent like a
// fixed skip layout and the second to give only average-case performance.
#include <cstdint>

#include "raycode/geom/slab.hpp"
#include "raycode/layout/limits.hpp"
#include "raycode/layout/bvh32.hpp"
#include "raycode/traverse/recording.hpp"
#include "raycode/traverse/tags.hpp"

namespace raycode {

// Child order tags. FixedOrder: child 0 (the lower side of the split) first, always.
struct FixedOrder {
  RAYCODE_HD constexpr uint32_t next_bit() { return 0u; }
};

// RandomOrder: one pseudo-random bit per push from a per-ray xorshift64 (Marsaglia 2003),
// seeded by splitmix64 of (seed, ray index) so that every ray has its own reproducible order
// whatever the thread that traces it.
struct RandomOrder {
  uint64_t state;
  RAYCODE_HD RandomOrder(uint64_t seed, uint64_t ray_index) {
    uint64_t x = seed + 0x9E3779B97F4A7C15ull * (ray_index + 1);
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    x ^= x >> 31;
    state = x ? x : 0x2545F4914F6CDD1Dull;  // xorshift must not start at 0
  }
  RAYCODE_HD uint32_t next_bit() {
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    return uint32_t(state >> 63);
  }
};

// node_visits = box_tests: nodes made current. The stack holds the second child only.
template <class HitKind, class Order, class CountKind, class LeafFn>
RAYCODE_HD void traverse_stack_naive(const Bvh32View bvh, const BoxRay& ray, float tmin,
                                     float& tmax, LeafFn&& leaf, Counters<CountKind>& ctr,
                                     Order order) {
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
        const uint32_t s = order.next_bit();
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
