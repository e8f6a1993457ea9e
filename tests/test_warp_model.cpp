// The warp model (raycode/warp_model.hpp) on hand-made warps with known answers, and on traced
// rays: its sums agree with the counters, its orders are checked.
#include <gtest/gtest.h>

#include "raycode/core/error.hpp"
#include "raycode/raygen.hpp"
#include "raycode/trace.hpp"
#include "raycode/warp_model.hpp"
#include "support.hpp"

using namespace raycode;

namespace {

constexpr uint32_t kSame = Counters<Recording>::kFetchSameStep;

WarpModelStats stats_of(const WarpTally& t) {
  WarpModelStats s;
  s.tally = t;
  return s;
}

}  // namespace

TEST(WarpModel, IdenticalLanesAreFullyEfficientAndShareOneSectorPerStep) {
  const std::vector<uint32_t> seq = {0, 2, 3, 6, 7, 12};
  const std::vector<std::vector<uint32_t>> lanes(32, seq);
  const WarpTally t = replay_warp(lanes, 32);
  EXPECT_EQ(t.warp_steps, seq.size());
  EXPECT_EQ(t.lane_steps, 32 * seq.size());
  EXPECT_EQ(t.sectors, seq.size());
  const WarpModelStats s = stats_of(t);
  EXPECT_DOUBLE_EQ(s.simd_efficiency(), 1.0);
  EXPECT_DOUBLE_EQ(s.sectors_per_step(), 1.0);
  EXPECT_DOUBLE_EQ(s.sectors_per_lane_step(), 1.0 / 32);
  // A 64-byte node is two sectors per read.
  EXPECT_DOUBLE_EQ(stats_of(replay_warp(lanes, 64)).sectors_per_step(), 2.0);
}

TEST(WarpModel, OneLongLaneSetsTheWarpsSteps) {
  // 31 lanes of 2 steps, one lane of 10: 10 warp steps, 31·2 + 10 lane steps.
  std::vector<std::vector<uint32_t>> lanes(31, std::vector<uint32_t>{0, 1});
  lanes.push_back({0, 1, 2, 3, 4, 5, 6, 7, 8, 9});
  const WarpTally t = replay_warp(lanes, 32);
  EXPECT_EQ(t.warp_steps, 10u);
  EXPECT_EQ(t.lane_steps, 31u * 2 + 10);
  EXPECT_DOUBLE_EQ(stats_of(t).simd_efficiency(), (31.0 * 2 + 10) / (32.0 * 10));
  // Steps 0 and 1 read one sector each (all lanes alike), steps 2..9 one each: 10.
  EXPECT_EQ(t.sectors, 10u);
}

TEST(WarpModel, DivergentLanesReadDistinctSectorsAndSameStepReadsJoin) {
  // Lane l reads node 4l then, in the same step, nodes 4l+1 and 4l+2 (stack-dist's children).
  std::vector<std::vector<uint32_t>> lanes;
  for (uint32_t l = 0; l < 8; ++l)
    lanes.push_back({4 * l, (4 * l + 1) | kSame, (4 * l + 2) | kSame});
  const WarpTally t = replay_warp(lanes, 32);
  EXPECT_EQ(t.warp_steps, 1u);
  EXPECT_EQ(t.lane_steps, 8u);
  EXPECT_EQ(t.sectors, 24u);
  EXPECT_DOUBLE_EQ(stats_of(t).simd_efficiency(), 8.0 / 32);
  // Nodes of 16 bytes: two per sector; 4l, 4l+1 share one, 4l+2 another.
  EXPECT_EQ(replay_warp(lanes, 16).sectors, 16u);
}

TEST(WarpModel, RejectsBadInput) {
  const std::vector<std::vector<uint32_t>> too_many(33, std::vector<uint32_t>{0});
  EXPECT_THROW(replay_warp(too_many, 32), Error);
  EXPECT_THROW(replay_warp(std::vector<std::vector<uint32_t>>(1), 0), Error);
  const Scene scene = make_procedural_scene("soup", 300);
  const Accel a = build_accel(scene, Builder::Sah);
  const std::vector<Ray> rays = primary_rays(default_camera(scene.bounds()), 16, 8);
  WarpOrder o{.width = 16, .height = 8, .tile_w = 8, .tile_h = 8};
  EXPECT_THROW(warp_model(a, Method::StackDist, rays, HitMode::Closest, o), Error);  // 64 lanes
  o = {.width = 16, .height = 9};
  EXPECT_THROW(warp_model(a, Method::StackDist, rays, HitMode::Closest, o), Error);  // not the rays
  EXPECT_THROW(warp_model(a, static_cast<Method>(kMethodCount), rays, HitMode::Closest), Error);
}

// On traced rays the model's lane steps are the rays' node visits, for every method (the fetch
// hooks sit at every node_visit), in launch order and in tiles alike.
TEST(WarpModel, LaneStepsAreNodeVisitsForEveryMethod) {
  const Scene scene = make_procedural_scene("atrium", 3000);
  const Accel a = build_accel(scene, Builder::Sah);
  const uint32_t w = 44, h = 20;  // partial tiles at the right edge
  const std::vector<Ray> rays = primary_rays(default_camera(scene.bounds()), w, h);
  for (Method m : all_methods()) {
    if (m == Method::Brute) continue;
    uint64_t visits = 0;
    if (runs_on(m, Device::Cpu)) {
      std::vector<Hit> hits(rays.size());
      std::vector<RayCounters> c;
      trace(a, rays, hits, {.method = m}, &c);
      for (const RayCounters& r : c) visits += r.node_visits;
    }
    for (const WarpOrder& o : {WarpOrder{}, WarpOrder{.width = w, .height = h}}) {
      const WarpModelStats s = warp_model(a, m, rays, HitMode::Closest, o);
      EXPECT_EQ(s.tally.rays, rays.size()) << method_id(m);
      if (runs_on(m, Device::Cpu)) {
        EXPECT_EQ(s.tally.lane_steps, visits) << method_id(m);
      }
      EXPECT_GT(s.simd_efficiency(), 0.0) << method_id(m);
      EXPECT_LE(s.simd_efficiency(), 1.0) << method_id(m);
      EXPECT_GE(s.sectors_per_lane_step(), 1.0 / 32) << method_id(m);
      EXPECT_EQ(s.stack_entry_bytes != 0, s.tally.pushes != 0) << method_id(m);
      if (s.stack_entry_bytes) {
        EXPECT_EQ(s.tally.pushes, s.tally.pops)
            << method_id(m);  // stack-dist pops what it skips too
        EXPECT_LE(s.tally.peak_depth_max, kMaxDepth) << method_id(m);
      }
    }
    const WarpModelStats launch = warp_model(a, m, rays, HitMode::Closest, {});
    EXPECT_EQ(launch.tally.warps, (rays.size() + 31) / 32) << method_id(m);
  }
}
