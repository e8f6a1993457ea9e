#pragma once
// "stack-naive" and "stack-random": the naive traversal that tests the node
// itself and pushes the children in an order that ignores the ray, fixed (child 0 first, for
// every ray) or random per push. The first is direction-dependent like a fixed skip layout,
// the second gives only average-case performance (docs/raycode-method.md).
#include <cstdint>

#include "raycode/core/rng.hpp"
#include "raycode/traverse/stack_own_box.hpp"

namespace raycode {

// Child order tags. FixedOrder: child 0 (the lower side of the split) first, always.
struct FixedOrder {
  RAYCODE_HD constexpr uint32_t first_child_bit(const Bvh32Node&, const BoxRay&) const { return 0u; }
};

// RandomOrder: one pseudo-random bit per push (the top bit of a per-ray xorshift64), seeded
// with element ray_index of the splitmix64 stream of `seed`, so that every ray has its own
// reproducible order whatever the thread that traces it.
struct RandomOrder {
  XorShift64 rng;
  RAYCODE_HD RandomOrder(uint64_t seed, uint64_t ray_index) : rng(splitmix64_at(seed, ray_index)) {}
  RAYCODE_HD uint32_t first_child_bit(const Bvh32Node&, const BoxRay&) {
    return uint32_t(rng.next() >> 63);
  }
};

// stack-random keeps its generator per ray beside the stack; stack-naive's order has no state.
inline constexpr uint32_t kStackRandomStateBytes =
    uint32_t(kStackOwnBoxStateBytes + sizeof(RandomOrder));

}  // namespace raycode
