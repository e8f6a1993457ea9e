#pragma once
// Sutherland–Hodgman clipping of a triangle to an axis-aligned box (Sutherland, Hodgman,
// "Reentrant polygon clipping", CACM 1974): the exact pieces of SBVH's spatial splits (float)
// and the clipped areas of the EPO statistic (double). Host only.
#include "raycode/core/box.hpp"
#include "raycode/geom/triangle.hpp"

namespace raycode {

// A convex polygon with vertices of type V (Vec3f or Vec3d). A triangle clipped by a box has at
// most 9 vertices; rounding can in principle make a clipped polygon slightly non-convex, so the
// capacity has room to spare and a clip that would overflow it fails.
template <class V>
struct ClipPolygon {
  static constexpr int kCap = 16;
  V v[kCap];
  int n = 0;
};

// Clips p against the plane x[axis] = pos, keeping x[axis] >= pos (upper) or <= pos. A vertex on
// the plane is kept, and only an edge with one end strictly on each side adds a crossing point,
// which gets exactly pos on the axis. False on overflow.
template <class V, class S>
bool clip_polygon(const ClipPolygon<V>& p, int axis, S pos, bool upper, ClipPolygon<V>& out) {
  out.n = 0;
  for (int i = 0; i < p.n; ++i) {
    const V a = p.v[i], b = p.v[i + 1 == p.n ? 0 : i + 1];
    const S da = a[axis], db = b[axis];
    if (upper ? da >= pos : da <= pos) {
      if (out.n == ClipPolygon<V>::kCap) return false;
      out.v[out.n++] = a;
    }
    if ((da < pos && db > pos) || (da > pos && db < pos)) {
      if (out.n == ClipPolygon<V>::kCap) return false;
      V q = a + (b - a) * ((pos - da) / (db - da));
      q[axis] = pos;
      out.v[out.n++] = q;
    }
  }
  return true;
}

// The triangle (with bounds tb) clipped to box, only against the sides where it sticks out.
// False on overflow or when the polygon came out empty.
template <class V>
bool clip_triangle_to_box(const Triangle& t, const Box3f& tb, const Box3f& box,
                          ClipPolygon<V>& out) {
  using Scalar = decltype(V::x);
  out.n = 3;
  out.v[0] = V(t.v0), out.v[1] = V(t.v1), out.v[2] = V(t.v2);
  ClipPolygon<V> tmp;
  for (int a = 0; a < 3; ++a) {
    if (tb.lo[a] < box.lo[a]) {
      if (!clip_polygon(out, a, Scalar(box.lo[a]), true, tmp)) return false;
      out = tmp;
    }
    if (tb.hi[a] > box.hi[a]) {
      if (!clip_polygon(out, a, Scalar(box.hi[a]), false, tmp)) return false;
      out = tmp;
    }
  }
  return out.n > 0;
}

}  // namespace raycode
