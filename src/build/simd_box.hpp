#pragma once
// The one SIMD box type of the builders: four-lane float vectors (GCC / Clang vector extensions,
// so SSE or AVX on x86, NEON on ARM, scalar code elsewhere) and a box of two of them. Lane 3 is
// unused and kept 0 or ±inf consistently; all box math runs on lanes 0..2. Host only, private
// to the builders: its layout depends on nothing but the compiler, and it never crosses the
// public API.
#include <cstdint>
#if defined(__SSE__)
#include <immintrin.h>
#endif

#include "raycode/core/box.hpp"

namespace raycode {

typedef float V4 __attribute__((vector_size(16)));
typedef int32_t I4 __attribute__((vector_size(16)));

inline V4 v4(float x, float y, float z) { return V4{x, y, z, 0.f}; }
inline V4 v4(Vec3f p) { return V4{p.x, p.y, p.z, 0.f}; }
inline V4 splat(float x) { return V4{x, x, x, x}; }
// Lane-wise a < b ? a : b (the operand order of SSE's minps / maxps: on a tie, such as +0 and
// -0, the second operand wins). Every builder uses these, so boxes agree bit for bit whichever
// builder made them.
// On x86 they are the instructions themselves: written as selects, the compiler may fuse them
// with a neighbouring mask into a compare and a masked move, a longer dependency chain.
inline V4 vmin(V4 a, V4 b) {
#if defined(__SSE__)
  return _mm_min_ps(a, b);
#else
  return a < b ? a : b;
#endif
}
inline V4 vmax(V4 a, V4 b) {
#if defined(__SSE__)
  return _mm_max_ps(a, b);
#else
  return a > b ? a : b;
#endif
}
inline V4 load3(const float* p) { return V4{p[0], p[1], p[2], 0.f}; }

// An axis-aligned box as two vectors; empty = (+inf, -inf).
struct VBox {
  V4 lo = splat(INFINITY), hi = splat(-INFINITY);

  void extend(V4 p) { lo = vmin(lo, p), hi = vmax(hi, p); }
  void extend(const VBox& b) { lo = vmin(lo, b.lo), hi = vmax(hi, b.hi); }
  // Any of lanes 0..2 with !(lo <= hi), in one vector compare: reading the lanes one by one goes
  // through memory and stalls on the store of the vector.
  bool is_empty() const {
    const I4 bad = ~(lo <= hi);
    return (bad[0] | bad[1] | bad[2]) != 0;
  }
  // Surface area; 0 for an empty box (so that empty bins never make NaNs). The three products
  // are one vector multiply, so they are rounded before the sum: the compiler cannot contract
  // them into fused multiply-adds differently at different call sites, and every builder gets
  // the same area for the same box.
  float area() const { return is_empty() ? 0.f : nonempty_area(); }
  // The area of a box known to be non-empty (the hot loops know it from their counts).
  float nonempty_area() const {
    const V4 e = hi - lo;
    const V4 m = e * __builtin_shufflevector(e, e, 1, 2, 0, 3);
    return 2.f * (m[0] + m[1] + m[2]);
  }
  Box3f box() const { return {{lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}}; }
  static VBox of(const Box3f& b) { return {v4(b.lo), v4(b.hi)}; }
};

}  // namespace raycode
