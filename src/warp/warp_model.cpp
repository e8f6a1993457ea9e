#include "raycode/warp_model.hpp"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>
#include <tbb/task_arena.h>

#include <algorithm>

#include "raycode/core/error.hpp"
#include "raycode/layout/limits.hpp"
#include "raycode/trace.hpp"
#include "raycode/traverse/recording.hpp"

namespace raycode {

void WarpTally::add(const WarpTally& o) {
  rays += o.rays;
  warps += o.warps;
  lane_steps += o.lane_steps;
  warp_steps += o.warp_steps;
  sectors += o.sectors;
  pushes += o.pushes;
  pops += o.pops;
  peak_depth_sum += o.peak_depth_sum;
  peak_depth_max = std::max(peak_depth_max, o.peak_depth_max);
}

double WarpModelStats::simd_efficiency() const {
  return tally.warp_steps ? double(tally.lane_steps) / (double(kWarpLanes) * tally.warp_steps)
                          : 1.0;
}
double WarpModelStats::sectors_per_step() const {
  return tally.warp_steps ? double(tally.sectors) / tally.warp_steps : 0.0;
}
double WarpModelStats::sectors_per_lane_step() const {
  return tally.lane_steps ? double(tally.sectors) / tally.lane_steps : 0.0;
}
double WarpModelStats::pushes_per_ray() const {
  return tally.rays ? double(tally.pushes) / tally.rays : 0.0;
}
double WarpModelStats::pops_per_ray() const {
  return tally.rays ? double(tally.pops) / tally.rays : 0.0;
}
double WarpModelStats::mean_peak_depth() const {
  return tally.rays ? double(tally.peak_depth_sum) / tally.rays : 0.0;
}
uint64_t WarpModelStats::stack_bytes_reserved() const {
  return uint64_t(stack_entries) * stack_entry_bytes;
}

uint32_t stack_entry_bytes(Method m) {
  switch (m) {
    case Method::StackDist:
      return 8;  // {uint32 node, float tnear} (traverse/stack_dist.hpp)
    case Method::StackAxis:
    case Method::StackNaive:
    case Method::StackRandom:
      return 4;  // uint32 node (traverse/stack_own_box.hpp)
    case Method::GpuStackAila:
      return 4;  // int32 child word (traverse/stack_aila.hpp)
    case Method::Wide4Stack:
    case Method::Wide8Stack:
      return 8;  // {uint32 child word, float tnear} (traverse/wide_stack.hpp)
    default:
      return 0;
  }
}

uint32_t stack_capacity(Method m) {
  if (stack_entry_bytes(m) == 0) return 0;
  const uint32_t n = wide_width(m);
  return n == 0 ? kMaxDepth : kMaxDepth * (n - 1);
}

WarpTally replay_warp(std::span<const std::vector<uint32_t>> lanes, uint32_t node_bytes) {
  if (lanes.size() > kWarpLanes) throw Error("warp model: more than 32 lanes in a warp");
  if (node_bytes == 0) throw Error("warp model: node size 0");
  constexpr uint32_t kSame = Counters<Recording>::kFetchSameStep;
  WarpTally t;
  t.rays = lanes.size();
  t.warps = 1;
  // Each lane's read position; lanes advance one step (a leading entry and its followers) per
  // warp step.
  size_t pos[kWarpLanes] = {};
  std::vector<uint64_t> sectors;
  for (;;) {
    sectors.clear();
    uint32_t active = 0;
    for (size_t l = 0; l < lanes.size(); ++l) {
      const std::vector<uint32_t>& seq = lanes[l];
      size_t& p = pos[l];
      if (p >= seq.size()) continue;
      ++active;
      do {
        const uint64_t node = seq[p] & ~kSame;
        const uint64_t first = node * node_bytes / kSectorBytes;
        const uint64_t last = (node * node_bytes + node_bytes - 1) / kSectorBytes;
        for (uint64_t s = first; s <= last; ++s) sectors.push_back(s);
        ++p;
      } while (p < seq.size() && (seq[p] & kSame));
    }
    if (active == 0) break;
    t.lane_steps += active;
    ++t.warp_steps;
    std::sort(sectors.begin(), sectors.end());
    t.sectors += uint64_t(std::unique(sectors.begin(), sectors.end()) - sectors.begin());
  }
  return t;
}

namespace {

// The ray of lane `lane` of warp `w`, or SIZE_MAX for an idle lane.
size_t ray_of(const WarpOrder& o, size_t n, size_t w, uint32_t lane) {
  if (o.width == 0) {
    const size_t i = w * kWarpLanes + lane;
    return i < n ? i : SIZE_MAX;
  }
  const size_t tiles_x = (o.width + o.tile_w - 1) / o.tile_w;
  const size_t x = (w % tiles_x) * o.tile_w + lane % o.tile_w;
  const size_t y = (w / tiles_x) * o.tile_h + lane / o.tile_w;
  if (x >= o.width || y >= o.height) return SIZE_MAX;
  return y * o.width + x;
}

size_t warp_count(const WarpOrder& o, size_t n) {
  if (o.width == 0) return (n + kWarpLanes - 1) / kWarpLanes;
  return size_t((o.width + o.tile_w - 1) / o.tile_w) * ((o.height + o.tile_h - 1) / o.tile_h);
}

template <Method M, class HitKind>
WarpTally model_method(const TraceViews& v, std::span<const Ray> rays, const WarpOrder& order,
                       uint32_t node_bytes, uint32_t threads) {
  auto body = [&](const tbb::blocked_range<size_t>& r, WarpTally acc) {
    std::vector<std::vector<uint32_t>> lanes;
    for (size_t w = r.begin(); w < r.end(); ++w) {
      lanes.clear();
      WarpTally stack;
      for (uint32_t l = 0; l < kWarpLanes; ++l) {
        const size_t i = ray_of(order, rays.size(), w, l);
        if (i == SIZE_MAX) continue;
        std::vector<uint32_t>& seq = lanes.emplace_back(256);
        for (;;) {  // again with room for all when the sequence outgrew the buffer
          Counters<Recording> ctr;
          ctr.fetched = seq.data();
          ctr.fetch_capacity = uint32_t(seq.size());
          Hit hit;
          trace_ray<M, HitKind, Recording>(v, rays[i], i, hit, ctr);
          if (ctr.fetches <= seq.size()) {
            seq.resize(ctr.fetches);
            stack.pushes += ctr.pushes;
            stack.pops += ctr.pops;
            stack.peak_depth_sum += ctr.peak_depth;
            stack.peak_depth_max = std::max(stack.peak_depth_max, ctr.peak_depth);
            break;
          }
          seq.assign(ctr.fetches, 0);
        }
      }
      if (lanes.empty()) continue;
      WarpTally t = replay_warp(lanes, node_bytes);
      t.add(stack);
      t.warps = 1;
      acc.add(t);
    }
    return acc;
  };
  auto run = [&] {
    return tbb::parallel_reduce(tbb::blocked_range<size_t>(0, warp_count(order, rays.size()), 64),
                                WarpTally{}, body, [](WarpTally a, const WarpTally& b) {
                                  a.add(b);
                                  return a;
                                });
  };
  if (threads == 0) return run();
  tbb::task_arena arena(static_cast<int>(threads));
  return arena.execute(run);
}

}  // namespace

WarpModelStats warp_model(const Accel& accel, Method m, std::span<const Ray> rays, HitMode mode,
                          const WarpOrder& order, uint32_t threads) {
  check_method(accel, m, Device::Gpu);
  check_thread_count(threads);
  if (order.width != 0) {
    if (order.tile_w * order.tile_h != kWarpLanes)
      throw Error(fmt::format("warp model: a {}x{} tile is not {} lanes", order.tile_w,
                              order.tile_h, kWarpLanes));
    if (uint64_t(order.width) * order.height != rays.size())
      throw Error(fmt::format("warp model: a {}x{} image is not the {} rays", order.width,
                              order.height, rays.size()));
  }
  WarpModelStats s;
  s.node_bytes = node_bytes(layout_of(m));
  s.stack_entry_bytes = stack_entry_bytes(m);
  s.stack_entries = stack_capacity(m);
  if (s.node_bytes == 0) s.node_bytes = sizeof(Triangle);  // brute: no nodes, never read
  const TraceViews v = make_trace_views(accel);
  dispatch_method(m, [&](auto tag) {
    constexpr Method M = decltype(tag)::value;
    s.tally = mode == HitMode::Closest
                  ? model_method<M, ClosestHit>(v, rays, order, s.node_bytes, threads)
                  : model_method<M, AnyHit>(v, rays, order, s.node_bytes, threads);
  });
  return s;
}

}  // namespace raycode
