#pragma once
// Centroid-binned SAH (Wald, "On fast construction of SAH-based bounding volume hierarchies",
// RT 2007): the compact primitive reference, the centroid-to-bin map, the per-axis bins and the
// SAH sweep over them. The object split of build_sah and of build_sbvh. Host only.
//
// Every operation here is a min, a max or an integer count, so merging bins in any order gives
// bit-identical results: parallel binning is deterministic whatever the thread count.
#include <algorithm>
#include <cstdint>
#include <cstring>

#include "build/simd_box.hpp"
#include "raycode/build/sah.hpp"

namespace raycode {

inline constexpr uint32_t kMaxSahBins = 256;

// One reference: its box and the triangle it names, 32 bytes so that partitions move whole
// cache-line quarters. Trivially constructible on purpose (arrays of them are not zero-filled).
// Byte offsets: lo 0..11, id 12..15, hi 16..27, aux 28..31.
struct PrimRef {
  float lo[3];
  uint32_t id;
  float hi[3];
  uint32_t aux;  // free for the builder (0 by default)

  Box3f box() const { return {{lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}}; }
  // The binning centroid is the centre of the box (not the triangle's centroid): for clipped
  // references (spatial splits) only the box is known. lo/2 + hi/2 cannot overflow.
  float center(int axis) const { return 0.5f * lo[axis] + 0.5f * hi[axis]; }
  static PrimRef make(const Box3f& b, uint32_t id) {
    return {{b.lo.x, b.lo.y, b.lo.z}, id, {b.hi.x, b.hi.y, b.hi.z}, 0u};
  }
};
static_assert(sizeof(PrimRef) == 32);

// lo / hi of a reference as vectors: one unaligned 16-byte load each, lane 3 (id / aux, which as
// floats may be denormal and slow) cleared to +0.
inline V4 load_masked(const float* p) {
  I4 v;
  std::memcpy(&v, p, sizeof v);
  return reinterpret_cast<V4>(v & I4{-1, -1, -1, 0});
}
inline V4 ref_lo(const PrimRef& r) { return load_masked(r.lo); }
inline V4 ref_hi(const PrimRef& r) { return load_masked(r.hi); }
inline VBox ref_box(const PrimRef& r) { return {ref_lo(r), ref_hi(r)}; }
// The centre of the box in all lanes, computed like PrimRef::center.
inline V4 ref_center(const PrimRef& r) { return ref_lo(r) * splat(0.5f) + ref_hi(r) * splat(0.5f); }

// Maps a reference's box centre to a bin on each axis. An axis whose centroid extent is zero
// (or so small that bins / extent overflows) is not binned. The map depends only on the
// centroid bounds, so it is scale-covariant up to float rounding. bins3() is the one place that
// computes a bin (binning and partition agree bit for bit).
struct CentroidMap {
  V4 origin = splat(0.f);
  V4 scale = splat(0.f);  // 0 on unusable axes: everything in bin 0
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
  // Bins of p on the three axes (lane 3 is 0). f >= 0 up to rounding (truncation sends -0.x to
  // 0); the clamp catches f == bins at the top.
  I4 bins3(const PrimRef& p) const {
    const V4 f = (ref_center(p) - origin) * scale;
    I4 b = __builtin_convertvector(f, I4);
    const int top = int(bins) - 1;
    b = b < I4{top, top, top, top} ? b : I4{top, top, top, top};
    return b > I4{} ? b : I4{};
  }
  uint32_t bin(const PrimRef& p, int axis) const { return uint32_t(bins3(p)[axis]); }
};

// The bins of one node: for each axis, the box and count of the references in each bin.
// Trivially constructible on purpose: a node's bins live in its frame and only the bins in use
// are reset, so constructing them costs nothing.
struct ObjectBins {
  V4 lo[3][kMaxSahBins], hi[3][kMaxSahBins];
  uint32_t count[3][kMaxSahBins];
  uint32_t bins = 0;

  void reset(uint32_t bin_count) {
    bins = bin_count;
    for (int a = 0; a < 3; ++a)
      for (uint32_t i = 0; i < bins; ++i)
        lo[a][i] = splat(INFINITY), hi[a][i] = splat(-INFINITY), count[a][i] = 0;
  }
  void add(const PrimRef& p, const CentroidMap& map) {
    const I4 b = map.bins3(p);
    const V4 plo = ref_lo(p), phi = ref_hi(p);
    for (int a = 0; a < 3; ++a) {
      lo[a][b[a]] = vmin(lo[a][b[a]], plo);
      hi[a][b[a]] = vmax(hi[a][b[a]], phi);
      ++count[a][b[a]];
    }
  }
  void add_range(const PrimRef* refs, uint32_t n, const CentroidMap& map) {
    for (uint32_t i = 0; i < n; ++i) add(refs[i], map);
  }
  void merge(const ObjectBins& o) {
    for (int a = 0; a < 3; ++a)
      for (uint32_t i = 0; i < bins; ++i) {
        lo[a][i] = vmin(lo[a][i], o.lo[a][i]);
        hi[a][i] = vmax(hi[a][i], o.hi[a][i]);
        count[a][i] += o.count[a][i];
      }
  }
  VBox box(int axis, uint32_t i) const { return {lo[axis][i], hi[axis][i]}; }
};

// The cheapest object split found by the sweep. Bins [0, pos) of `axis` go to the lower child
// (child[0]), bins [pos, bins) to the upper one. `cost` is C_int·(A_L·N_L + A_R·N_R), the SAH
// split cost times A(node) without the C_trav·A(node) term, so that a zero-area node never
// divides by zero. lower_box / upper_box are the children's boxes (unions of their bins).
struct ObjectSplit {
  int axis = -1;  // -1: no split (no usable axis)
  uint32_t pos = 0;
  uint32_t left_count = 0;
  float cost = INFINITY;
  Box3f lower_box, upper_box;
  bool valid() const { return axis >= 0; }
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
    VBox acc;
    uint32_t count = 0;
    for (uint32_t i = b.bins; i-- > 1;) {
      acc.extend(b.box(a, i));
      count += b.count[a][i];
      right_area[i] = count ? acc.nonempty_area() : 0.f;
      right_count[i] = count;
    }
    acc = VBox{};
    count = 0;
    for (uint32_t pos = 1; pos < b.bins; ++pos) {
      acc.extend(b.box(a, pos - 1));
      count += b.count[a][pos - 1];
      if (count == 0 || right_count[pos] == 0) continue;
      const float cost = costs.intersection * (acc.nonempty_area() * float(count) +
                                               right_area[pos] * float(right_count[pos]));
      if (cost < best.cost) best.axis = a, best.pos = pos, best.left_count = count, best.cost = cost;
    }
  }
  if (best.valid()) {
    VBox lower, upper;
    for (uint32_t i = 0; i < b.bins; ++i)
      if (b.count[best.axis][i]) (i < best.pos ? lower : upper).extend(b.box(best.axis, i));
    best.lower_box = lower.box(), best.upper_box = upper.box();
  }
  return best;
}

}  // namespace raycode
