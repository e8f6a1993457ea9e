#pragma once
#include <math.h>  // the C functions (sqrtf, fabsf, copysignf) exist on host and device

#include "raycode/core/hd.hpp"

namespace raycode {

// Three floats, 12 bytes: the vertex / direction / box-corner type everywhere.
struct Vec3f {
  float x = 0.f, y = 0.f, z = 0.f;

  RAYCODE_HD constexpr Vec3f() = default;
  RAYCODE_HD constexpr Vec3f(float xx, float yy, float zz) : x(xx), y(yy), z(zz) {}
  RAYCODE_HD constexpr explicit Vec3f(float s) : x(s), y(s), z(s) {}

  RAYCODE_HD constexpr float operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
  RAYCODE_HD float& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
};

RAYCODE_HD constexpr Vec3f operator+(Vec3f a, Vec3f b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
RAYCODE_HD constexpr Vec3f operator-(Vec3f a, Vec3f b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
RAYCODE_HD constexpr Vec3f operator-(Vec3f a) { return {-a.x, -a.y, -a.z}; }
RAYCODE_HD constexpr Vec3f operator*(Vec3f a, Vec3f b) { return {a.x * b.x, a.y * b.y, a.z * b.z}; }
RAYCODE_HD constexpr Vec3f operator*(Vec3f a, float s) { return {a.x * s, a.y * s, a.z * s}; }
RAYCODE_HD constexpr Vec3f operator*(float s, Vec3f a) { return a * s; }
RAYCODE_HD constexpr Vec3f operator/(Vec3f a, float s) { return {a.x / s, a.y / s, a.z / s}; }
RAYCODE_HD inline Vec3f& operator+=(Vec3f& a, Vec3f b) { return a = a + b; }
RAYCODE_HD constexpr bool operator==(Vec3f a, Vec3f b) { return a.x == b.x && a.y == b.y && a.z == b.z; }

RAYCODE_HD constexpr float dot(Vec3f a, Vec3f b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
RAYCODE_HD constexpr Vec3f cross(Vec3f a, Vec3f b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
// min/max written so that a NaN in b keeps a (maxss semantics).
RAYCODE_HD constexpr float min_f(float a, float b) { return b < a ? b : a; }
RAYCODE_HD constexpr float max_f(float a, float b) { return b > a ? b : a; }
RAYCODE_HD constexpr Vec3f min(Vec3f a, Vec3f b) { return {min_f(a.x, b.x), min_f(a.y, b.y), min_f(a.z, b.z)}; }
RAYCODE_HD constexpr Vec3f max(Vec3f a, Vec3f b) { return {max_f(a.x, b.x), max_f(a.y, b.y), max_f(a.z, b.z)}; }
RAYCODE_HD inline float length(Vec3f a) { return sqrtf(dot(a, a)); }
RAYCODE_HD inline Vec3f normalize(Vec3f a) { return a * (1.f / length(a)); }
RAYCODE_HD inline Vec3f abs(Vec3f a) { return {fabsf(a.x), fabsf(a.y), fabsf(a.z)}; }
// Portable float predicates (no <cmath> overload sets on the device; valid without fast-math).
RAYCODE_HD constexpr bool is_nan(float x) { return x != x; }
RAYCODE_HD constexpr bool is_finite(float x) { return x - x == 0.f; }
RAYCODE_HD inline bool sign_bit(float x) { return copysignf(1.f, x) < 0.f; }  // true for -0
RAYCODE_HD constexpr bool is_finite(Vec3f a) { return is_finite(a.x) && is_finite(a.y) && is_finite(a.z); }
RAYCODE_HD constexpr int max_dim(Vec3f a) { return (a.x >= a.y && a.x >= a.z) ? 0 : (a.y >= a.z ? 1 : 2); }

}  // namespace raycode

namespace raycode {

// Three doubles: for host-side geometry that needs the extra precision (procedural scenes,
// clipped areas in the tree statistics). Same operations as Vec3f.
struct Vec3d {
  double x = 0.0, y = 0.0, z = 0.0;

  RAYCODE_HD constexpr Vec3d() = default;
  RAYCODE_HD constexpr Vec3d(double xx, double yy, double zz) : x(xx), y(yy), z(zz) {}
  RAYCODE_HD constexpr explicit Vec3d(Vec3f v) : x(v.x), y(v.y), z(v.z) {}

  RAYCODE_HD constexpr double operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
  RAYCODE_HD double& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
};

RAYCODE_HD constexpr Vec3d operator+(Vec3d a, Vec3d b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
RAYCODE_HD constexpr Vec3d operator-(Vec3d a, Vec3d b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
RAYCODE_HD constexpr Vec3d operator*(Vec3d a, double s) { return {a.x * s, a.y * s, a.z * s}; }
RAYCODE_HD constexpr double dot(Vec3d a, Vec3d b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
RAYCODE_HD constexpr Vec3d cross(Vec3d a, Vec3d b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
RAYCODE_HD inline double length(Vec3d a) { return sqrt(dot(a, a)); }
RAYCODE_HD constexpr Vec3f to_float(Vec3d a) { return {float(a.x), float(a.y), float(a.z)}; }

}  // namespace raycode
