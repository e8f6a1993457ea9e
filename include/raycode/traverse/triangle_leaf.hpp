#pragma once
// The leaf callback the tracers hand to every traversal: intersects a leaf's references.
#include <cstdint>

#include "raycode/core/dcheck.hpp"
#include "raycode/geom/ray.hpp"
#include "raycode/geom/watertight.hpp"
#include "raycode/traverse/tags.hpp"

namespace raycode {

// Keeps a triangle test's hit of prim, when it is one: tmax shrinks to its t and *hit holds it.
// Returns whether it was a hit.
RAYCODE_HD RAYCODE_FORCEINLINE bool take_hit(const TriangleHit& h, uint32_t prim, float& tmax,
                                             Hit* hit) {
  if (!h.hit) return false;
  tmax = h.t;
  *hit = {h.t, prim, h.u, h.v};
  return true;
}

template <class HitKind, class CountKind>
struct TriangleLeaf {
  const Triangle* tris;   // triangle of each reference
  const uint32_t* prims;  // prim id of each reference (nullptr: the reference is the prim id)
  uint32_t ref_count;     // entries of tris (and prims)
  WatertightRay ray;
  float tmin;
  Hit* hit;
  Counters<CountKind>* ctr;

  // Intersects references [first, first + count) within [tmin, tmax]; shrinks tmax to every
  // closer hit; returns whether one was found (any-hit returns at the first).
  RAYCODE_HD bool operator()(uint32_t first, uint32_t count, float& tmax) const {
    RAYCODE_DCHECK(uint64_t(first) + count <= ref_count);
    bool found = false;
    for (uint32_t i = first; i < first + count; ++i) {
      ctr->tri_test();
      if (!take_hit(intersect_triangle(tris[i], ray, tmin, tmax), prims ? prims[i] : i, tmax, hit))
        continue;
      found = true;
      if (is_any_hit<HitKind>) return true;
    }
    return found;
  }
};

}  // namespace raycode
