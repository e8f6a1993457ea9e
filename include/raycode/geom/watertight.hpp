#pragma once
#include <cstdint>

#include "raycode/geom/ray.hpp"
#include "raycode/geom/triangle.hpp"

namespace raycode {

// Per-ray setup of the watertight ray–triangle test of Woop, Benthin and Wald,
// "Watertight Ray/Triangle Intersection", JCGT 2(1), 2013.
struct WatertightRay {
  Vec3f org, dir;
  int kx, ky, kz;    // kz = dominant axis of d; kx, ky swapped to keep winding when d[kz] < 0
  float sx, sy, sz;  // shear constants
};

RAYCODE_HD inline WatertightRay make_watertight_ray(const Ray& r) {
  WatertightRay w;
  w.org = r.org;
  w.dir = r.dir;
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

// The line of the ray crosses the triangle (crosses), at the double-precision distance t; v, w
// are the scaled barycentrics of v1 and v2 and det their sum with u's (below).
struct TriangleCrossing {
  double t;
  float v, w, det;
  bool crosses;
};

// t = n·(v0 − o) / n·d, n = (v1 − v0) × (v2 − v0), in double (below says why).
RAYCODE_HD inline double plane_distance(const Triangle& tri, const WatertightRay& r) {
  const Vec3d v0(tri.v0);
  const Vec3d n = cross(Vec3d(tri.v1) - v0, Vec3d(tri.v2) - v0);
  return dot(n, v0 - Vec3d(r.org)) / dot(n, Vec3d(r.dir));
}

// Closed interval: a hit counts when tmin <= t <= tmax. No epsilon anywhere.
// Whether the ray meets the triangle is the paper's sheared 2D edge test in float: edges shared
// by two triangles are hit by exactly one or both, never by neither; the double-precision
// fallback recomputes edge functions that round to exactly zero.
// Where it meets it is a separate question with a separate formula. The paper's distance,
// (u·az + v·bz + w·cz) / det, carries the rounding of the vertices' coordinates relative to the
// origin, ~2^-24·|v − o| absolute, which for an origin far from the vertices and a near hit is
// large relative to t; it also under- and overflows for scenes far from unit scale. Instead t is
// the ray–plane distance n·(v0 − o) / n·d in double: the float inputs are exact in double, each
// difference of two floats is exact (or off by 2^-53 relative), each product of two of them is
// exact, so t is within a few 2^-53·|v0 − o| / (|d|·|cos θ|) of the exact distance, and one float
// rounding of it is the result. The edge test alone decides hit or miss, so watertightness is
// untouched. intersect_triangle is cross_triangle, then hit_within: the wide tracers compute the
// crossings of four triangles at once and test each against the interval as it shrinks.
//
// Where the ray's line crosses the triangle, before any interval: the edge test and t above.
RAYCODE_HD inline TriangleCrossing cross_triangle(const Triangle& tri, const WatertightRay& r) {
  const TriangleCrossing none{0.0, 0.f, 0.f, 0.f, false};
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
  if ((u < 0.f || v < 0.f || w < 0.f) && (u > 0.f || v > 0.f || w > 0.f)) return none;
  const float det = u + v + w;
  if (!(det != 0.f)) return none;  // also rejects NaN
  return {plane_distance(tri, r), v, w, det, true};
}

// Whether crossing c lies in [tmin, tmax], by its double t: NaN (a ray in the plane) never does.
RAYCODE_HD inline bool crosses_within(const TriangleCrossing& c, float tmin, float tmax) {
  return c.crosses && c.t >= tmin && c.t <= tmax;
}

// The hit of a crossing within [tmin, tmax], if it is one. The interval test uses the double t,
// so the returned float t lies in [tmin, tmax] (rounding is monotonic and both ends are floats).
RAYCODE_HD inline TriangleHit hit_within(const TriangleCrossing& c, float tmin, float tmax) {
  const TriangleHit miss{0.f, 0.f, 0.f, false};
  if (!crosses_within(c, tmin, tmax)) return miss;
  const float tf = static_cast<float>(c.t);
  if (!(tf <= 3.40282347e38f)) return miss;  // beyond float's range: not representable as a hit
  const float rcp = 1.f / c.det;
  return {tf, c.v * rcp, c.w * rcp, true};
}

RAYCODE_HD inline TriangleHit intersect_triangle(const Triangle& tri, const WatertightRay& r,
                                                 float tmin, float tmax) {
  return hit_within(cross_triangle(tri, r), tmin, tmax);
}

}  // namespace raycode
