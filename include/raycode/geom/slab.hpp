#pragma once
#include <cstdint>

#include "raycode/core/box.hpp"
#include "raycode/geom/ray.hpp"

namespace raycode {

// Per-ray data for box tests, computed once per ray.
struct BoxRay {
  Vec3f org;
  Vec3f inv_dir;  // 1/d: a zero component gives ±inf with the sign of the zero
  uint32_t code;  // ray code (octant) of the direction
  // Offsets of the near and far planes in a box read as float[6] (lo.xyz, hi.xyz): the near
  // plane of an axis is hi (3 + axis) where the direction is negative, else lo (axis).
  uint32_t near_x, near_y, near_z, far_x, far_y, far_z;
};

RAYCODE_HD inline BoxRay make_box_ray(const Ray& r) {
  const uint32_t c = ray_code(r.dir);
  const uint32_t nx = (c & 1u) ? 3u : 0u, ny = (c & 2u) ? 4u : 1u, nz = (c & 4u) ? 5u : 2u;
  return {r.org,
          {1.f / r.dir.x, 1.f / r.dir.y, 1.f / r.dir.z},
          c,
          nx,
          ny,
          nz,
          (nx + 3u) % 6u,
          (ny + 3u) % 6u,
          (nz + 3u) % 6u};
}

// Result of a slab test: the entry distance, and whether [tmin, tmax] meets the box.
struct SlabHit {
  float tnear;
  bool hit;
};

// 1 + 2γ(3), γ(n) = n·u/(1 − n·u), u = 2^-24: the far-distance scale of Ize (below).
inline constexpr float kSlabFarScale = 1.00000024f;

// Slab test (Kay–Kajiya) choosing near/far planes by the ray code, so no per-axis min/max.
// (lo - o) * inf is NaN only when the origin lies exactly on the plane and d = 0 along that
// axis; max_f/min_f then keep the running value, so such a slab imposes no constraint (the
// ray lies in the slab's boundary: conservative). A NaN ray hence never culls: callers reject
// invalid rays before traversal and triangle tests never report NaN hits.
// tfar is scaled by 1 + 2γ(3) (Ize, "Robust BVH Ray Traversal", JCGT 2013) so that rounding
// never misses a box the exact ray meets; a relative factor, independent of the scene's scale.
RAYCODE_HD RAYCODE_FORCEINLINE SlabHit intersect_box(const Box3f& b, const BoxRay& r, float tmin,
                                                     float tmax) {
  // Box3f is two Vec3f of three floats each, no padding: read it as float[6].
  const float* f = &b.lo.x;
  const float tnx = (f[r.near_x] - r.org.x) * r.inv_dir.x;
  const float tny = (f[r.near_y] - r.org.y) * r.inv_dir.y;
  const float tnz = (f[r.near_z] - r.org.z) * r.inv_dir.z;
  const float tfx = (f[r.far_x] - r.org.x) * r.inv_dir.x;
  const float tfy = (f[r.far_y] - r.org.y) * r.inv_dir.y;
  const float tfz = (f[r.far_z] - r.org.z) * r.inv_dir.z;
  const float tn = max_f(max_f(max_f(tmin, tnx), tny), tnz);
  const float tf = min_f(min_f(min_f(tmax, tfx), tfy), tfz) * kSlabFarScale;
  return {tn, tn <= tf};
}

// Why a box test came out as it did (docs/metrics.md): the segment [tmin, tmax] meets the box
// (Entered, exactly when intersect_box hits), or it does not because the ray's line passes beside
// the box (Beside: the slab intervals of the unbounded line do not overlap), because the box lies
// wholly before tmin (Behind: behind the origin), or because it starts past tmax (Beyond: past the
// closest hit found so far, or the ray's end).
enum class BoxOutcome : uint32_t { Entered, Beside, Behind, Beyond };

RAYCODE_HD inline BoxOutcome box_outcome(const Box3f& b, const BoxRay& r, float tmin, float tmax) {
  if (intersect_box(b, r, tmin, tmax).hit) return BoxOutcome::Entered;
  const SlabHit line = intersect_box(b, r, -INFINITY, INFINITY);
  if (!line.hit) return BoxOutcome::Beside;
  // The line meets the box in [line.tnear, tfar]; a segment missing it ends before or starts after.
  return line.tnear > tmax ? BoxOutcome::Beyond : BoxOutcome::Behind;
}

// Whether a box entered at tnear (from an earlier slab test) can still hold a hit closer than
// tmax; the same tolerance as intersect_box, so culling a deferred box agrees with testing it.
RAYCODE_HD RAYCODE_FORCEINLINE bool entry_within(float tnear, float tmax) {
  return tnear <= tmax * kSlabFarScale;
}

}  // namespace raycode
