#pragma once
// Named template tags for the traversal variants (never bare bools), and the counters.
#include <cstdint>

#include "raycode/core/hd.hpp"
#include "raycode/geom/slab.hpp"

namespace raycode {

struct ClosestHit {};  // find the nearest hit in [tmin, tmax]
struct AnyHit {};      // stop at the first hit found in [tmin, tmax]

struct Counting {};  // count node visits, box tests, triangle tests, parent steps
struct Plain {};     // the timed path: no counters at all

// Per-ray counters (docs/metrics.md). node_visits counts node records fetched, including the
// fetches made while climbing back to a parent; parent_steps counts those climbs. The box tests
// that miss are split by why (BoxOutcome in geom/slab.hpp); the rest entered their box:
// box_tests = entered + box_beside + box_behind + box_beyond.
struct RayCounters {
  uint32_t node_visits = 0, box_tests = 0, tri_tests = 0, parent_steps = 0;
  uint32_t box_beside = 0, box_behind = 0, box_beyond = 0;
  RAYCODE_HD uint32_t box_entered() const {
    return box_tests - box_beside - box_behind - box_beyond;
  }
};

template <class CountKind>
struct Counters;

template <>
struct Counters<Counting> {
  RayCounters c;
  RAYCODE_HD void node_visit(uint32_t n = 1) { c.node_visits += n; }
  // Called before the traversal's own intersect_box(box, ray, tmin, tmax), with the same arguments.
  RAYCODE_HD void box_test(const Box3f& box, const BoxRay& ray, float tmin, float tmax) {
    ++c.box_tests;
    switch (box_outcome(box, ray, tmin, tmax)) {
      case BoxOutcome::Entered:
        break;
      case BoxOutcome::Beside:
        ++c.box_beside;
        break;
      case BoxOutcome::Behind:
        ++c.box_behind;
        break;
      case BoxOutcome::Beyond:
        ++c.box_beyond;
        break;
    }
  }
  // A point–box distance test of the closest-point traversals; a box farther than the best
  // distance so far counts as box_beyond (past the closest hit, as for rays).
  RAYCODE_HD void point_box_test(bool beyond) {
    ++c.box_tests;
    c.box_beyond += beyond ? 1u : 0u;
  }
  RAYCODE_HD void tri_test(uint32_t n = 1) { c.tri_tests += n; }
  RAYCODE_HD void parent_step(uint32_t n = 1) { c.parent_steps += n; }
};

template <>
struct Counters<Plain> {
  RAYCODE_HD void node_visit(uint32_t = 1) {}
  RAYCODE_HD void box_test(const Box3f&, const BoxRay&, float, float) {}
  RAYCODE_HD void point_box_test(bool) {}
  RAYCODE_HD void tri_test(uint32_t = 1) {}
  RAYCODE_HD void parent_step(uint32_t = 1) {}
};

template <class HitKind>
inline constexpr bool is_any_hit = false;
template <>
inline constexpr bool is_any_hit<AnyHit> = true;

// The timed path, whose counters compile to nothing (skip work that only feeds them).
template <class CountKind>
inline constexpr bool is_plain = false;
template <>
inline constexpr bool is_plain<Plain> = true;

}  // namespace raycode
