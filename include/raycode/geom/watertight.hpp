#pragma once
#include <cstdint>

#include "raycode/geom/ray.hpp"
#include "raycode/geom/triangle.hpp"

namespace raycode {

// Per-ray setup of the watertight ray–triangle test of Woop, Benthin and Wald,
// "Watertight Ray/Triangle Intersection", JCGT 2(1), 2013.
struct WatertightRay {
  Vec3f org;
  int kx, ky, kz;       // kz = dominant axis of d; kx, ky swapped to keep winding when d[kz] < 0
  float sx, sy, sz;     // shear constants
};

RAYCODE_HD inline WatertightRay make_watertight_ray(const Ray& r) {
  WatertightRay w;
  w.org = r.org;
  w.kz = max_dim(abs(r.dir));
  w.kx = (w.kz + 1) % 3;
  w.ky = (w.kx + 1) % 3;
  if (r.dir[w.kz] < 0.f) {
    int t = w.kx;
    w.kx = w.ky;
    w.ky = t;
  }
  w.sx = r.dir[w.kx] / r.dir[w.kz];
  w.sy = r.dir[w.ky] / r.dir[w.kz];
  w.sz = 1.f / r.dir[w.kz];
  return w;
}

struct TriangleHit {
  float t, u, v;  // u weights v1, v weights v2
  bool hit;
};

// Closed interval: a hit counts when tmin <= t <= tmax. No epsilon anywhere: edges shared by
// two triangles are hit by exactly one or both, never by neither (the paper's guarantee);
// the double-precision fallback recomputes edge functions that round to exactly zero.
RAYCODE_HD inline TriangleHit intersect_triangle(const Triangle& tri, const WatertightRay& r,
                                                 float tmin, float tmax) {
  TriangleHit miss{0.f, 0.f, 0.f, false};
  const Vec3f a = tri.v0 - r.org, b = tri.v1 - r.org, c = tri.v2 - r.org;
  // Shear and scale the vertices into ray space.
  const float ax = a[r.kx] - r.sx * a[r.kz], ay = a[r.ky] - r.sy * a[r.kz];
  const float bx = b[r.kx] - r.sx * b[r.kz], by = b[r.ky] - r.sy * b[r.kz];
  const float cx = c[r.kx] - r.sx * c[r.kz], cy = c[r.ky] - r.sy * c[r.kz];
  // Scaled barycentrics (2D edge functions).
  float u = cx * by - cy * bx;
  float v = ax * cy - ay * cx;
  float w = bx * ay - by * ax;
  if (u == 0.f || v == 0.f || w == 0.f) {
    u = static_cast<float>(static_cast<double>(cx) * by - static_cast<double>(cy) * bx);
    v = static_cast<float>(static_cast<double>(ax) * cy - static_cast<double>(ay) * cx);
    w = static_cast<float>(static_cast<double>(bx) * ay - static_cast<double>(by) * ax);
  }
  // Inside test, both windings (no back-face culling).
  if ((u < 0.f || v < 0.f || w < 0.f) && (u > 0.f || v > 0.f || w > 0.f)) return miss;
  const float det = u + v + w;
  if (!(det != 0.f)) return miss;  // also rejects NaN
  const float az = r.sz * a[r.kz], bz = r.sz * b[r.kz], cz = r.sz * c[r.kz];
  const float t_scaled = u * az + v * bz + w * cz;
  // Compare t·det against the interval without dividing; flip signs when det < 0.
  const float sgn = det < 0.f ? -1.f : 1.f;
  const float ts = t_scaled * sgn, ds = det * sgn;
  if (!(ts >= tmin * ds) || !(ts <= tmax * ds)) return miss;  // NaN never hits
  const float rcp = 1.f / det;
  const float t = t_scaled * rcp;
  // The division may round t just outside [tmin, tmax] although t·det passed: a hit beyond
  // the closest one so far would then replace it, so check the value returned.
  if (!(t >= tmin && t <= tmax)) return miss;
  return {t, v * rcp, w * rcp, true};
}

}  // namespace raycode
