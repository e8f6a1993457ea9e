#pragma once
// "stack-axis": the order of pbrt (Pharr, Jakob, Humphreys, PBRT 3rd ed., §4.4): a node's own
// box is tested when it is reached; of an inner node's children, child 0 (the lower side of the
// split) is visited first unless the direction along the split axis is negative (its bit in the
// ray code, so −0 counts as negative), and the other child is pushed. The same node sequence as
// raycode-axis and hapala on the same tree (tests/test_stackless.cpp checks it).
#include <cstdint>

#include "raycode/traverse/stack_own_box.hpp"

namespace raycode {

// Swap bit: the ray code's bit for the node's split axis (1 = negative direction).
struct AxisOrder {
  RAYCODE_HD constexpr uint32_t first_child_bit(const Bvh32Node& n, const BoxRay& r) const {
    return (r.code >> n.axis()) & 1u;
  }
};

}  // namespace raycode
