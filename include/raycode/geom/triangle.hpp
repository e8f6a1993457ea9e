#pragma once
#include "raycode/core/box.hpp"

namespace raycode {

// The largest coordinate magnitude raycode traces (triangle vertices and ray origins). The
// watertight test's float edge functions (geom/watertight.hpp) are products of sheared
// coordinate differences, at most 32·M² for coordinates within ±M, which must stay below
// float's 2^128: M = 2^61 (about 2.3e18).
inline constexpr float kMaxCoordinate = 0x1p61f;
RAYCODE_HD inline bool within_coordinate_limit(Vec3f p) {
  return fabsf(p.x) <= kMaxCoordinate && fabsf(p.y) <= kMaxCoordinate &&
         fabsf(p.z) <= kMaxCoordinate;  // false for NaN
}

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
  // Finite and within ±kMaxCoordinate: what the builders and the scene check require.
  RAYCODE_HD inline bool is_traceable() const {
    return within_coordinate_limit(v0) && within_coordinate_limit(v1) &&
           within_coordinate_limit(v2);
  }
};
static_assert(sizeof(Triangle) == 36);

// What makes a triangle untraceable, as the end of a sentence ("triangle 7 has ..."), or
// nullptr: the one rule of the scene check and the builders.
RAYCODE_HD inline const char* triangle_problem(const Triangle& t) {
  if (!t.is_finite()) return "has a NaN or infinite vertex";
  if (!t.is_traceable())
    return "has a coordinate beyond ±2^61 (2.3e18), the largest raycode traces";
  return nullptr;
}

}  // namespace raycode
