#pragma once
// Host-only building blocks of centroid-binned SAH (Wald, "On fast construction of SAH-based
// bounding volume hierarchies", 2007): the compact primitive reference, the centroid-to-bin map,
// the per-axis bins and the SAH sweep over them. Used by build_sah (src/sah.cpp) and reusable by
// any builder that does object splits (e.g. the object-split half of SBVH).
//
// Every operation here is a min, a max or an integer count, so merging bins in any order gives
// bit-identical results: parallel binning is deterministic whatever the thread count.
#include <algorithm>
#include <cstdint>
#if defined(__SSE4_1__)
#include <immintrin.h>
#endif

#include "raycode/core/box.hpp"
#include "raycode/build/sah.hpp"

namespace raycode {

inline constexpr uint32_t kMaxSahBins = 256;

// One reference: its box and the triangle it names, 32 bytes so that partitions move whole
// cache-line quarters. Trivially constructible on purpose (arrays of them are not zero-filled).
struct PrimRef {
  float lo[3];
  uint32_t id;
  float hi[3];
  uint32_t aux;  // free for the caller (0 by default)

  Box3f box() const { return {{lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}}; }
  // The binning centroid is the centre of the box (not the triangle's centroid): for clipped
  // references (spatial splits) only the box is known.
  float center(int axis) const { return 0.5f * lo[axis] + 0.5f * hi[axis]; }
  static PrimRef make(const Box3f& b, uint32_t id) {
    return {{b.lo.x, b.lo.y, b.lo.z}, id, {b.hi.x, b.hi.y, b.hi.z}, 0u};
  }
};
static_assert(sizeof(PrimRef) == 32);

// A box as six floats plus a count; trivially constructible (bins are filled with reset()).
struct CountedBox {
  float lo[3], hi[3];
  uint32_t count;

  void reset() {
    lo[0] = lo[1] = lo[2] = INFINITY;
    hi[0] = hi[1] = hi[2] = -INFINITY;
    count = 0;
  }
  void add(const PrimRef& p) {
    for (int a = 0; a < 3; ++a) {
      lo[a] = min_f(lo[a], p.lo[a]);
      hi[a] = max_f(hi[a], p.hi[a]);
    }
    ++count;
  }
  void add_point(float x, float y, float z) {
    lo[0] = min_f(lo[0], x), hi[0] = max_f(hi[0], x);
    lo[1] = min_f(lo[1], y), hi[1] = max_f(hi[1], y);
    lo[2] = min_f(lo[2], z), hi[2] = max_f(hi[2], z);
    ++count;
  }
  void merge(const CountedBox& o) {
    for (int a = 0; a < 3; ++a) {
      lo[a] = min_f(lo[a], o.lo[a]);
      hi[a] = max_f(hi[a], o.hi[a]);
    }
    count += o.count;
  }
  // Surface area; 0 when nothing was added (so that empty bins never make NaNs).
  float area() const {
    if (count == 0) return 0.f;
    const float ex = hi[0] - lo[0], ey = hi[1] - lo[1], ez = hi[2] - lo[2];
    return 2.f * (ex * ey + ey * ez + ez * ex);
  }
  Box3f box() const { return {{lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}}; }
};

// Maps a reference's box centre to a bin on each axis. An axis whose centroid extent is zero
// (or so small that bins / extent overflows) is not binned. The map depends only on the
// centroid bounds, so it is scale-covariant up to float rounding. bins3() is the one place that
// computes a bin (binning and partition agree bit for bit).
#if defined(__SSE4_1__)
inline __m128 lanes3() { return _mm_castsi128_ps(_mm_set_epi32(0, -1, -1, -1)); }
// lo/2 + hi/2 (no overflow near FLT_MAX). Written as an explicit FMA where there is one, so
// the compiler cannot contract it differently at different call sites: binning and partition
// must put every reference in the same bin.
inline __m128 simd_center(__m128 lo, __m128 hi) {
  const __m128 half = _mm_set1_ps(0.5f);
#if defined(__FMA__)
  return _mm_fmadd_ps(lo, half, _mm_mul_ps(hi, half));
#else
  return _mm_add_ps(_mm_mul_ps(lo, half), _mm_mul_ps(hi, half));
#endif
}
#endif

struct CentroidMap {
  alignas(16) float origin[4] = {0, 0, 0, 0};
  alignas(16) float scale[4] = {0, 0, 0, 0};  // 0 on unusable axes: everything in bin 0
  bool usable[3] = {false, false, false};
  uint32_t bins = 0;

  CentroidMap() = default;
  CentroidMap(const Box3f& centroid_bounds, uint32_t bin_count) : bins(bin_count) {
    for (int a = 0; a < 3; ++a) {
      origin[a] = centroid_bounds.lo[a];
      const float extent = centroid_bounds.hi[a] - centroid_bounds.lo[a];
      const float s = float(bin_count) / extent;
      usable[a] = extent > 0.f && is_finite(s);
      scale[a] = usable[a] ? s : 0.f;
    }
  }
  bool any_usable() const { return usable[0] || usable[1] || usable[2]; }
  // Bins of p on the three axes (lane 3 unused).
  void bins3(const PrimRef& p, uint32_t out[4]) const {
#if defined(__SSE4_1__)
    // Lane 3 holds id / aux (denormal as floats: arithmetic on them is slow), so zero it.
    const __m128 c = simd_center(_mm_and_ps(_mm_loadu_ps(p.lo), lanes3()),
                                 _mm_and_ps(_mm_loadu_ps(p.hi), lanes3()));
    const __m128 f = _mm_mul_ps(_mm_sub_ps(c, _mm_load_ps(origin)), _mm_load_ps(scale));
    // f >= 0 up to rounding (truncation sends -0.x to 0); clamp the top (f == bins at the max).
    __m128i b = _mm_cvttps_epi32(f);
    b = _mm_max_epi32(_mm_min_epi32(b, _mm_set1_epi32(int(bins) - 1)), _mm_setzero_si128());
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out), b);
#else
    for (int a = 0; a < 3; ++a) {
      const float f = (p.center(a) - origin[a]) * scale[a];
      out[a] = static_cast<uint32_t>(std::clamp<int>(static_cast<int>(f), 0, int(bins) - 1));
    }
#endif
  }
  uint32_t bin(const PrimRef& p, int axis) const {
    alignas(16) uint32_t b[4];
    bins3(p, b);
    return b[axis];
  }
};

// The bins of one node: for each axis, the box and count of the references in each bin.
// Boxes are stored as 4 floats (lane 3 unused) so that one reference costs two SIMD min/max
// per axis.
struct ObjectBins {
  alignas(16) float lo[3][kMaxSahBins][4];
  alignas(16) float hi[3][kMaxSahBins][4];
  uint32_t count[3][kMaxSahBins];
  uint32_t bins = 0;

  void reset(uint32_t bin_count) {
    bins = bin_count;
    for (int a = 0; a < 3; ++a)
      for (uint32_t i = 0; i < bins; ++i) {
        for (int k = 0; k < 4; ++k) lo[a][i][k] = INFINITY, hi[a][i][k] = -INFINITY;
        count[a][i] = 0;
      }
  }
  void add(const PrimRef& p, const CentroidMap& map) {
    alignas(16) uint32_t b[4];
    map.bins3(p, b);
#if defined(__SSE4_1__)
    const __m128 plo = _mm_and_ps(_mm_loadu_ps(p.lo), lanes3());
    const __m128 phi = _mm_and_ps(_mm_loadu_ps(p.hi), lanes3());
    for (int a = 0; a < 3; ++a) {
      float* l = lo[a][b[a]];
      float* h = hi[a][b[a]];
      _mm_store_ps(l, _mm_min_ps(_mm_load_ps(l), plo));
      _mm_store_ps(h, _mm_max_ps(_mm_load_ps(h), phi));
      ++count[a][b[a]];
    }
#else
    for (int a = 0; a < 3; ++a) {
      for (int k = 0; k < 3; ++k) {
        lo[a][b[a]][k] = min_f(lo[a][b[a]][k], p.lo[k]);
        hi[a][b[a]][k] = max_f(hi[a][b[a]][k], p.hi[k]);
      }
      ++count[a][b[a]];
    }
#endif
  }
  void add_range(const PrimRef* refs, uint32_t n, const CentroidMap& map) {
    for (uint32_t i = 0; i < n; ++i) add(refs[i], map);
  }
  void merge(const ObjectBins& o) {
    for (int a = 0; a < 3; ++a)
      for (uint32_t i = 0; i < bins; ++i) {
        for (int k = 0; k < 3; ++k) {
          lo[a][i][k] = min_f(lo[a][i][k], o.lo[a][i][k]);
          hi[a][i][k] = max_f(hi[a][i][k], o.hi[a][i][k]);
        }
        count[a][i] += o.count[a][i];
      }
  }
  CountedBox bin_box(int axis, uint32_t i) const {
    return {{lo[axis][i][0], lo[axis][i][1], lo[axis][i][2]},
            {hi[axis][i][0], hi[axis][i][1], hi[axis][i][2]},
            count[axis][i]};
  }
};

// The cheapest object split found by the sweep. Bins [0, pos) of `axis` go to the lower child
// (child[0]), bins [pos, bins) to the upper one. `cost` is C_int·(A_L·N_L + A_R·N_R), i.e. the
// SAH split cost times A(node) without the C_trav·A(node) term, so that a zero-area node never
// divides by zero.
struct ObjectSplit {
  int axis = -1;  // -1: no split (no usable axis)
  uint32_t pos = 0;
  uint32_t left_count = 0;
  float cost = INFINITY;
  bool valid() const { return axis >= 0; }
};

// Running union of bins during the sweep (SIMD where available).
struct SweepBox {
#if defined(__SSE4_1__)
  __m128 lo = _mm_set1_ps(INFINITY), hi = _mm_set1_ps(-INFINITY);
  void add(const float* l, const float* h) {
    lo = _mm_min_ps(lo, _mm_load_ps(l));
    hi = _mm_max_ps(hi, _mm_load_ps(h));
  }
  float area() const {
    const __m128 e = _mm_sub_ps(hi, lo);
    const __m128 m = _mm_mul_ps(e, _mm_shuffle_ps(e, e, _MM_SHUFFLE(3, 0, 2, 1)));
    alignas(16) float v[4];
    _mm_store_ps(v, m);
    return 2.f * (v[0] + v[1] + v[2]);
  }
#else
  float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  void add(const float* l, const float* h) {
    for (int k = 0; k < 3; ++k) lo[k] = min_f(lo[k], l[k]), hi[k] = max_f(hi[k], h[k]);
  }
  float area() const {
    const float ex = hi[0] - lo[0], ey = hi[1] - lo[1], ez = hi[2] - lo[2];
    return 2.f * (ex * ey + ey * ez + ez * ex);
  }
#endif
};

// Sweeps all usable axes; ties go to the lower axis, then to the lower split position, so the
// choice is deterministic.
inline ObjectSplit sweep_object_bins(const ObjectBins& b, const CentroidMap& map,
                                     const SahCosts& costs) {
  ObjectSplit best;
  float right_area[kMaxSahBins];
  uint32_t right_count[kMaxSahBins];
  for (int a = 0; a < 3; ++a) {
    if (!map.usable[a]) continue;
    SweepBox acc;
    uint32_t count = 0;
    for (uint32_t i = b.bins; i-- > 1;) {
      acc.add(b.lo[a][i], b.hi[a][i]);
      count += b.count[a][i];
      right_area[i] = count ? acc.area() : 0.f;
      right_count[i] = count;
    }
    acc = SweepBox{};
    count = 0;
    for (uint32_t pos = 1; pos < b.bins; ++pos) {
      acc.add(b.lo[a][pos - 1], b.hi[a][pos - 1]);
      count += b.count[a][pos - 1];
      if (count == 0 || right_count[pos] == 0) continue;
      const float cost = costs.intersection * (acc.area() * float(count) +
                                               right_area[pos] * float(right_count[pos]));
      if (cost < best.cost) best = {a, pos, count, cost};
    }
  }
  return best;
}

}  // namespace raycode
