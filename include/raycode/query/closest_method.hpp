#pragma once
// The closest-point methods: one table, RAYCODE_CLOSEST_METHODS, from which their enum, ids,
// layouts and state bytes are made. They are no rows of RAYCODE_METHODS: a ray method traces
// rays (every tracer dispatches over that table), a closest-point method answers point queries
// with a leaf callback of its own. Plain C++, no std.
#include <cstdint>

#include "raycode/layout/layout_id.hpp"
#include "raycode/traverse/closest_stack.hpp"
#include "raycode/traverse/closest_trail.hpp"

namespace raycode {

// X(Enum, "id", Layout, StateBytes): StateBytes as in RAYCODE_METHODS (per-query state besides
// the current node, the constant the traversal header derives).
#define RAYCODE_CLOSEST_METHODS(X)                                 \
  /* nearer child first, farther pushed with its distance */       \
  X(Stack, "closest-stack", Bvh32, kClosestStackStateBytes)        \
  /* closest-stack's order, pending/stale bits and parent links */ \
  X(Trail, "closest-trail", RaycodeGeo, kClosestTrailStateBytes)

enum class ClosestMethod : uint32_t {
#define RAYCODE_CLOSEST_ENUM(name, ...) name,
  RAYCODE_CLOSEST_METHODS(RAYCODE_CLOSEST_ENUM)
#undef RAYCODE_CLOSEST_ENUM
};

#define RAYCODE_CLOSEST_COUNT(...) +1
inline constexpr uint32_t kClosestMethodCount = 0 RAYCODE_CLOSEST_METHODS(RAYCODE_CLOSEST_COUNT);
#undef RAYCODE_CLOSEST_COUNT

RAYCODE_HD constexpr Layout closest_layout(ClosestMethod m) {
  switch (m) {
#define RAYCODE_CLOSEST_LAYOUT(name, id, layout, bytes) \
  case ClosestMethod::name:                             \
    return Layout::layout;
    RAYCODE_CLOSEST_METHODS(RAYCODE_CLOSEST_LAYOUT)
#undef RAYCODE_CLOSEST_LAYOUT
  }
  return Layout::None;
}

RAYCODE_HD constexpr uint32_t closest_state_bytes(ClosestMethod m) {
  switch (m) {
#define RAYCODE_CLOSEST_BYTES(name, id, layout, bytes) \
  case ClosestMethod::name:                            \
    return uint32_t(bytes);
    RAYCODE_CLOSEST_METHODS(RAYCODE_CLOSEST_BYTES)
#undef RAYCODE_CLOSEST_BYTES
  }
  return 0;
}

RAYCODE_HD constexpr const char* closest_method_id(ClosestMethod m) {
  switch (m) {
#define RAYCODE_CLOSEST_ID(name, id, ...) \
  case ClosestMethod::name:               \
    return id;
    RAYCODE_CLOSEST_METHODS(RAYCODE_CLOSEST_ID)
#undef RAYCODE_CLOSEST_ID
  }
  return "?";
}

}  // namespace raycode
