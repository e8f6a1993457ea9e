#pragma once
// The leaf callback of the closest-point traversals: the nearest point of a leaf's references to
// the query point, kept when it is nearer than the best so far (ties: the smaller prim id, so
// that every traversal order and brute force give the same triangle).
#include <cstdint>

#include "raycode/core/dcheck.hpp"
#include "raycode/geom/closest_point.hpp"
#include "raycode/geom/ray.hpp"
#include "raycode/traverse/tags.hpp"

namespace raycode {

// The answer of a closest-point query: a miss (empty scene) is prim kInvalidPrim, d2 = +inf and
// point = +inf. u weights v1, v weights v2 (as Hit).
struct ClosestPoint {
  Vec3f point{INFINITY};
  uint32_t prim = kInvalidPrim;
  float u = 0.f, v = 0.f;
  float d2 = INFINITY;  // squared distance from the query point
  RAYCODE_HD constexpr bool is_hit() const { return prim != kInvalidPrim; }
};

template <class CountKind>
struct ClosestPointLeaf {
  const Triangle* tris;   // triangle of each reference
  const uint32_t* prims;  // prim id of each reference (nullptr: the reference is the prim id)
  uint32_t ref_count;     // entries of tris (and prims)
  Vec3f query;
  ClosestPoint* best;
  Counters<CountKind>* ctr;

  // Tests references [first, first + count); shrinks best_d2 (the traversal's radius², equal
  // to best->d2) to every nearer point; returns whether one was found.
  RAYCODE_HD bool operator()(uint32_t first, uint32_t count, float& best_d2) const {
    RAYCODE_DCHECK(uint64_t(first) + count <= ref_count);
    bool found = false;
    for (uint32_t i = first; i < first + count; ++i) {
      ctr->tri_test();
      const TrianglePoint tp = closest_point_on_triangle(query, tris[i]);
      const float d2 = distance_sq(tp.point, query);
      const uint32_t prim = prims ? prims[i] : i;
      if (d2 > best_d2 || (d2 == best_d2 && prim >= best->prim)) continue;
      *best = {tp.point, prim, tp.u, tp.v, d2};
      best_d2 = d2;
      found = true;
    }
    return found;
  }
};

}  // namespace raycode
