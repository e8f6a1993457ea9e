#pragma once
// "wide4-raycode" and "wide8-raycode": stackless traversal of the wide layouts
// (layout/wide_node.hpp; docs/wide.md). The ray code generalized: each node stores, per octant,
// the order in which rays of that octant visit its children, so a ray's order at a node is fixed
// before it arrives there. A node's children are tested at once and the ones entered become a
// bit mask by position in that order; the lowest bit is the next child. Because the order is
// fixed, a node's remaining children are determined by the position last taken, and the node can
// be resumed from its parent link alone, as in Áfra & Szirmay-Kalos, "Stackless multi-BVH
// traversal for CPU, MIC and GPU ray tracing" (CGF 33(1), 2014). State per level, in registers:
//   - the mask of the remaining children of the innermost kWideLevels ancestors (N bits each);
//   - a lower bound of their entry distances (16 bits each, wide_entry_bound), so that a level
//     whose children all start beyond a closer hit found since is dropped without a test;
//   - a bit per level saying whether the closest hit shrank since the mask was made (dirty: a
//     mask of several children is tested again before one is taken; one child left is taken,
//     its own test ends it).
//   - the node index of each held level, in a ring of kWideLevels words indexed by depth, so
//     that a climb to a held level is one jump and reads no parent link (bounded state: 4 bytes
//     a level, kWideRaycodeStateBytes counts it).
// On a hit, the levels whose bound is now beyond it are cleared at once. A node that is done
// climbs straight to the nearest ancestor with children left, and the walk ends when none is
// left. An ancestor whose level fell out of the registers is reached by one parent link from the
// outermost held level and resumed by testing its children again, keeping the positions after
// the child climbed from (its slot is in that child's parent link).
#include <cstdint>

#include "raycode/core/bits.hpp"
#include "raycode/core/dcheck.hpp"
#include "raycode/geom/slab.hpp"
#include "raycode/layout/wide_node.hpp"
#include "raycode/traverse/recording.hpp"
#include "raycode/traverse/tags.hpp"
#include "raycode/traverse/wide_stack.hpp"

namespace raycode {

// Ancestor levels whose state the stackless wide traversal keeps in registers.
inline constexpr uint32_t kWideLevels = 8;

// Per-ray state besides the current node, as traverse_wide_raycode declares it: of the current
// node its mask, order word and bound (32 bits each), the N entry distances and the have_tn and
// fresh flags; of the kWideLevels ancestors the masks (one 64-bit register: N bits a level), the
// bounds (two 64-bit registers: 16 bits a level), the node indices (kWideLevels words), and the
// dirty, held and depth words.
template <uint32_t N>
inline constexpr uint32_t kWideRaycodeStateBytes =
    uint32_t(3 * sizeof(uint32_t) + N * sizeof(float) + 2 * sizeof(bool) + 3 * sizeof(uint64_t) +
             kWideLevels * sizeof(uint32_t) + 3 * sizeof(uint32_t));
static_assert(kWideLevels * 8 <= 64 && kWideLevels * 16 <= 128,
              "the ancestors' masks and bounds fit the registers kWideRaycodeStateBytes counts");

// A lower bound of an entry distance t >= 0 (or -0) in 16 bits: the upper half of its float
// bits. Non-negative floats order as their bits do, so cutting the low half rounds toward zero:
// wide_entry_bound_value(wide_entry_bound(t)) <= t, within 2^-7 relative.
RAYCODE_HD inline uint32_t wide_entry_bound(float t) {
#if defined(__CUDA_ARCH__)
  const uint32_t bits = __float_as_uint(t);
#else
  const uint32_t bits = __builtin_bit_cast(uint32_t, t);
#endif
  return (bits & 0x7FFFFFFFu) >> 16;
}
RAYCODE_HD inline float wide_entry_bound_value(uint32_t bound) {
#if defined(__CUDA_ARCH__)
  return __uint_as_float(bound << 16);
#else
  return __builtin_bit_cast(float, bound << 16);
#endif
}

// node_visits: child-box tests of a node (entering it, and testing it again on resuming it with a
// dirty mask or one that left the registers); parent_steps: parent links read (one per climb to
// a level that fell out of the registers, none for a held one); box_tests: the
// non-empty slots of each test. Each node is entered once and resumed at most once per child
// climbed from plus once after a hit, so tests stay below (N + 2) × node_count, children taken
// below N × node_count and climbs below node_count; the step guard ends the walk on a corrupted
// tree (e.g. a parent cycle) instead of looping.
// Levels: the ancestor levels kept in registers (at most kWideLevels; fewer in tests, so that
// the resuming of levels that fell out is exercised on small trees).
template <uint32_t N, class HitKind, class CountKind, class Boxes, class LeafFn,
          uint32_t Levels = kWideLevels>
RAYCODE_HD void traverse_wide_raycode(const WideView<N> v, const Boxes& boxes, const BoxRay& ray,
                                      float tmin, float& tmax, LeafFn&& leaf,
                                      Counters<CountKind>& ctr) {
  static_assert(Levels >= 1 && Levels <= kWideLevels, "8 levels of 16-bit bounds in 128 bits");
  if (v.node_count == 0) return;
  constexpr uint64_t kLevelMask = (1ull << N) - 1;
  const uint32_t code = ray.code;
  uint64_t steps = uint64_t(2 * N + 4) * v.node_count + 4;
  uint32_t node = 0;
  // The current node: the mask of its remaining children; its order word for the ray's octant;
  // their entry distances by position when have_tn (it was tested since it became current), else
  // a lower bound of the distances (bound); fresh: no closer hit since the mask was made.
  float tn[N];
  uint32_t bound = 0;
  bool have_tn = true, fresh = true;
  // The ancestors' state, the parent's level lowest: masks (N bits a level), bounds (16 bits a
  // level: levels 0-3 in bounds_lo, 4-7 in bounds_hi), dirty bits; `held` levels are valid.
  uint64_t trail = 0, bounds_lo = 0, bounds_hi = 0;
  uint32_t dirty = 0, held = 0;
  uint32_t depth = 0;  // ancestors of the current node; depth == held: none fell out
  // ring[d % kWideLevels]: the node at depth d (the root at 0), for the held levels' depths
  // [depth - held, depth).
  uint32_t ring[kWideLevels];

  // The order of a node's children: the octant order of its ray code for closest hits; for any
  // hit, slot order (wide_stack.hpp says why): the walk needs only that each node's order is
  // fixed for the ray.
  const auto test = [&](uint32_t k) {
    RAYCODE_DCHECK(k < v.node_count);
    ctr.node_visit();
    record_fetch(ctr, k);
    count_wide_box_tests(v.nodes[k], k, ray, tmin, tmax, ctr);
    if constexpr (is_any_hit<HitKind>)
      return boxes.intersect(v.nodes[k], tmin, tmax, tn);
    else
      return boxes.intersect_ordered(v.nodes[k], tmin, tmax, tn);
  };
  const auto order_of = [&](uint32_t k) {
    if constexpr (is_any_hit<HitKind>)
      return kWideSlotOrder<N>;
    else
      return v.nodes[k].order_word(code);
  };
  uint32_t mask = test(0);
  uint32_t order = order_of(0);
  for (;;) {
    if (mask != 0) {
      if (--steps == 0) return;
      if (!fresh && !have_tn) {
        // A mask from before the last hit, without its distances: dropped when its bound is
        // beyond the hit, tested again when several children remain; one is taken as it is.
        if (!entry_within(wide_entry_bound_value(bound), tmax)) {
          mask = 0;
          continue;
        }
        if ((mask & (mask - 1)) != 0) {
          mask &= test(node);
          have_tn = fresh = true;
          continue;
        }
        fresh = true;
      }
      const uint32_t p = lowest_bit(mask);
      mask &= mask - 1;
      if (have_tn && !fresh && !entry_within(tn[p], tmax)) continue;  // beyond the closest hit
      const uint32_t w = v.nodes[node].child_at(order, p);
      if (wide_is_leaf(w)) {
        if (leaf(wide_leaf_first(w), wide_leaf_count(w), tmax)) {
          if (is_any_hit<HitKind>) return;
          fresh = false;
          dirty = ~0u;
          // Levels whose bound is now beyond the hit are done: their masks are cleared at once,
          // so that the walk can end without climbing through them.
          for (uint32_t i = 0; i < held; ++i) {
            const uint64_t b16 =
                ((i < 4 ? bounds_lo >> (16 * i) : bounds_hi >> (16 * (i - 4)))) & 0xFFFFu;
            if (!entry_within(wide_entry_bound_value(uint32_t(b16)), tmax))
              trail &= ~(kLevelMask << (N * i));
          }
        }
        continue;
      }
      // Descend: the rest of this node's mask and its bound go to the registers, culled by
      // distance first (so the level is clean); past kWideLevels the outermost level falls off.
      uint32_t b = bound;
      if (have_tn) {
        float lo = INFINITY;
        for (uint32_t m = mask; m != 0; m &= m - 1) {
          const uint32_t q = lowest_bit(m);
          if (!fresh && !entry_within(tn[q], tmax)) {
            mask &= ~(1u << q);
          } else if (tn[q] < lo) {
            lo = tn[q];
          }
        }
        b = mask != 0 ? wide_entry_bound(lo) : 0u;
      }
      trail = (trail << N) | mask;
      bounds_hi = (bounds_hi << 16) | (bounds_lo >> 48);
      bounds_lo = (bounds_lo << 16) | b;
      dirty <<= 1;
      if (held < Levels) ++held;
      ring[depth % kWideLevels] = node;
      ++depth;
      node = w;
      mask = test(node);
      order = order_of(node);
      have_tn = fresh = true;
      continue;
    }
    // Climb: this node is done; so is the walk when no ancestor has a child left (and none fell
    // out of the registers). Otherwise straight to the nearest ancestor with children left: a
    // held level's node is in the ring; one that fell out is the parent of the outermost held
    // level's node (of this node when none is held), read from its parent link.
    const uint64_t live = held * N >= 64 ? trail : trail & ((1ull << (held * N)) - 1);
    if (live == 0 && depth == held) return;
    if (--steps == 0) return;
    // hops: to the lowest held level with a mask, or past every held level to one that fell out.
    const uint32_t level = live != 0 ? lowest_bit64(live) / N : held;
    const uint32_t hops = level + 1;
    uint32_t slot = 0;
    if (live != 0) {
      node = ring[(depth - hops) % kWideLevels];
    } else {
      const WideNode<N>& n = v.nodes[held > 0 ? ring[(depth - held) % kWideLevels] : node];
      slot = n.slot_in_parent();
      node = n.parent_node();
      ctr.parent_step();
    }
    depth -= hops;
    order = order_of(node);
    if (live != 0) {
      mask = uint32_t((trail >> (N * level)) & kLevelMask);
      bound = uint32_t((level < 4 ? bounds_lo >> (16 * level) : bounds_hi >> (16 * (level - 4))) &
                       0xFFFFu);
      fresh = ((dirty >> level) & 1u) == 0;
      have_tn = false;
    }
    // Drop the levels climbed past (all of them when none had a mask).
    const uint32_t drop = live != 0 ? hops : held;
    trail = N * drop >= 64 ? 0 : trail >> (N * drop);
    if (drop >= 4) {
      bounds_lo = drop >= 8 ? 0 : bounds_hi >> (16 * (drop - 4));
      bounds_hi = 0;
    } else if (drop > 0) {
      bounds_lo = (bounds_lo >> (16 * drop)) | (bounds_hi << (64 - 16 * drop));
      bounds_hi >>= 16 * drop;
    }
    dirty = drop >= 32 ? 0 : dirty >> drop;
    held -= drop;
    if (live == 0) {
      // A level that fell out: the positions after the child climbed from, tested again.
      uint32_t pos = 0;
      while (((order >> (kWideSlotBits<N> * pos)) & (N - 1)) != slot) ++pos;
      mask = test(node) & ~((2u << pos) - 1u);
      have_tn = fresh = true;
    }
  }
}

}  // namespace raycode
