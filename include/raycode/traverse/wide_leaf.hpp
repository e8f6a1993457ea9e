#pragma once
// The leaf callback of the wide traversals: intersects a leaf's blocks of four triangles
// (layout/wide_node.hpp): the crossings of a block's four lanes at once (Ops::Triangles,
// traverse/wide_ops.hpp), then hit_within on each in lane order as tmax shrinks, so that its hits
// are exactly those of TriangleLeaf on the same references.
#include <cstdint>

#include "raycode/core/bits.hpp"
#include "raycode/core/dcheck.hpp"
#include "raycode/geom/ray.hpp"
#include "raycode/geom/watertight.hpp"
#include "raycode/layout/wide_node.hpp"
#include "raycode/traverse/tags.hpp"
#include "raycode/traverse/triangle_leaf.hpp"
#include "raycode/traverse/wide_ops.hpp"

namespace raycode {

template <class HitKind, class CountKind, class Triangles>
struct WideTriangleLeaf {
  const WideTriangles4* blocks;
  uint32_t block_count;
  Triangles lanes;  // the per-ray crossing test of four lanes
  float tmin;
  Hit* hit;
  Counters<CountKind>* ctr;

  // Intersects blocks [first, first + count) within [tmin, tmax]; shrinks tmax to every closer
  // hit; returns whether one was found (any-hit returns at the first). tri_tests counts the used
  // lanes tested.
  RAYCODE_HD bool operator()(uint32_t first, uint32_t count, float& tmax) const {
    RAYCODE_DCHECK(uint64_t(first) + count <= block_count);
    bool found = false;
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
        if (!take_hit(hit_within(x.lane(lane), tmin, tmax), block.prim[lane], tmax, hit))
          continue;
        found = true;
        if (is_any_hit<HitKind>) return true;
      }
    }
    return found;
  }
};

}  // namespace raycode
