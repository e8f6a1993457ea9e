#include "raycode/trace.hpp"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "raycode/core/error.hpp"
#include "raycode/geom/slab.hpp"
#include "raycode/traverse/trace_ray.hpp"
#include "raycode/traverse/oracle.hpp"

namespace raycode {
namespace {

// Runs body(begin, end) over [0, n) on `threads` threads (0 = all); one thread runs inline.
template <class Body>
void parallel_over(size_t n, uint32_t threads, Body&& body) {
  if (threads == 1 || n < 64) {
    body(size_t(0), n);
    return;
  }
  auto run = [&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 256),
                      [&](const tbb::blocked_range<size_t>& r) { body(r.begin(), r.end()); });
  };
  if (threads == 0) {
    run();
  } else {
    tbb::task_arena arena(static_cast<int>(threads));
    arena.execute(run);
  }
}

template <Method M, class HitKind>
void trace_method(const TraceViews& v, std::span<const Ray> rays, std::span<Hit> hits,
                  uint64_t first, uint32_t threads, std::vector<RayCounters>* counters) {
  if (counters) {
    counters->assign(rays.size(), RayCounters{});
    parallel_over(rays.size(), threads, [&](size_t b, size_t e) {
      for (size_t i = b; i < e; ++i) {
        Counters<Counting> ctr;
        trace_ray<M, HitKind, Counting>(v, rays[i], first + i, hits[i], ctr);
        (*counters)[i] = ctr.c;
      }
    });
  } else {
    parallel_over(rays.size(), threads, [&](size_t b, size_t e) {
      Counters<Plain> ctr;
      for (size_t i = b; i < e; ++i)
        trace_ray<M, HitKind, Plain>(v, rays[i], first + i, hits[i], ctr);
    });
  }
}

template <class HitKind>
void trace_mode(Method m, const TraceViews& v, std::span<const Ray> rays, std::span<Hit> hits,
                uint64_t first, uint32_t threads, std::vector<RayCounters>* counters) {
  const bool known = dispatch_method(m, [&](auto method) {
    trace_method<decltype(method)::value, HitKind>(v, rays, hits, first, threads, counters);
  });
  if (!known) throw_unknown_method(m);
}

}  // namespace

void check_thread_count(uint64_t threads, const char* what) {
  if (threads > kMaxThreads)
    throw Error(fmt::format("{}: {} threads is more than the maximum of {}", what, threads, kMaxThreads));
}

void trace(const Accel& accel, std::span<const Ray> rays, std::span<Hit> hits,
           const TraceOptions& options, std::vector<RayCounters>* counters) {
  if (hits.size() != rays.size()) throw Error("trace: hits and rays differ in length");
  check_method(accel, options.method);
  check_thread_count(options.threads);
  const TraceViews v = make_trace_views(accel, options.seed);
  if (options.mode == HitMode::Closest)
    trace_mode<ClosestHit>(options.method, v, rays, hits, options.first_index, options.threads,
                           counters);
  else
    trace_mode<AnyHit>(options.method, v, rays, hits, options.first_index, options.threads,
                       counters);
}

std::vector<uint32_t> oracle_counts(const Accel& accel, std::span<const Ray> rays,
                                    std::span<const Hit> hits, uint32_t threads) {
  if (hits.size() != rays.size()) throw Error("oracle: hits and rays differ in length");
  check_thread_count(threads);
  if (accel.bvh32.empty() && !accel.tree.empty())
    throw Error(
        "oracle: the accel has no bvh32 layout (build it with stack-dist among its methods)");
  std::vector<uint32_t> out(rays.size(), 0);
  const Bvh32View bvh = accel.bvh32_view();
  parallel_over(rays.size(), threads, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      if (ray_problem(rays[i])) continue;
      const float t_hit = hits[i].is_hit() ? hits[i].t : rays[i].tmax;
      out[i] = oracle_count(bvh, make_box_ray(rays[i]), rays[i].tmin, t_hit);
    }
  });
  return out;
}

void check_rays(std::span<const Ray> rays) {
  for (size_t i = 0; i < rays.size(); ++i)
    if (const char* why = ray_problem(rays[i])) throw Error(fmt::format("ray {}: {}", i, why));
}

}  // namespace raycode
