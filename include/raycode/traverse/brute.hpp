#pragma once
// "brute": hands every triangle to the leaf callback; the reference for tests.
#include <cstdint>

#include "raycode/traverse/tags.hpp"

namespace raycode {

// LeafFn: bool(uint32_t first, uint32_t count, float& tmax) — intersects references
// [first, first + count), shrinks tmax on a closer hit, returns whether it found a hit.
// No node is visited, so the counters are left to the leaf (its triangle tests).
template <class HitKind, class CountKind, class LeafFn>
RAYCODE_HD void traverse_brute(uint32_t triangle_count, float& tmax, LeafFn&& leaf,
                               Counters<CountKind>&) {
  if (triangle_count > 0) leaf(0u, triangle_count, tmax);
}

}  // namespace raycode
