#pragma once
// Batch tracing over ray arrays on the CPU: one thread, or all cores with oneTBB. Host only.
#include <cstdint>
#include <span>
#include <vector>

#include "raycode/accel.hpp"
#include "raycode/geom/ray.hpp"
#include "raycode/method.hpp"
#include "raycode/traverse/tags.hpp"
#include "raycode/traverse/trace_ray.hpp"

namespace raycode {

struct TraceOptions {
  Method method = Method::StackDist;
  HitMode mode = HitMode::Closest;
  uint32_t threads = 0;   // 0 = all cores
  uint64_t seed = 1;      // stack-random's per-ray order
};

// Traces rays[i] into hits[i]. Invalid rays (NaN/inf, zero direction, tmin > tmax) are misses;
// callers that must reject them use check_rays. When counters is non-null it receives the
// per-ray counters (and the counting build of the method runs instead of the plain one).
void trace(const Accel& accel, std::span<const Ray> rays, std::span<Hit> hits,
           const TraceOptions& options, std::vector<RayCounters>* counters = nullptr);

// The oracle of DESIGN §3 per ray: the number of nodes of the tree whose box the segment
// [tmin, t_hit] meets (t_hit = tmax for misses), every ancestor's box being met too.
std::vector<uint32_t> oracle_counts(const Accel& accel, std::span<const Ray> rays,
                                    std::span<const Hit> hits, uint32_t threads = 0);

// Host pointers to an accel's arrays, as trace() and the tests hand them to trace_ray.
TraceViews make_trace_views(const Accel& accel, uint64_t seed = 1);

// Throws Error naming the first invalid ray (index and the problem).
void check_rays(std::span<const Ray> rays);

}  // namespace raycode
