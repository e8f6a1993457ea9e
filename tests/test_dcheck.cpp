// RAYCODE_DCHECK (core/dcheck.hpp): in builds without NDEBUG (the debug preset, the sanitizer
// build) a broken invariant of a traversal aborts with its file, line and condition before it
// reads out of bounds; with NDEBUG (release) the check and its condition compile away.
#include <gtest/gtest.h>

#include <cmath>

#include "raycode/core/dcheck.hpp"
#include "raycode/core/node_array.hpp"
#include "raycode/traverse/stack_dist.hpp"
#include "raycode/traverse/stack_naive.hpp"
#include "traversal_fixtures.hpp"

using namespace raycode;
using test::NoHit;

namespace {

const BoxRay kRay = make_box_ray({{-1, 0.5f, 0.5f}, 0.f, {1, 0, 0}, INFINITY});
const Box3f kUnit{{0, 0, 0}, {1, 1, 1}};

}  // namespace

TEST(Dcheck, EvaluatesItsConditionOnlyWhenOn) {
  int calls = 0;
  auto holds = [&] {
    ++calls;
    return true;
  };
  RAYCODE_DCHECK(holds());
  EXPECT_EQ(calls, RAYCODE_DCHECK_ON ? 1 : 0);
}

TEST(DcheckDeathTest, ChildIndexPastTheLayoutAborts) {
#if !RAYCODE_DCHECK_ON
  GTEST_SKIP() << "RAYCODE_DCHECK compiles to nothing in this build (NDEBUG)";
#else
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  // One inner node (count 0) whose children would be nodes 5 and 6 of a one-node array.
  NodeArray<Bvh32Node> nodes{Bvh32Node{kUnit, 5u, 0u}};
  const Bvh32View view{nodes.data(), 1};
  EXPECT_DEATH(
      {
        float tmax = INFINITY;
        Counters<Plain> ctr;
        traverse_stack_dist<ClosestHit>(view, kRay, 0.f, tmax, NoHit{}, ctr);
      },
      "stack_dist.hpp:[0-9]+: RAYCODE_DCHECK\\(uint64_t\\(c\\) \\+ 1 < bvh.node_count\\) failed");
#endif
}

TEST(DcheckDeathTest, StackPushPastItsCapacityAborts) {
#if !RAYCODE_DCHECK_ON
  GTEST_SKIP() << "RAYCODE_DCHECK compiles to nothing in this build (NDEBUG)";
#else
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  // Node 0 names itself as its first child: every visit pushes node 1 and comes back to node 0,
  // so the stack of kMaxDepth entries overflows (a cycle that validate() rejects).
  NodeArray<Bvh32Node> nodes{Bvh32Node{kUnit, 0u, 0u}, Bvh32Node{kUnit, 0u, 1u}};
  const Bvh32View view{nodes.data(), 2};
  EXPECT_DEATH(
      {
        float tmax = INFINITY;
        Counters<Plain> ctr;
        traverse_stack_own_box<ClosestHit>(view, kRay, 0.f, tmax, NoHit{}, ctr, FixedOrder{});
      },
      "stack_own_box.hpp:[0-9]+: RAYCODE_DCHECK\\(sp < kMaxDepth");
#endif
}
