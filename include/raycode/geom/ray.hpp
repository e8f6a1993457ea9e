#pragma once
#include <cstdint>

#include "raycode/geom/triangle.hpp"

namespace raycode {

// One ray exactly as a row of the rays .npy file (docs/formats.md): ox oy oz tmin dx dy dz tmax.
// The direction need not be unit length; t is measured in units of |dir|.
struct Ray {
  Vec3f org;
  float tmin = 0.f;
  Vec3f dir;
  float tmax = INFINITY;
};
static_assert(sizeof(Ray) == 32);

inline constexpr uint32_t kInvalidPrim = 0xFFFFFFFFu;

// One hit exactly as a row of the hits .npy file: t, prim, u, v. A miss is t = inf,
// prim = 0xFFFFFFFF. u weights v1 and v weights v2 (Embree's convention).
struct Hit {
  float t = INFINITY;
  uint32_t prim = kInvalidPrim;
  float u = 0.f, v = 0.f;
  RAYCODE_HD constexpr bool is_hit() const { return prim != kInvalidPrim; }
};
static_assert(sizeof(Hit) == 16);

// The ray code (docs/raycode-method.md): c = 4·[d.z<0] + 2·[d.y<0] + [d.x<0], where a zero
// component counts by its sign bit (−0 is negative), so signbit and never a comparison.
RAYCODE_HD inline uint32_t ray_code(Vec3f d) {
  return (sign_bit(d.z) ? 4u : 0u) | (sign_bit(d.y) ? 2u : 0u) | (sign_bit(d.x) ? 1u : 0u);
}

// The one rule for a ray that traversal can use: finite origin within ±kMaxCoordinate (the
// limit of the triangle test, geom/triangle.hpp), finite non-zero direction,
// tmin and tmax not NaN, 0 <= tmin <= tmax (tmax may be +inf; tmin = -0 passes). Returns what
// is wrong with r, or nullptr for a usable ray. The tracers (trace_ray, the oracle) report a
// miss for any other ray; check_rays rejects it with this message.
RAYCODE_HD inline const char* ray_problem(const Ray& r) {
  if (!is_finite(r.org)) return "origin is NaN or infinite";
  if (!within_coordinate_limit(r.org)) return "origin has a coordinate beyond ±2^61 (2.3e18)";
  if (!is_finite(r.dir)) return "direction is NaN or infinite";
  if (r.dir.x == 0.f && r.dir.y == 0.f && r.dir.z == 0.f) return "direction is zero";
  if (is_nan(r.tmin) || is_nan(r.tmax)) return "tmin or tmax is NaN";
  if (r.tmin < 0.f) return "tmin is negative";
  if (r.tmin > r.tmax) return "tmin > tmax";
  return nullptr;
}

}  // namespace raycode
