#pragma once
// The leaf callbacks of the all-hits queries: every triangle hit within [tmin, tmax] goes to a
// sink and tmax never shrinks, so the traversal visits every leaf whose box the segment meets.
// Sink: any type with add(const Hit&) (the CPU query keeps a per-ray buffer; a counting sink
// only counts). A triangle referenced from several leaves (SBVH) reaches the sink once per
// reference, each time with the same t (the watertight test depends on the triangle and the ray
// only): the caller dedupes.
#include <cstdint>

#include "raycode/core/bits.hpp"
#include "raycode/core/dcheck.hpp"
#include "raycode/geom/ray.hpp"
#include "raycode/geom/watertight.hpp"
#include "raycode/layout/wide_node.hpp"
#include "raycode/traverse/tags.hpp"
#include "raycode/traverse/wide_ops.hpp"

namespace raycode {

// Over the per-reference triangles (the binary layouts).
template <class CountKind, class Sink>
struct AllHitsLeaf {
  const Triangle* tris;   // triangle of each reference
  const uint32_t* prims;  // prim id of each reference
  uint32_t ref_count;
  WatertightRay ray;
  float tmin;
  Sink* sink;
  Counters<CountKind>* ctr;

  // Returns false: no hit ends or shortens the walk.
  RAYCODE_HD bool operator()(uint32_t first, uint32_t count, float& tmax) const {
    RAYCODE_DCHECK(uint64_t(first) + count <= ref_count);
    for (uint32_t i = first; i < first + count; ++i) {
      ctr->tri_test();
      const TriangleHit h = intersect_triangle(tris[i], ray, tmin, tmax);
      if (h.hit) sink->add(Hit{h.t, prims[i], h.u, h.v});
    }
    return false;
  }
};

// Over the wide layouts' leaf blocks: Triangles is the lane crossing test of the wide tracer
// (traverse/wide_ops.hpp), whose crossings are intersect_triangle's.
template <class CountKind, class Sink, class Triangles>
struct WideAllHitsLeaf {
  const WideTriangles4* blocks;
  uint32_t block_count;
  Triangles lanes;
  float tmin;
  Sink* sink;
  Counters<CountKind>* ctr;

  RAYCODE_HD bool operator()(uint32_t first, uint32_t count, float& tmax) const {
    RAYCODE_DCHECK(uint64_t(first) + count <= block_count);
    for (uint32_t b = first; b < first + count; ++b) {
      const WideTriangles4& block = blocks[b];
      if constexpr (!is_plain<CountKind>) {
        uint32_t used = 0;
        for (uint32_t lane = 0; lane < 4; ++lane) used += block.prim[lane] != kWideNoPrim;
        ctr->tri_test(used);
      }
      WideCrossings x;
      for (uint32_t c = lanes.cross(block, tmin, tmax, x); c != 0; c &= c - 1) {
        const uint32_t lane = lowest_bit(c);
        const TriangleHit h = hit_within(x.lane(lane), tmin, tmax);
        if (h.hit) sink->add(Hit{h.t, block.prim[lane], h.u, h.v});
      }
    }
    return false;
  }
};

}  // namespace raycode
