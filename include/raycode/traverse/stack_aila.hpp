#pragma once
// "gpu-stack-aila": the persistent while-while traversal of Aila & Laine, "Understanding the
// efficiency of ray traversal on GPUs" (HPG 2009), in the form of Aila, Laine & Karras,
// "Understanding the efficiency of ray traversal on GPUs — Kepler and Fermi addendum"
// (NVR-2012-02): the 64-byte node with both child boxes (layout/aila_node.hpp), a per-thread
// stack of child words behind a sentinel, the nearer child first, and speculative traversal:
// a lane that meets its first leaf postpones it and keeps descending until every lane of its
// warp holds a leaf, so that the warp runs the leaf loop together. Leaves go to raycode's leaf
// callback (TriangleLeaf), so only the traversal differs from the other methods.
// The warp's vote is a policy: WarpVote is the warp's own on the device and a lone lane's on the
// host (no speculation); NeverAllVote (host tests) speculates as far as a lane ever can.
#include <cstdint>

#include "raycode/core/dcheck.hpp"
#include "raycode/geom/slab.hpp"
#include "raycode/layout/aila_node.hpp"
#include "raycode/layout/limits.hpp"
#include "raycode/traverse/recording.hpp"
#include "raycode/traverse/tags.hpp"

namespace raycode {

// "Every lane still in the inner loop has postponed a leaf": on the device the vote of the
// active lanes (the break of the paper's inner while), on the host the lane's own value.
struct WarpVote {
  RAYCODE_HD RAYCODE_FORCEINLINE bool all(bool v) const {
#if defined(__CUDA_ARCH__)
    return __all_sync(__activemask(), v);
#else
    return v;
#endif
  }
};

// A warp whose other lanes never hold a leaf: the inner loop ends only at a second leaf or the
// end of the stack. The traversal must be exact under any vote; the host tests use both.
struct NeverAllVote {
  RAYCODE_HD RAYCODE_FORCEINLINE bool all(bool) const { return false; }
};

// Below every leaf word (negative) and above every inner index (kAilaMaxNodes): as unsigned,
// `word < kAilaSentinel` is "an inner node" (leaves wrap to the top half).
inline constexpr int32_t kAilaSentinel = 0x7FFFFFFF;

template <class CountKind>
RAYCODE_HD RAYCODE_FORCEINLINE int32_t aila_pop(const int32_t* stack, int32_t& sp,
                                                Counters<CountKind>& ctr) {
  RAYCODE_DCHECK(sp >= 0);
  record_pop(ctr);
  return stack[sp--];
}

// Per-ray state besides the current node word: kMaxDepth stack entries (the sentinel among
// them), the stack pointer and the postponed leaf word.
inline constexpr uint32_t kStackAilaStateBytes =
    uint32_t(kMaxDepth * sizeof(int32_t) + 2 * sizeof(int32_t));

// node_visits: inner nodes fetched (one 64-byte record each); box_tests: two per fetch.
// The stack holds the sentinel and at most one entry per inner level: kMaxDepth entries.
template <class HitKind, class CountKind, class LeafFn, class Vote = WarpVote>
RAYCODE_HD void traverse_stack_aila(const AilaView v, const BoxRay& ray, float tmin, float& tmax,
                                    LeafFn&& leaf, Counters<CountKind>& ctr, Vote vote = {}) {
  if (v.node_count == 0) return;
  int32_t stack[kMaxDepth];
  int32_t sp = 0;
  stack[0] = kAilaSentinel;
  record_push(ctr);
  int32_t node = 0;       // the next inner node, a leaf word, or the sentinel
  int32_t leaf_word = 0;  // < 0: a postponed leaf
  while (node != kAilaSentinel) {
    // Inner nodes until every lane of the warp has found a leaf.
    while (uint32_t(node) < uint32_t(kAilaSentinel)) {
      RAYCODE_DCHECK(uint32_t(node) < v.node_count);
      const AilaNode& n = v.nodes[node];
      ctr.node_visit();
      record_fetch(ctr, uint32_t(node));
      const Box3f b0 = n.box0(), b1 = n.box1();
      ctr.box_test(b0, ray, tmin, tmax);
      ctr.box_test(b1, ray, tmin, tmax);
      const SlabHit h0 = intersect_box(b0, ray, tmin, tmax);
      const SlabHit h1 = intersect_box(b1, ray, tmin, tmax);
      if (!h0.hit && !h1.hit) {
        node = aila_pop(stack, sp, ctr);
      } else {
        node = h0.hit ? n.child[0] : n.child[1];
        if (h0.hit && h1.hit) {
          // Both: the nearer now (ties: child 0, as stack-dist), the farther pushed.
          int32_t other = n.child[1];
          if (h1.tnear < h0.tnear) {
            other = node;
            node = n.child[1];
          }
          RAYCODE_DCHECK(sp + 1 < int32_t(kMaxDepth));
          stack[++sp] = other;
          record_push(ctr);
        }
      }
      // The first leaf is postponed (at most one), and the descent goes on.
      if (node < 0 && leaf_word >= 0) {
        leaf_word = node;
        node = aila_pop(stack, sp, ctr);
      }
      if (vote.all(leaf_word < 0)) break;
    }
    // The postponed leaf, and a second one the inner loop stopped at.
    while (leaf_word < 0) {
      if (leaf(aila_leaf_first(leaf_word), aila_leaf_count(leaf_word), tmax) && is_any_hit<HitKind>)
        return;
      leaf_word = node;
      if (node < 0) node = aila_pop(stack, sp, ctr);
    }
  }
}

}  // namespace raycode
