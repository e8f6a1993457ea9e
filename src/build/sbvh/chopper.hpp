#pragma once
// Cutting one SBVH reference exactly at a spatial-split plane. Host only.
#include <algorithm>
#include <limits>

#include "build/clip.hpp"
#include "build/simd_box.hpp"

namespace raycode {

// One reference's polygon, ready to be cut along one axis into exact pieces (perform_spatial;
// the binning uses the cheaper estimate of sweep_axis). Each edge crossing a plane contributes
// its crossing point to the pieces on both sides, each vertex to its piece. Rounding is covered
// conservatively: boxes grow by a bound on the error of the crossing points (relative to the
// triangle's coordinates, so independent of the scene scale) and are then cut to the reference
// box and the slab, so they never leave the triangle's box. A box that came out empty
// (rounding, or no polygon) is the conservative reference box ∩ slab.
template <int A>
class Chopper {
 public:
  // poly may be null: then every piece is the conservative box.
  Chopper(const ClipPolygon<Vec3f>* poly, const VBox& ref, V4 err)
      : ref_(ref), err_(err), exact_(poly != nullptr) {
    constexpr int axis = A;
    if (!poly) return;
    n_ = poly->n;
    for (int i = 0; i < n_; ++i) vs_[i] = v4(poly->v[i]), vd_[i] = poly->v[i][axis];
    if (n_ == 3) {
      // A triangle (the common case): vertices sorted along the axis (by selects, as the order
      // is unpredictable); a plane strictly between the first and last cuts the long edge
      // s0–s2 and one of the short edges.
      V4 s0 = vs_[0], s1 = vs_[1], s2 = vs_[2];
      sort2(s0, s1), sort2(s1, s2), sort2(s0, s1);
      t0_ = s0, t1_ = s1, ta_[0] = s0[axis], ta_[1] = s1[axis], ta_[2] = s2[axis];
      d02_ = slope(s0, s2), d01_ = slope(s0, s1), d12_ = slope(s1, s2);
      return;
    }
    // Edges that are not parallel to the planes: origin, slope per unit along the axis.
    for (int i = 0; i < n_; ++i) {
      const Vec3f a = poly->v[i], b = poly->v[i + 1 == n_ ? 0 : i + 1];
      const float da = a[axis], db = b[axis];
      if (da == db) continue;
      org_[ne_] = v4(a);
      oa_[ne_] = da;
      slope_[ne_] = (v4(b) - v4(a)) * splat(1.f / (db - da));
      elo_[ne_] = std::min(da, db);
      ehi_[ne_] = std::max(da, db);
      ++ne_;
    }
  }
  // Box of the polygon's crossing points with the plane x[axis] = pos (lane axis = pos).
  // Branch-free (masks): which edges cross a plane is unpredictable.
  VBox crossings(float pos) const {
    VBox x;
    const V4 p = splat(pos);
    if (n_ == 3) {
      const V4 t = splat(pos - ta_[0]);
      V4 q1 = t0_ + d02_ * t;
      V4 q2 = pos < ta_[1] ? t0_ + d01_ * t : t1_ + d12_ * splat(pos - ta_[1]);
      q1 = amask_ ? p : q1, q2 = amask_ ? p : q2;  // exactly on the plane
      if (!(pos > ta_[0] && pos < ta_[2])) return x;
      return {vmin(q1, q2), vmax(q1, q2)};
    }
    for (int i = 0; i < ne_; ++i) {
      const I4 in = (splat(elo_[i]) < p) & (p < splat(ehi_[i]));
      V4 q = org_[i] + slope_[i] * splat(pos - oa_[i]);
      q = amask_ ? p : q;  // exactly on the plane
      x.lo = in ? vmin(x.lo, q) : x.lo;
      x.hi = in ? vmax(x.hi, q) : x.hi;
    }
    return x;
  }
  // The piece in [lo, hi] on axis, given the crossing boxes at lo and hi (empty where lo / hi
  // is the reference box's own bound): those points and the vertices in [lo, hi].
  VBox piece(float lo, float hi, const VBox& x_lo, const VBox& x_hi) const {
    // (Lanes are selected by mask: writing one lane of a vector in memory stalls the next load.)
    const V4 l = splat(lo), h = splat(hi);
    const VBox slab = {amask_ ? vmax(ref_.lo, l) : ref_.lo, amask_ ? vmin(ref_.hi, h) : ref_.hi};
    if (!exact_) return slab;
    VBox b = x_lo;
    b.extend(x_hi);
    for (int i = 0; i < n_; ++i) {
      const V4 d = splat(vd_[i]);
      const I4 in = (d >= l) & (d <= h);
      b.lo = in ? vmin(b.lo, vs_[i]) : b.lo;
      b.hi = in ? vmax(b.hi, vs_[i]) : b.hi;
    }
    if (b.is_empty()) return slab;
    b.lo = vmax(b.lo - err_, slab.lo);
    b.hi = vmin(b.hi + err_, slab.hi);
    return b.is_empty() ? slab : b;
  }

 private:
  VBox ref_;
  V4 err_;
  // -1 in lane A, else 0. (The axis is a template argument: a lane picked at run time is read
  // through memory, which stalled the binning loop.)
  static constexpr I4 amask_ = {A == 0 ? -1 : 0, A == 1 ? -1 : 0, A == 2 ? -1 : 0, 0};
  bool exact_;
  int n_ = 0, ne_ = 0;
  V4 vs_[ClipPolygon<Vec3f>::kCap];  // vertices and their coordinate on the axis
  float vd_[ClipPolygon<Vec3f>::kCap];
  V4 org_[ClipPolygon<Vec3f>::kCap], slope_[ClipPolygon<Vec3f>::kCap];  // edges: origin, slope per unit along the axis,
  float oa_[ClipPolygon<Vec3f>::kCap], elo_[ClipPolygon<Vec3f>::kCap], ehi_[ClipPolygon<Vec3f>::kCap];  // origin and range on the axis
  V4 t0_, t1_, d02_, d01_, d12_;  // triangle: lowest two sorted vertices, edge slopes
  float ta_[3];                   // triangle: sorted coordinates on the axis

  static void sort2(V4& a, V4& b) {
    const bool sw = b[A] < a[A];
    const V4 lo = sw ? b : a, hi = sw ? a : b;
    a = lo, b = hi;
  }
  // Change per unit along the axis from a to b (0 when the edge is parallel to the planes).
  static V4 slope(V4 a, V4 b) {
    const float d = b[A] - a[A];
    return d > 0.f ? (b - a) * splat(1.f / d) : V4{};
  }
};

// Bound on the rounding error of crossing points of triangle box tb (relative: scale-free).
inline V4 crossing_error(const Box3f& tb) {
  const Vec3f m = max(abs(tb.lo), abs(tb.hi));
  return v4(m) * splat(32.f * std::numeric_limits<float>::epsilon());
}

}  // namespace raycode
