#pragma once
// "stack-naive" and "stack-random" (seed notes §1.3): the naive traversal that tests the node
// itself and pushes the children in an order that ignores the ray, fixed (child 0 first, for
// every ray) or random per push. The notes expect the first to be direction-dependent like a
// fixed skip layout and the second to give only average-case performance.
#include <cstdint>

#include "raycode/traverse/stack_own_box.hpp"

namespace raycode {

// Child order tags. FixedOrder: child 0 (the lower side of the split) first, always.
struct FixedOrder {
  RAYCODE_HD constexpr uint32_t first_child_bit(const Bvh32Node&, const BoxRay&) const { return 0u; }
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
  RAYCODE_HD uint32_t first_child_bit(const Bvh32Node&, const BoxRay&) {
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    return uint32_t(state >> 63);
  }
};

template <class HitKind, class Order, class CountKind, class LeafFn>
RAYCODE_HD void traverse_stack_naive(const Bvh32View bvh, const BoxRay& ray, float tmin,
                                     float& tmax, LeafFn&& leaf, Counters<CountKind>& ctr,
                                     Order order) {
  traverse_stack_own_box<HitKind>(bvh, ray, tmin, tmax, leaf, ctr, order);
}

}  // namespace raycode
