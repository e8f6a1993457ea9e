#pragma once
// "dist-trail" and "dist-trail-short": distance order without a stack, and the same behind a
// short stack (docs/raycode-method.md). At an inner node both
// child boxes are tested, as in stack-dist, and the nearer hit child is visited first; when both
// are hit the farther one is pending. Instead of a stack entry per pending child the walk keeps
// two 64-bit registers indexed by depth (root depth 0; a valid tree has at most kMaxDepth = 64
// levels, so depths 0..63):
//   pending bit d: the sibling of the current path node at depth d is still to visit;
//   stale   bit d: the closest hit has shrunk since that sibling's box was tested.
// At most one sibling is pending per depth, and the deepest pending depth is the top of
// stack-dist's stack, so the visit order is stack-dist's. When a subtree is done (a leaf, or no
// child hit), j = the highest set bit of pending; the walk climbs to the path node at depth j by
// parent links (no decision per level: the parent index of the current node is in its own
// record, so only the records of the nodes strictly between are fetched) and goes to its sibling
// k ^ 1 (siblings are adjacent pairs at even indices, so which child went first needs no
// register). The leaf callback sets stale |= pending whenever it shrinks tmax.
// stack-dist drops a popped child whose stored entry distance lies beyond the closest hit. A
// pending sibling found by the climb is decided by its stale bit: clear, its box test still
// holds; set, its box is tested again against the current tmax. dist-trail-short also keeps the
// few deepest pending siblings with their entry distances (DistTrailSlots below): they are
// resumed without a climb and decided exactly as stack-dist does. The re-test decides as
// stack-dist's pop: the entry distance does not depend on tmax, and the test compares it with
// min(tmax, exit) × kSlabFarScale, whose exit part passed at the first test (rounding is
// monotone), leaving entry_within. dist-trail has no slots: O(1) state per ray, the two
// registers and the depth; dist-trail-short adds kDistTrailShortSlots (sibling, distance)
// pairs. Cf. Laine, "Restart trail for stackless BVH traversal" (HPG 2010) for a trail of one bit
// per level. Layout: the ray-code node (boxes, adjacent children, parent links split across each
// pair); masks unused.
#include <cstdint>

#include "raycode/core/bits.hpp"
#include "raycode/core/dcheck.hpp"
#include "raycode/geom/slab.hpp"
#include "raycode/layout/limits.hpp"
#include "raycode/layout/raycode_node.hpp"
#include "raycode/traverse/recording.hpp"
#include "raycode/traverse/tags.hpp"

namespace raycode {

// One bit per depth: trees of at most 64 levels (checked by validate() and check_method).
static_assert(kMaxDepth <= 64, "the pending and stale registers hold one bit per level");

// The deepest pending siblings, with their entry distances, kept in Slots registers (a short
// stack in front of the trail, as Laine 2010 puts one in front of the restart trail; cf. Horn
// et al., "Interactive k-D tree GPU raytracing", I3D 2007). A kept sibling is resumed without a
// climb and culled or entered exactly as stack-dist does (entry_within), without a box test;
// one pushed out by deeper ones is found by the climb and decided by its stale bit and a
// re-test. The kept entries are always the deepest pending siblings, newest first: a
// push goes below every pending depth and a resume takes the deepest, so slot 0 belongs to the
// sibling resumed next. Only constant indices (the shifts unroll), so the slots can live in
// registers: on CUDA no local memory is needed.
template <uint32_t Slots>
struct DistTrailSlots {
  // node[i] == 0 marks an empty slot: the root is never a pending sibling.
  uint32_t node[Slots > 0 ? Slots : 1] = {};
  float tnear[Slots > 0 ? Slots : 1] = {};
  RAYCODE_HD RAYCODE_FORCEINLINE void push(uint32_t k, float t) {
    if constexpr (Slots > 0) {
      for (uint32_t i = Slots - 1; i > 0; --i) {
        node[i] = node[i - 1];
        tnear[i] = tnear[i - 1];
      }
      node[0] = k;
      tnear[0] = t;
    }
  }
  // Takes slot 0 when it is kept; false when the resumed sibling was pushed out (or Slots = 0).
  RAYCODE_HD RAYCODE_FORCEINLINE bool pop(uint32_t& k, float& t) {
    if constexpr (Slots > 0) {
      if (node[0] == 0) return false;
      k = node[0];
      t = tnear[0];
      for (uint32_t i = 0; i + 1 < Slots; ++i) {
        node[i] = node[i + 1];
        tnear[i] = tnear[i + 1];
      }
      node[Slots - 1] = 0;
      return true;
    }
    return false;
  }
};

// The slots of "dist-trail-short". "dist-trail" has none: the two registers alone, the
// stackless form. Six: the pending siblings a ray resumes are almost always among its deepest
// few, so the climb and the re-test become rare (the figures are in bench/results).
inline constexpr uint32_t kDistTrailShortSlots = 6;

// Per-ray state besides the current node: the pending and stale registers and the depth;
// dist-trail-short adds its slots (a sibling and its entry distance each).
inline constexpr uint32_t kDistTrailStateBytes = uint32_t(2 * sizeof(uint64_t) + sizeof(uint32_t));
inline constexpr uint32_t kDistTrailShortStateBytes =
    uint32_t(kDistTrailStateBytes + sizeof(DistTrailSlots<kDistTrailShortSlots>));

// node_visits: node records fetched: nodes made current (the same as stack-dist's visits),
// re-tested siblings that miss, and on a climb the records read for their parent links (the
// start's, when it was culled unfetched, and the ancestors strictly between);
// box_tests: the root's test, two per inner node made current, and the re-tests;
// parent_steps: levels climbed. On a valid tree each node is made current or culled at most
// once and each ancestor record is fetched at most once (a climb passes a node only when its
// subtree is done), so node_visits <= 2 × node_count; the step guard (2 × node_count + 2
// fetches), the depth bound and the range check of parent links end the walk on a corrupted
// tree.
template <uint32_t Slots, class HitKind, class CountKind, class LeafFn>
RAYCODE_HD void traverse_dist_trail_slots(const RayCodeView rc, const BoxRay& ray, float tmin,
                                          float& tmax, LeafFn&& leaf, Counters<CountKind>& ctr) {
  const uint32_t n = rc.node_count;
  if (n == 0) return;
  ctr.box_test(rc.nodes[0].box, ray, tmin, tmax);
  record_box_test(ctr, 0);
  if (!intersect_box(rc.nodes[0].box, ray, tmin, tmax).hit) return;
  uint32_t steps = 2 * n + 2;
  uint64_t pending = 0, stale = 0;
  DistTrailSlots<Slots> kept;
  uint32_t depth = 0;
  uint32_t cur = 0;
  for (;;) {
    // Arrive at cur (its box is known to be hit within the current tmax).
    RAYCODE_DCHECK(cur < n);
    const RayCodeNode* node = &rc.nodes[cur];
    bool fetched = true;  // node's record is read (for the counters only)
    ctr.node_visit();
    record_visit(ctr, cur);
    record_fetch(ctr, cur);
    if (--steps == 0) return;
    if (!node->is_leaf()) {
      // Inner: test both children (one 64-byte line), go to the nearer hit one. The choices
      // are written as selects that compile to branches: the next record's address then does
      // not wait for the box tests (speculation runs ahead), which the branch-free forms
      // (c + bit) forbid.
      const uint32_t c = node->first();
      RAYCODE_DCHECK(uint64_t(c) + 1 < n);
      ctr.box_test(rc.nodes[c].box, ray, tmin, tmax);
      ctr.box_test(rc.nodes[c + 1].box, ray, tmin, tmax);
      record_box_test(ctr, c);
      record_box_test(ctr, c + 1);
      record_fetch_more(ctr, c);
      record_fetch_more(ctr, c + 1);
      const SlabHit h0 = intersect_box(rc.nodes[c].box, ray, tmin, tmax);
      const SlabHit h1 = intersect_box(rc.nodes[c + 1].box, ray, tmin, tmax);
      if (h0.hit || h1.hit) {
        if (depth + 1 >= kMaxDepth) return;  // deeper than any valid tree: corrupted
        ++depth;
        if (h0.hit && h1.hit) {
          // Both hit: the nearer first (ties: child 0, as stack-dist), the other pending here.
          const bool second_nearer = h1.tnear < h0.tnear;
          cur = second_nearer ? c + 1 : c;
          pending |= uint64_t(1) << depth;
          kept.push(second_nearer ? c : c + 1, second_nearer ? h0.tnear : h1.tnear);
        } else {
          cur = h0.hit ? c : c + 1;
        }
        continue;
      }
    } else {
      // Leaf: any-hit ends at the first hit; a closer hit makes every pending box stale.
      const float before = tmax;
      if (leaf(node->first(), node->count(), tmax) && is_any_hit<HitKind>) return;
      if (tmax < before) stale |= pending;
    }
    // The subtree of cur is done: resume at the deepest pending sibling.
    for (;;) {
      if (pending == 0) return;
      const uint32_t j = highest_bit(pending);
      const uint64_t bit = uint64_t(1) << j;
      pending &= ~bit;
      const bool was_stale = (stale & bit) != 0;
      stale &= ~bit;
      float tnear;
      if (kept.pop(cur, tnear)) {
        // Kept: no climb, and stack-dist's test on pop instead of a box test.
        depth = j;
        if (entry_within(tnear, tmax)) break;
        RAYCODE_DCHECK(cur < n);
        node = &rc.nodes[cur];  // culled: its parent link starts the next climb
        fetched = false;
        continue;
      }
      // Climb depth − j levels; the records strictly between are fetched for their links.
      if (depth > j && !fetched) {
        ctr.node_visit();
        record_fetch(ctr, cur);
      }
      for (uint32_t up = depth - j; up > 0;) {
        RAYCODE_DCHECK(node == &rc.nodes[cur] && (cur | 1u) < n);
        cur = raycode_parent(rc.nodes, cur);  // the pair's link fields (one cache line)
        ctr.parent_step();
        if ((cur | 1u) >= n) return;  // a parent link out of range: corrupted
        if (--up == 0) break;
        node = &rc.nodes[cur];
        ctr.node_visit();
        record_fetch(ctr, cur);
        if (--steps == 0) return;
      }
      depth = j;
      cur ^= 1u;  // the pending sibling
      if (!was_stale) break;  // its box test still holds: the closest hit has not shrunk
      // Stale: its box was tested before the closest hit shrank; test it again.
      RAYCODE_DCHECK(cur < n);
      node = &rc.nodes[cur];
      ctr.box_test(node->box, ray, tmin, tmax);
      record_box_test(ctr, cur);
      fetched = true;
      if (intersect_box(node->box, ray, tmin, tmax).hit) break;
      ctr.node_visit();  // missed: culled, its record read
      record_fetch(ctr, cur);
      if (--steps == 0) return;
    }
  }
}

// "dist-trail": the two registers alone, O(1) state and no stack.
template <class HitKind, class CountKind, class LeafFn>
RAYCODE_HD RAYCODE_FORCEINLINE void traverse_dist_trail(const RayCodeView rc, const BoxRay& ray,
                                                        float tmin, float& tmax, LeafFn&& leaf,
                                                        Counters<CountKind>& ctr) {
  traverse_dist_trail_slots<0, HitKind>(rc, ray, tmin, tmax, leaf, ctr);
}

// "dist-trail-short": the registers behind a short stack of kDistTrailShortSlots entries.
template <class HitKind, class CountKind, class LeafFn>
RAYCODE_HD RAYCODE_FORCEINLINE void traverse_dist_trail_short(const RayCodeView rc,
                                                              const BoxRay& ray, float tmin,
                                                              float& tmax, LeafFn&& leaf,
                                                              Counters<CountKind>& ctr) {
  traverse_dist_trail_slots<kDistTrailShortSlots, HitKind>(rc, ray, tmin, tmax, leaf, ctr);
}

}  // namespace raycode
