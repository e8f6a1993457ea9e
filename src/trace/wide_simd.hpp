#pragma once
// The SIMD forms of the wide traversals' operations (traverse/wide_ops.hpp says what each
// computes): AVX2 where the translation unit is compiled with it, with the AVX-512 (VL)
// compares into mask registers where it is compiled with those. Each lane does exactly the
// scalar form's arithmetic in the same order (no FMA: -ffp-contract=off), so every form gives
// the same bits. Included only by the per-ISA translation units (wide_kernels.hpp); everything
// is in an unnamed namespace, so each unit's copy is its own (no inline function compiled for one
// ISA can be chosen by the linker for another).
#if !defined(__AVX2__)
#error "wide_simd.hpp needs a translation unit compiled with AVX2"
#endif
#include <immintrin.h>

#include <cstdint>

#include "raycode/core/bits.hpp"
#include "raycode/geom/slab.hpp"
#include "raycode/geom/watertight.hpp"
#include "raycode/layout/wide_node.hpp"
#include "raycode/traverse/wide_ops.hpp"

namespace raycode {
namespace {

// The vector of N floats and its operations: 8 lanes in AVX registers, 4 in SSE ones.
template <uint32_t N>
struct Lanes;

template <>
struct Lanes<8> {
  using F = __m256;
  using I = __m256i;
  static RAYCODE_FORCEINLINE F load(const float* p) { return _mm256_load_ps(p); }
  static RAYCODE_FORCEINLINE void store(float* p, F a) { _mm256_storeu_ps(p, a); }
  static RAYCODE_FORCEINLINE F set1(float a) { return _mm256_set1_ps(a); }
  static RAYCODE_FORCEINLINE F sub(F a, F b) { return _mm256_sub_ps(a, b); }
  static RAYCODE_FORCEINLINE F mul(F a, F b) { return _mm256_mul_ps(a, b); }
  static RAYCODE_FORCEINLINE F max(F a, F b) { return _mm256_max_ps(a, b); }
  static RAYCODE_FORCEINLINE F min(F a, F b) { return _mm256_min_ps(a, b); }
  // The 3-bit slot indices of an order word, one per lane.
  static RAYCODE_FORCEINLINE I slots(uint32_t order) {
    return _mm256_and_si256(_mm256_srlv_epi32(_mm256_set1_epi32(int(order)),
                                              _mm256_setr_epi32(0, 3, 6, 9, 12, 15, 18, 21)),
                            _mm256_set1_epi32(7));
  }
  static RAYCODE_FORCEINLINE F permute(F a, I slot) { return _mm256_permutevar8x32_ps(a, slot); }
  static RAYCODE_FORCEINLINE uint32_t le_bits(F a, F b) {
#if defined(__AVX512F__) && defined(__AVX512VL__)
    return _mm256_cmp_ps_mask(a, b, _CMP_LE_OQ);
#else
    return uint32_t(_mm256_movemask_ps(_mm256_cmp_ps(a, b, _CMP_LE_OQ)));
#endif
  }
};

template <>
struct Lanes<4> {
  using F = __m128;
  using I = __m128i;
  static RAYCODE_FORCEINLINE F load(const float* p) { return _mm_load_ps(p); }
  static RAYCODE_FORCEINLINE void store(float* p, F a) { _mm_storeu_ps(p, a); }
  static RAYCODE_FORCEINLINE F set1(float a) { return _mm_set1_ps(a); }
  static RAYCODE_FORCEINLINE F sub(F a, F b) { return _mm_sub_ps(a, b); }
  static RAYCODE_FORCEINLINE F mul(F a, F b) { return _mm_mul_ps(a, b); }
  static RAYCODE_FORCEINLINE F max(F a, F b) { return _mm_max_ps(a, b); }
  static RAYCODE_FORCEINLINE F min(F a, F b) { return _mm_min_ps(a, b); }
  // The 2-bit slot indices of an order word, one per lane.
  static RAYCODE_FORCEINLINE I slots(uint32_t order) {
    return _mm_and_si128(_mm_srlv_epi32(_mm_set1_epi32(int(order)), _mm_setr_epi32(0, 2, 4, 6)),
                         _mm_set1_epi32(3));
  }
  static RAYCODE_FORCEINLINE F permute(F a, I slot) { return _mm_permutevar_ps(a, slot); }
  static RAYCODE_FORCEINLINE uint32_t le_bits(F a, F b) {
#if defined(__AVX512F__) && defined(__AVX512VL__)
    return _mm_cmp_ps_mask(a, b, _CMP_LE_OQ);
#else
    return uint32_t(_mm_movemask_ps(_mm_cmp_ps(a, b, _CMP_LE_OQ)));
#endif
  }
};

// max_f(a, b) = b > a ? b : a and min_f(a, b) = b < a ? b : a (core/vec.hpp) are maxps(b, a) and
// minps(b, a): those return their second operand when the first is not greater (smaller), NaN
// included, as max_f and min_f keep a.
template <uint32_t N>
struct SimdWideBoxes {
  using L = Lanes<N>;
  typename L::F ox, oy, oz, ix, iy, iz, far_scale;
  uint32_t code;
  WidePlanes planes;

  explicit SimdWideBoxes(const BoxRay& r)
      : ox(L::set1(r.org.x)),
        oy(L::set1(r.org.y)),
        oz(L::set1(r.org.z)),
        ix(L::set1(r.inv_dir.x)),
        iy(L::set1(r.inv_dir.y)),
        iz(L::set1(r.inv_dir.z)),
        far_scale(L::set1(kSlabFarScale)),
        code(r.code),
        planes(wide_planes(r.code)) {}

  RAYCODE_FORCEINLINE void slabs(const WideNode<N>& n, float tmin, float tmax, typename L::F& tn,
                                 typename L::F& tf) const {
    const auto plane = [&](uint32_t row, typename L::F o, typename L::F inv) {
      return L::mul(L::sub(L::load(n.bounds[row]), o), inv);
    };
    const typename L::F tnx = plane(planes.near_x, ox, ix), tny = plane(planes.near_y, oy, iy),
                        tnz = plane(planes.near_z, oz, iz);
    const typename L::F tfx = plane(planes.far_x, ox, ix), tfy = plane(planes.far_y, oy, iy),
                        tfz = plane(planes.far_z, oz, iz);
    tn = L::max(tnz, L::max(tny, L::max(tnx, L::set1(tmin))));
    tf = L::mul(L::min(tfz, L::min(tfy, L::min(tfx, L::set1(tmax)))), far_scale);
  }

  RAYCODE_FORCEINLINE uint32_t intersect(const WideNode<N>& n, float tmin, float tmax,
                                         float* tnear) const {
    typename L::F tn, tf;
    slabs(n, tmin, tmax, tn, tf);
    L::store(tnear, tn);
    return L::le_bits(tn, tf);
  }

  RAYCODE_FORCEINLINE uint32_t intersect_ordered(const WideNode<N>& n, float tmin, float tmax,
                                                 float* tnear) const {
    typename L::F tn, tf;
    slabs(n, tmin, tmax, tn, tf);
    const typename L::I slot = L::slots(n.order_word(code));
    tn = L::permute(tn, slot);
    tf = L::permute(tf, slot);
    L::store(tnear, tn);
    return L::le_bits(tn, tf);
  }
};

// cross_triangle on four lanes: the sheared 2D edge functions in float, then, for a block with a
// lane inside, the ray-plane distance in double, each with cross_triangle's operations in its
// order. A lane with an edge function of exactly zero takes cross_triangle's double-precision
// fallback, so it is computed by cross_triangle itself.
struct SimdWideTriangles {
  __m128 okx, oky, okz, sx, sy;
  uint32_t kx, ky, kz;
  double org[3], dir[3];
  WatertightRay ray;

  explicit SimdWideTriangles(const WatertightRay& r)
      : okx(_mm_set1_ps(r.org[r.kx])),
        oky(_mm_set1_ps(r.org[r.ky])),
        okz(_mm_set1_ps(r.org[r.kz])),
        sx(_mm_set1_ps(r.sx)),
        sy(_mm_set1_ps(r.sy)),
        kx(uint32_t(r.kx)),
        ky(uint32_t(r.ky)),
        kz(uint32_t(r.kz)),
        org{r.org.x, r.org.y, r.org.z},
        dir{r.dir.x, r.dir.y, r.dir.z},
        ray(r) {}

  // plane_distance on four lanes.
  RAYCODE_FORCEINLINE __m256d plane_distance4(const WideTriangles4& b) const {
    __m256d v[9];
    for (uint32_t i = 0; i < 9; ++i) v[i] = _mm256_cvtps_pd(_mm_load_ps(b.v[i]));
    const __m256d e1x = _mm256_sub_pd(v[3], v[0]), e1y = _mm256_sub_pd(v[4], v[1]),
                  e1z = _mm256_sub_pd(v[5], v[2]);
    const __m256d e2x = _mm256_sub_pd(v[6], v[0]), e2y = _mm256_sub_pd(v[7], v[1]),
                  e2z = _mm256_sub_pd(v[8], v[2]);
    const __m256d nx = _mm256_sub_pd(_mm256_mul_pd(e1y, e2z), _mm256_mul_pd(e1z, e2y));
    const __m256d ny = _mm256_sub_pd(_mm256_mul_pd(e1z, e2x), _mm256_mul_pd(e1x, e2z));
    const __m256d nz = _mm256_sub_pd(_mm256_mul_pd(e1x, e2y), _mm256_mul_pd(e1y, e2x));
    const __m256d px = _mm256_sub_pd(v[0], _mm256_set1_pd(org[0]));
    const __m256d py = _mm256_sub_pd(v[1], _mm256_set1_pd(org[1]));
    const __m256d pz = _mm256_sub_pd(v[2], _mm256_set1_pd(org[2]));
    const __m256d num = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(nx, px), _mm256_mul_pd(ny, py)),
                                      _mm256_mul_pd(nz, pz));
    const __m256d den = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(nx, _mm256_set1_pd(dir[0])),
                                                    _mm256_mul_pd(ny, _mm256_set1_pd(dir[1]))),
                                      _mm256_mul_pd(nz, _mm256_set1_pd(dir[2])));
    return _mm256_div_pd(num, den);
  }

  RAYCODE_FORCEINLINE uint32_t cross(const WideTriangles4& b, float tmin, float tmax,
                                     WideCrossings& c) const {
    // Vertex i relative to the origin, then sheared: ax = a[kx] − sx·a[kz], ay = a[ky] − sy·a[kz].
    __m128 x[3], y[3];
    for (uint32_t i = 0; i < 3; ++i) {
      const __m128 vx = _mm_sub_ps(_mm_load_ps(b.v[3 * i + kx]), okx);
      const __m128 vy = _mm_sub_ps(_mm_load_ps(b.v[3 * i + ky]), oky);
      const __m128 vz = _mm_sub_ps(_mm_load_ps(b.v[3 * i + kz]), okz);
      x[i] = _mm_sub_ps(vx, _mm_mul_ps(sx, vz));
      y[i] = _mm_sub_ps(vy, _mm_mul_ps(sy, vz));
    }
    // u = cx·by − cy·bx, v = ax·cy − ay·cx, w = bx·ay − by·ax (a, b, c = vertices 0, 1, 2).
    const __m128 u = _mm_sub_ps(_mm_mul_ps(x[2], y[1]), _mm_mul_ps(y[2], x[1]));
    const __m128 v = _mm_sub_ps(_mm_mul_ps(x[0], y[2]), _mm_mul_ps(y[0], x[2]));
    const __m128 w = _mm_sub_ps(_mm_mul_ps(x[1], y[0]), _mm_mul_ps(y[1], x[0]));
    const __m128 zero = _mm_setzero_ps();
    const __m128 any_zero =
        _mm_or_ps(_mm_or_ps(_mm_cmpeq_ps(u, zero), _mm_cmpeq_ps(v, zero)), _mm_cmpeq_ps(w, zero));
    const __m128 any_neg =
        _mm_or_ps(_mm_or_ps(_mm_cmplt_ps(u, zero), _mm_cmplt_ps(v, zero)), _mm_cmplt_ps(w, zero));
    const __m128 any_pos =
        _mm_or_ps(_mm_or_ps(_mm_cmpgt_ps(u, zero), _mm_cmpgt_ps(v, zero)), _mm_cmpgt_ps(w, zero));
    // det = u + v + w; a lane crosses when no edge function is negative while another is
    // positive (both windings) and det != 0 (C++'s !=: true for NaN, as in cross_triangle).
    const __m128 det = _mm_add_ps(_mm_add_ps(u, v), w);
    const __m128 crosses = _mm_andnot_ps(_mm_and_ps(any_neg, any_pos), _mm_cmpneq_ps(det, zero));
    const uint32_t used =
        uint32_t(_mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(
            _mm_load_si128(reinterpret_cast<const __m128i*>(b.prim)), _mm_set1_epi32(-1))))) ^
        0xFu;
    const uint32_t exact = uint32_t(_mm_movemask_ps(any_zero)) & used;
    uint32_t lanes = uint32_t(_mm_movemask_ps(crosses)) & used & ~exact;
    if (lanes != 0) {
      const __m256d t = plane_distance4(b);
      const __m256d in = _mm256_and_pd(_mm256_cmp_pd(t, _mm256_set1_pd(tmin), _CMP_GE_OQ),
                                       _mm256_cmp_pd(t, _mm256_set1_pd(tmax), _CMP_LE_OQ));
      lanes &= uint32_t(_mm256_movemask_pd(in));
      _mm256_storeu_pd(c.t, t);
      _mm_storeu_ps(c.v, v);
      _mm_storeu_ps(c.w, w);
      _mm_storeu_ps(c.det, det);
    }
    for (uint32_t e = exact; e != 0; e &= e - 1)
      lanes |= cross_lane(b, lowest_bit(e), ray, tmin, tmax, c);
    return lanes;
  }
};

struct SimdWideOps {
  template <uint32_t N>
  using Boxes = SimdWideBoxes<N>;
  using Triangles = SimdWideTriangles;
};

}  // namespace
}  // namespace raycode
