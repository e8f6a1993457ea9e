#pragma once
// The spatial bins of SBVH (Stich, Friedrich, Dietrich, HPG 2009) and the binning pass: the cost
// estimate of spatial splits. The three axes are binned in one pass over the references. A
// reference inside one slab of an axis adds its box to that slab as it is; only straddling
// references are swept plane by plane (sweep_axis): the triangle's vertices sorted along the
// axis once, each crossed plane costs three multiply-adds and a select, with no branch on the
// geometry and no polygon clipping (the piece of the whole triangle in the slab is cut to the
// reference box: a conservative estimate). The split that wins is then performed exactly
// (perform_spatial_split). The axis is a template argument in the hot loops: a vector lane
// chosen at run time is read through memory and stalls on the store of the vector. Host only.
#include <cstdint>
#include <span>

#include "build/binning.hpp"
#include "build/simd_box.hpp"
#include "raycode/geom/triangle.hpp"

namespace raycode {

// Per axis and slab: the union of the chopped pieces in it, and how many references start
// (enter) and end (exit) in it. Left uninitialised but for the k slabs in use (clear()).
struct SpatialBins {
  uint32_t k = 0;
  V4 lo[3][kMaxSahBins], hi[3][kMaxSahBins];
  uint32_t enter[3][kMaxSahBins], exit[3][kMaxSahBins];
  void clear(uint32_t bins) {
    k = bins;
    for (int a = 0; a < 3; ++a)
      for (uint32_t i = 0; i < k; ++i)
        lo[a][i] = splat(INFINITY), hi[a][i] = splat(-INFINITY), enter[a][i] = exit[a][i] = 0;
  }
  void add(int a, uint32_t i, const VBox& b) {
    lo[a][i] = vmin(lo[a][i], b.lo);
    hi[a][i] = vmax(hi[a][i], b.hi);
  }
  void merge(const SpatialBins& o) {
    for (int a = 0; a < 3; ++a)
      for (uint32_t i = 0; i < k; ++i) {
        lo[a][i] = vmin(lo[a][i], o.lo[a][i]);
        hi[a][i] = vmax(hi[a][i], o.hi[a][i]);
        enter[a][i] += o.enter[a][i];
        exit[a][i] += o.exit[a][i];
      }
  }
};

// Maps a coordinate to one of k slabs over [lo, lo + extent) per axis (scale 0 on a flat axis).
struct SlabMap {
  V4 lo, scale;
  uint32_t k = 0;
  SlabMap(const Box3f& b, uint32_t bins) : lo(v4(b.lo)), scale(splat(0.f)), k(bins) {
    const Vec3f e = b.extent();
    for (int a = 0; a < 3; ++a) scale[a] = e[a] > 0.f ? float(bins) / e[a] : 0.f;
  }
  // Slabs of the three coordinates of p: clamp(trunc((p − lo)·scale), 0, k − 1).
  I4 slabs(V4 p) const {
    const V4 f = (p - lo) * scale;
    I4 b = __builtin_convertvector(f, I4);
    const I4 top = I4{int(k) - 1, int(k) - 1, int(k) - 1, int(k) - 1};
    b = b > top ? top : b;
    return b < I4{} ? I4{} : b;
  }
};

// Plane j (0 <= j <= k) of the spatial bins of box along axis a.
inline float plane(const Box3f& box, int a, uint32_t j, uint32_t k) {
  return box.lo[a] + box.extent()[a] * (float(j) / float(k));
}

using Planes = float[3][kMaxSahBins + 1];

// Sweeps the planes b0 + 1 .. b1 that a reference crosses on axis a and adds a piece per slab:
// the box of the whole triangle ∩ slab (its two crossing points with each bounding plane and
// the middle vertex where it lies in the slab), cut to the reference box. For a chopped
// reference this is a superset of the exact piece (triangle ∩ reference box ∩ slab) that
// needs no polygon clipping (the triangle is clipped only against the planes of axis a, then
// cut by the box). Cost per plane: three multiply-adds, a select and the box updates, no branch
// on the geometry. Enter is counted in the first slab the reference really reaches and exit
// in the last (the bin indices of its bounds may be off by one by rounding; the planes
// decide), as perform_spatial will see it.
template <int a>
void sweep_axis(const Planes& planes, const V4 (&v)[3], const PrimRef& ref, const VBox& rb,
                       uint32_t b0, uint32_t b1, SpatialBins& bins) {
  // Vertices sorted along the axis (by selects: the order is unpredictable).
  V4 s0 = v[0], s1 = v[1], s2 = v[2];
  auto sort2 = [](V4& x, V4& y) {
    const bool sw = y[a] < x[a];
    const V4 lo = sw ? y : x, hi = sw ? x : y;
    x = lo, y = hi;
  };
  sort2(s0, s1), sort2(s1, s2), sort2(s0, s1);
  const float a0 = s0[a], a1 = s1[a], a2 = s2[a];
  auto slope = [](V4 x, V4 y) {
    const float d = y[a] - x[a];
    return d > 0.f ? (y - x) * splat(1.f / d) : V4{};
  };
  const V4 d02 = slope(s0, s2), d01 = slope(s0, s1), d12 = slope(s1, s2);
  // Box of the triangle's points on the plane x[a] = pos, pos in [a0, a2]: one on the long
  // edge s0–s2, one on the short edge that spans pos.
  auto cross = [&](float pos) {
    const V4 t = splat(pos - a0);
    const V4 q1 = s0 + d02 * t;
    const V4 q2 = pos < a1 ? s0 + d01 * t : s1 + d12 * splat(pos - a1);
    return VBox{vmin(q1, q2), vmax(q1, q2)};
  };
  // Adds the piece between the crossing boxes x_lo (at lo) and x_hi (at hi) to slab j.
  auto add = [&](uint32_t j, const VBox& x_lo, const VBox& x_hi, float lo, float hi) {
    VBox p = x_lo;
    p.extend(x_hi);
    if (lo <= a1 && a1 <= hi) p.extend(s1);
    // Cut to the reference box (clamping both bounds keeps lo <= hi).
    p.lo = vmin(vmax(p.lo, rb.lo), rb.hi);
    p.hi = vmax(vmin(p.hi, rb.hi), rb.lo);
    bins.add(a, j, p);
  };
  float lo = ref.lo[a];
  const float hi = ref.hi[a];
  VBox x_lo = a0 >= lo ? VBox{s0, s0} : cross(lo);
  uint32_t j = b0;
  int entry = -1;
  for (uint32_t bi = b0; bi < b1; ++bi) {
    const float pos = planes[a][bi + 1];
    if (pos <= lo) {  // rounding of the bin index: nothing below this plane
      j = bi + 1;
      continue;
    }
    if (pos >= hi) break;  // rounding: the rest lies in bin bi
    const VBox x = cross(pos);
    add(bi, x_lo, x, lo, pos);
    if (entry < 0) entry = int(bi);
    x_lo = x;
    lo = pos;
    j = bi + 1;
  }
  add(j, x_lo, a2 <= hi ? VBox{s2, s2} : cross(hi), lo, hi);
  ++bins.enter[a][entry < 0 ? j : uint32_t(entry)];
  ++bins.exit[a][j];
}

// Bins the references [b, e) on all three axes in one pass. Per axis, a reference inside one
// slab adds its box to that slab; one that straddles planes is swept along the axis by
// sweep_axis. The bins are only the cost estimate: the split itself is performed exactly
// (perform_spatial), so the estimate may be conservative.
inline void bin_spatial(std::span<const Triangle> tris, const PrimRef* refs, const Planes& planes,
                        const SlabMap& m, uint32_t b, uint32_t e, SpatialBins& bins) {
  bins.clear(m.k);
  const bool usable[3] = {m.scale[0] != 0.f, m.scale[1] != 0.f, m.scale[2] != 0.f};
  for (uint32_t i = b; i < e; ++i) {
    const PrimRef& ref = refs[i];
    if (i + 8 < e) __builtin_prefetch(&tris[refs[i + 8].id]);  // triangles are random access
    const VBox rb = ref_box(ref);
    const I4 s0 = m.slabs(rb.lo), s1 = m.slabs(rb.hi);
    V4 v[3];
    bool loaded = false;
    // One axis; unrolled by the template argument (constant lanes of s0 / s1).
    auto axis = [&]<int a>() {
      if (!usable[a]) return;
      const uint32_t b0 = uint32_t(s0[a]), b1 = uint32_t(s1[a]);
      if (b0 == b1) {
        bins.add(a, b0, rb);
        ++bins.enter[a][b0];
        ++bins.exit[a][b0];
        return;
      }
      if (!loaded) {
        const Triangle& tri = tris[ref.id];
        v[0] = v4(tri.v0), v[1] = v4(tri.v1), v[2] = v4(tri.v2);
        loaded = true;
      }
      sweep_axis<a>(planes, v, ref, rb, b0, b1, bins);
    };
    axis.template operator()<0>();
    axis.template operator()<1>();
    axis.template operator()<2>();
  }
}



}  // namespace raycode
