#pragma once
#include "raycode/core/vec.hpp"

namespace raycode {

// Axis-aligned box, 24 bytes: lo (0..11), hi (12..23). Empty = lo +inf, hi -inf.
struct Box3f {
  Vec3f lo{INFINITY}, hi{-INFINITY};

  RAYCODE_HD static constexpr Box3f empty() { return {}; }
  RAYCODE_HD constexpr bool is_empty() const { return !(lo.x <= hi.x && lo.y <= hi.y && lo.z <= hi.z); }
  RAYCODE_HD constexpr void extend(Vec3f p) { lo = min(lo, p); hi = max(hi, p); }
  RAYCODE_HD constexpr void extend(const Box3f& b) { lo = min(lo, b.lo); hi = max(hi, b.hi); }
  RAYCODE_HD constexpr Vec3f extent() const { return hi - lo; }
  RAYCODE_HD constexpr Vec3f center() const { return (lo + hi) * 0.5f; }
  // Full surface area; 0 for an empty box.
  RAYCODE_HD constexpr float area() const {
    if (is_empty()) return 0.f;
    Vec3f e = extent();
    return 2.f * (e.x * e.y + e.y * e.z + e.z * e.x);
  }
  RAYCODE_HD constexpr int largest_axis() const { return max_dim(extent()); }
  RAYCODE_HD constexpr bool contains(const Box3f& b) const {
    return b.is_empty() || (lo.x <= b.lo.x && lo.y <= b.lo.y && lo.z <= b.lo.z && hi.x >= b.hi.x &&
                            hi.y >= b.hi.y && hi.z >= b.hi.z);
  }
};

RAYCODE_HD constexpr Box3f join(Box3f a, const Box3f& b) { a.extend(b); return a; }
RAYCODE_HD constexpr Box3f intersection(const Box3f& a, const Box3f& b) {
  Box3f r;
  r.lo = max(a.lo, b.lo);
  r.hi = min(a.hi, b.hi);
  return r;
}

}  // namespace raycode
