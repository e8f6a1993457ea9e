#pragma once
// Private to raycode's ray generators (src/rays/ and the renderer in src/render/): the per-ray
// random streams and the hemisphere sampling that generate_rays and render_shaded share, so an
// ao ray of a ray set and an ambient-occlusion ray of an image are drawn the same way.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "raycode/core/rng.hpp"
#include "raycode/core/vec.hpp"
#include "raycode/geom/triangle.hpp"

namespace raycode::detail {

inline constexpr float kPi = 3.14159265358979f;

// One PCG32 stream per ray (core/rng.hpp), so sets do not depend on threading: the state and
// the stream are splitmix64 hashes of (seed, index).
inline Pcg32 ray_rng(uint64_t seed, uint64_t index) {
  return Pcg32(splitmix64(seed ^ splitmix64(index)), splitmix64(index ^ 0xDA3E39CB94B95BDBull));
}

// An orthonormal basis with w = n (Duff et al., "Building an orthonormal basis, revisited",
// JCGT 2017).
inline void onb(Vec3f n, Vec3f& u, Vec3f& v) {
  const float s = std::copysign(1.f, n.z);
  const float a = -1.f / (s + n.z);
  const float b = n.x * n.y * a;
  u = {1.f + s * n.x * n.x * a, s * b, -s * n.x};
  v = {b, s + n.y * n.y * a, -n.y};
}

// Cosine-weighted about the unit vector n (Malley's method: a uniform disk point lifted to the
// hemisphere).
inline Vec3f cosine_hemisphere(Vec3f n, Pcg32& rng) {
  const float r = std::sqrt(rng.uniform());
  const float phi = 2.f * kPi * rng.uniform();
  const float x = r * std::cos(phi), y = r * std::sin(phi);
  const float z = std::sqrt(std::max(0.f, 1.f - x * x - y * y));
  Vec3f u, v;
  onb(n, u, v);
  return normalize(u * x + v * y + n * z);
}

// The unit geometric normal of tri turned to face a ray along dir (against it). False for a
// degenerate triangle, whose normal is undefined (a watertight hit on its edge is possible).
inline bool facing_normal(const Triangle& tri, Vec3f dir, Vec3f& n) {
  n = cross(tri.v1 - tri.v0, tri.v2 - tri.v0);
  const float nl = length(n);
  if (!(nl > 0.f) || !std::isfinite(nl)) return false;
  n = n / nl;
  if (dot(n, dir) > 0.f) n = -n;
  return true;
}

}  // namespace raycode::detail
