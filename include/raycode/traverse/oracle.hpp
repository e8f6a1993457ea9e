#pragma once
// The oracle (docs/metrics.md): the nodes whose box the segment [tmin, t_hit] meets, together with
// all their ancestors (a node counts only if its parent's box is met too). Any correct
// closest-hit traversal must test at least these boxes.
#include <cstdint>

#include "raycode/core/dcheck.hpp"
#include "raycode/geom/slab.hpp"
#include "raycode/layout/bvh32.hpp"
#include "raycode/layout/limits.hpp"

namespace raycode {

RAYCODE_HD inline uint32_t oracle_count(const Bvh32View bvh, const BoxRay& ray, float tmin,
                                        float t_hit) {
  if (bvh.node_count == 0) return 0;
  if (!intersect_box(bvh.nodes[0].box, ray, tmin, t_hit).hit) return 0;
  uint32_t stack[kMaxDepth];
  uint32_t sp = 0, cur = 0, count = 1;
  for (;;) {
    RAYCODE_DCHECK(cur < bvh.node_count);
    const Bvh32Node& n = bvh.nodes[cur];
    if (!n.is_leaf()) {
      const uint32_t c = n.index;
      RAYCODE_DCHECK(uint64_t(c) + 1 < bvh.node_count);
      const bool h0 = intersect_box(bvh.nodes[c].box, ray, tmin, t_hit).hit;
      const bool h1 = intersect_box(bvh.nodes[c + 1].box, ray, tmin, t_hit).hit;
      count += uint32_t(h0) + uint32_t(h1);
      if (h0 && h1) {
        RAYCODE_DCHECK(sp < kMaxDepth);
        stack[sp++] = c + 1;
        cur = c;
        continue;
      }
      if (h0 || h1) {
        cur = h0 ? c : c + 1;
        continue;
      }
    }
    if (sp == 0) return count;
    cur = stack[--sp];
  }
}

}  // namespace raycode
