#pragma once
// "wide4-stack" and "wide8-stack": the reference traversal of the wide layouts
// (layout/wide_node.hpp), as the production CPU tracers do it (Wald et al., "Embree: a kernel
// framework for efficient CPU ray tracing", SIGGRAPH 2014): all child boxes of a node tested at
// once, the nearest child entered, the others pushed farthest first with their entry distances,
// so that a pop skips an entry starting beyond the closest hit found since.
#include <cstdint>

#include "raycode/core/bits.hpp"
#include "raycode/core/dcheck.hpp"
#include "raycode/geom/slab.hpp"
#include "raycode/layout/limits.hpp"
#include "raycode/layout/wide_node.hpp"
#include "raycode/traverse/recording.hpp"
#include "raycode/traverse/tags.hpp"

namespace raycode {

// The counting build's box tests of node k: one per non-empty slot s, recorded (Recording) as
// k × 8 + s.
template <uint32_t N, class CountKind>
RAYCODE_HD RAYCODE_FORCEINLINE void count_wide_box_tests(const WideNode<N>& n, uint32_t k,
                                                         const BoxRay& ray, float tmin, float tmax,
                                                         Counters<CountKind>& ctr) {
  if constexpr (!is_plain<CountKind>) {
    for (uint32_t s = 0; s < n.child_count; ++s) {
      ctr.box_test(n.box(s), ray, tmin, tmax);
      record_box_test(ctr, k * 8 + s);
    }
  }
}

// A pushed child (node index or leaf word) and its entry distance.
struct WideStackEntry {
  uint32_t word;
  float tnear;
};
// Per-ray state besides the current node: the stack of N − 1 entries per level, and its pointer.
template <uint32_t N>
inline constexpr uint32_t kWideStackStateBytes =
    uint32_t(kMaxDepth * (N - 1) * sizeof(WideStackEntry) + sizeof(uint32_t));

// node_visits: nodes whose child boxes were tested (the root and every inner child entered);
// box_tests: the non-empty slots of each. The stack holds at most N − 1 entries per level.
template <uint32_t N, class HitKind, class CountKind, class Boxes, class LeafFn>
RAYCODE_HD void traverse_wide_stack(const WideView<N> v, const Boxes& boxes, const BoxRay& ray,
                                    float tmin, float& tmax, LeafFn&& leaf,
                                    Counters<CountKind>& ctr) {
  if (v.node_count == 0) return;
  using Entry = WideStackEntry;
  Entry stack[kMaxDepth * (N - 1)];
  uint32_t sp = 0;
  uint32_t word = 0;  // the root: an inner node
  for (;;) {
    if (!wide_is_leaf(word)) {
      RAYCODE_DCHECK(word < v.node_count);
      const WideNode<N>& n = v.nodes[word];
      ctr.node_visit();
      record_fetch(ctr, word);
      count_wide_box_tests(n, word, ray, tmin, tmax, ctr);
      float tn[N];
      uint32_t hits = boxes.intersect(n, tmin, tmax, tn);
      if (hits != 0) {
        const uint32_t s0 = lowest_bit(hits);
        hits &= hits - 1;
        if (hits == 0) {  // one child: no ordering, no stack
          word = n.child[s0];
          continue;
        }
        if constexpr (is_any_hit<HitKind>) {
          // Any hit ends the walk and tmax never shrinks before it, so the order is only a guess
          // at which child holds an occluder: slot order, which costs no sort (Embree's
          // occlusion traversal does not sort either).
          word = n.child[s0];
          for (; hits != 0; hits &= hits - 1) {
            const uint32_t s = lowest_bit(hits);
            RAYCODE_DCHECK(sp < kMaxDepth * (N - 1));
            stack[sp++] = {n.child[s], tn[s]};
            record_push(ctr);
          }
          continue;
        }
        // Several: sorted nearest first (insertion sort of at most N; ties keep slot order).
        Entry e[N];
        uint32_t k = 0;
        e[k++] = {n.child[s0], tn[s0]};
        for (; hits != 0; hits &= hits - 1) {
          const uint32_t s = lowest_bit(hits);
          Entry x{n.child[s], tn[s]};
          uint32_t i = k++;
          for (; i > 0 && e[i - 1].tnear > x.tnear; --i) e[i] = e[i - 1];
          e[i] = x;
        }
        for (uint32_t i = k; i-- > 1;) {
          RAYCODE_DCHECK(sp < kMaxDepth * (N - 1));
          stack[sp++] = e[i];
          record_push(ctr);
        }
        word = e[0].word;
        continue;
      }
    } else if (leaf(wide_leaf_first(word), wide_leaf_count(word), tmax) && is_any_hit<HitKind>) {
      return;
    }
    // Pop, skipping entries that start beyond the closest hit found since they were pushed.
    for (;;) {
      if (sp == 0) return;
      const Entry e = stack[--sp];
      record_pop(ctr);
      if (entry_within(e.tnear, tmax)) {
        word = e.word;
        break;
      }
    }
  }
}

}  // namespace raycode
