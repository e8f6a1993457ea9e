#pragma once
#include "raycode/core/box.hpp"

namespace raycode {

// A triangle as three vertices, 36 bytes (v0 at 0, v1 at 12, v2 at 24).
struct Triangle {
  Vec3f v0, v1, v2;

  RAYCODE_HD constexpr Box3f bounds() const {
    Box3f b;
    b.extend(v0);
    b.extend(v1);
    b.extend(v2);
    return b;
  }
  RAYCODE_HD constexpr Vec3f centroid() const { return (v0 + v1 + v2) * (1.f / 3.f); }
  RAYCODE_HD inline float area() const { return 0.5f * length(cross(v1 - v0, v2 - v0)); }
  RAYCODE_HD inline bool is_finite() const {
    return raycode::is_finite(v0) && raycode::is_finite(v1) && raycode::is_finite(v2);
  }
};
static_assert(sizeof(Triangle) == 36);

}  // namespace raycode
