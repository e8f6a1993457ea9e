#pragma once
// "closest-wide4" and "closest-wide8": closest-stack over the wide layouts (layout/wide_node.hpp),
// as wide4-stack / wide8-stack are stack-dist over them: at a node every child box gets its
// point–box distance, the nearest kept child is entered and the other kept ones pushed farthest
// first with their distances, each skipped on pop once the radius has shrunk below it.
#include <cstdint>

#include "raycode/core/dcheck.hpp"
#include "raycode/geom/closest_point.hpp"
#include "raycode/layout/limits.hpp"
#include "raycode/layout/wide_node.hpp"
#include "raycode/traverse/closest_stack.hpp"
#include "raycode/traverse/tags.hpp"

namespace raycode {

// A pushed child word and its squared distance.
struct ClosestWideEntry {
  uint32_t word;
  float d2;
};
// Per-query state besides the current node: N − 1 entries per level, and the pointer.
template <uint32_t N>
inline constexpr uint32_t kClosestWideStateBytes =
    uint32_t(kMaxDepth*(N - 1) * sizeof(ClosestWideEntry) + sizeof(uint32_t));

// node_visits: inner nodes whose child boxes were measured; box_tests: their non-empty slots
// (box_beyond: those beyond the radius). The root is an inner node (wide_layout.hpp).
template <uint32_t N, class CountKind, class LeafFn>
RAYCODE_HD void traverse_closest_wide(const WideView<N> v, Vec3f p, float& best_d2, LeafFn&& leaf,
                                      Counters<CountKind>& ctr) {
  if (v.node_count == 0) return;
  ClosestWideEntry stack[kMaxDepth * (N - 1)];
  uint32_t sp = 0;
  uint32_t word = 0;
  for (;;) {
    if (!wide_is_leaf(word)) {
      RAYCODE_DCHECK(word < v.node_count);
      const WideNode<N>& n = v.nodes[word];
      ctr.node_visit();
      // The kept children, nearest first (insertion; ties keep slot order).
      ClosestWideEntry kept[N];
      uint32_t k = 0;
      for (uint32_t s = 0; s < n.child_count; ++s) {
        const float d2 = box_distance_sq(n.box(s), p);
        const bool in = within_radius(d2, best_d2);
        ctr.point_box_test(!in);
        if (!in) continue;
        uint32_t at = k++;
        for (; at > 0 && kept[at - 1].d2 > d2; --at) kept[at] = kept[at - 1];
        kept[at] = {n.child[s], d2};
      }
      if (k > 0) {
        RAYCODE_DCHECK(sp + k - 1 <= kMaxDepth * (N - 1));
        for (uint32_t i = k - 1; i > 0; --i) stack[sp++] = kept[i];
        word = kept[0].word;
        continue;
      }
    } else {
      leaf(wide_leaf_first(word), wide_leaf_count(word), best_d2);
    }
    for (;;) {
      if (sp == 0) return;
      const ClosestWideEntry e = stack[--sp];
      if (within_radius(e.d2, best_d2)) {
        word = e.word;
        break;
      }
    }
  }
}

}  // namespace raycode
