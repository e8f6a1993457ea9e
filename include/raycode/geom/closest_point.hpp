#pragma once
// Point queries against triangles and boxes: the geometry of the closest-point traversals
// (traverse/closest_stack.hpp, traverse/closest_trail.hpp), shared by CPU and GPU.
#include "raycode/core/box.hpp"
#include "raycode/geom/triangle.hpp"

namespace raycode {

// The point of a triangle nearest to p, as barycentric weights: point = v0 + u·(v1 − v0) +
// v·(v2 − v0), u weighting v1 and v weighting v2 (as Hit).
struct TrianglePoint {
  Vec3f point;
  float u = 0.f, v = 0.f;
};

// Ericson, "Real-Time Collision Detection" (2005), 5.1.5 ClosestPtPointTriangle: the Voronoi
// regions of the vertices, then of the edges, else the face, decided by the signs of the same
// dot products. A degenerate triangle (zero area) falls into a vertex or edge region, or the
// face denominator is 0 and the nearest vertex is kept (the result stays finite).
// The point is clamped into the triangle's bounds: the exact nearest point lies there, and the
// clamp makes the squared distance to it never less than box_distance_sq of any box holding
// the triangle (rounding is monotone), so a traversal that culls boxes farther than the best
// distance never culls a triangle it would have kept.
RAYCODE_HD inline TrianglePoint closest_point_on_triangle(Vec3f p, const Triangle& t) {
  const Vec3f a = t.v0, b = t.v1, c = t.v2;
  const Vec3f ab = b - a, ac = c - a, ap = p - a;
  TrianglePoint r;
  const float d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0.f && d2 <= 0.f) {
    r = {a, 0.f, 0.f};  // vertex region a
  } else {
    const Vec3f bp = p - b;
    const float d3 = dot(ab, bp), d4 = dot(ac, bp);
    const Vec3f cp = p - c;
    const float d5 = dot(ab, cp), d6 = dot(ac, cp);
    const float vc = d1 * d4 - d3 * d2, vb = d5 * d2 - d1 * d6, va = d3 * d6 - d5 * d4;
    if (d3 >= 0.f && d4 <= d3) {
      r = {b, 1.f, 0.f};  // vertex region b
    } else if (d6 >= 0.f && d5 <= d6) {
      r = {c, 0.f, 1.f};  // vertex region c
    } else if (vc <= 0.f && d1 >= 0.f && d3 <= 0.f) {
      const float w = d1 / (d1 - d3);  // edge ab
      r = {a + ab * w, w, 0.f};
    } else if (vb <= 0.f && d2 >= 0.f && d6 <= 0.f) {
      const float w = d2 / (d2 - d6);  // edge ac
      r = {a + ac * w, 0.f, w};
    } else if (va <= 0.f && (d4 - d3) >= 0.f && (d5 - d6) >= 0.f) {
      const float w = (d4 - d3) / ((d4 - d3) + (d5 - d6));  // edge bc
      r = {b + (c - b) * w, 1.f - w, w};
    } else {
      const float sum = va + vb + vc;
      if (!(sum > 0.f)) {
        // Zero area (rounding): the nearest vertex.
        const float da = dot(ap, ap), db = dot(bp, bp), dc = dot(cp, cp);
        r = da <= db && da <= dc ? TrianglePoint{a, 0.f, 0.f}
            : db <= dc           ? TrianglePoint{b, 1.f, 0.f}
                                 : TrianglePoint{c, 0.f, 1.f};
      } else {
        const float denom = 1.f / sum;  // the face
        const float v = vb * denom, w = vc * denom;
        r = {a + ab * v + ac * w, v, w};
      }
    }
  }
  const Box3f bounds = t.bounds();
  r.point = min(max(r.point, bounds.lo), bounds.hi);
  return r;
}

// Squared distance from p to a box (0 inside): the lower bound of every triangle in the box.
RAYCODE_HD RAYCODE_FORCEINLINE float box_distance_sq(const Box3f& b, Vec3f p) {
  const Vec3f d = p - min(max(p, b.lo), b.hi);
  return dot(d, d);
}

// Squared distance between two points.
RAYCODE_HD RAYCODE_FORCEINLINE float distance_sq(Vec3f a, Vec3f b) {
  const Vec3f d = a - b;
  return dot(d, d);
}

}  // namespace raycode
