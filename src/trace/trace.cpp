#include "raycode/trace.hpp"

#include <fmt/format.h>

#include "raycode/core/error.hpp"
#include "raycode/geom/slab.hpp"
#include "raycode/traverse/trace_ray.hpp"
#include "raycode/traverse/oracle.hpp"
#include "trace/parallel.hpp"
#include "trace/wide_kernels.hpp"

namespace raycode {
namespace {

// The table of the wide methods' code for isa (Auto: the best here); Error when unavailable.
const WideKernels& wide_kernels(WideIsa isa) {
  if (isa == WideIsa::Auto) isa = best_wide_isa();
  const WideKernels* k = nullptr;
  if (wide_isa_available(isa)) {
    switch (isa) {
      case WideIsa::Auto:
      case WideIsa::Scalar: k = wide_kernels_scalar(); break;
      case WideIsa::Avx2: k = wide_kernels_avx2(); break;
      case WideIsa::Avx512: k = wide_kernels_avx512(); break;
    }
  }
  if (!k)
    throw Error(fmt::format("wide isa '{}' is not available on this CPU or build (best here: {})",
                            wide_isa_id(isa), wide_isa_id(best_wide_isa())));
  return *k;
}

template <Method M, class HitKind>
void trace_method(const TraceViews& v, std::span<const Ray> rays, std::span<Hit> hits,
                  uint64_t first, uint32_t threads, std::vector<RayCounters>* counters,
                  WideIsa isa) {
  if constexpr (wide_width(M) != 0) {
    // The wide methods run the per-ISA code of wide_kernels.hpp (the same trace_ray).
    const WideRunFn run = wide_kernels(isa).fn[wide_method_index(M)][is_any_hit<HitKind>][counters != nullptr];
    if (counters) counters->assign(rays.size(), RayCounters{});
    parallel_over(rays.size(), threads, [&](size_t b, size_t e) {
      run(v, rays.data() + b, hits.data() + b, counters ? counters->data() + b : nullptr, e - b);
    });
    return;
  }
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
                uint64_t first, uint32_t threads, std::vector<RayCounters>* counters,
                WideIsa isa) {
  const bool known = dispatch_method(m, [&](auto method) {
    trace_method<decltype(method)::value, HitKind>(v, rays, hits, first, threads, counters, isa);
  });
  if (!known) throw_unknown_method(m);
}

}  // namespace

std::string_view wide_isa_id(WideIsa isa) {
  switch (isa) {
    case WideIsa::Auto: return "auto";
    case WideIsa::Scalar: return "scalar";
    case WideIsa::Avx2: return "avx2";
    case WideIsa::Avx512: return "avx512";
  }
  return "?";
}

WideIsa parse_wide_isa(std::string_view id) {
  for (WideIsa i : {WideIsa::Auto, WideIsa::Scalar, WideIsa::Avx2, WideIsa::Avx512})
    if (wide_isa_id(i) == id) return i;
  throw Error(fmt::format("unknown wide isa '{}' (valid: auto, scalar, avx2, avx512)", id));
}

bool wide_isa_available(WideIsa isa) {
  switch (isa) {
    case WideIsa::Auto:
    case WideIsa::Scalar: return true;
    case WideIsa::Avx2:
#if defined(__x86_64__)
      // The CPU first: the unit's own code (even its table) is built for the ISA.
      return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") &&
             __builtin_cpu_supports("bmi") && __builtin_cpu_supports("bmi2") && wide_kernels_avx2();
#else
      return false;
#endif
    case WideIsa::Avx512:
#if defined(__x86_64__)
      return wide_isa_available(WideIsa::Avx2) && __builtin_cpu_supports("avx512f") &&
             __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512bw") &&
             __builtin_cpu_supports("avx512dq") && wide_kernels_avx512();
#else
      return false;
#endif
  }
  return false;
}

WideIsa best_wide_isa() {
  static const WideIsa best = wide_isa_available(WideIsa::Avx512) ? WideIsa::Avx512
                              : wide_isa_available(WideIsa::Avx2)  ? WideIsa::Avx2
                                                                   : WideIsa::Scalar;
  return best;
}

void check_thread_count(uint64_t threads, const char* what) {
  if (threads > kMaxThreads)
    throw Error(fmt::format("{}: {} threads is more than the maximum of {}", what, threads, kMaxThreads));
}

void trace(const Accel& accel, std::span<const Ray> rays, std::span<Hit> hits,
           const TraceOptions& options, std::vector<RayCounters>* counters) {
  if (hits.size() != rays.size()) throw Error("trace: hits and rays differ in length");
  check_method(accel, options.method);
  check_thread_count(options.threads);
  if (wide_width(options.method) != 0) (void)wide_kernels(options.wide_isa);  // fails first
  const TraceViews v = make_trace_views(accel, options.seed);
  if (options.mode == HitMode::Closest)
    trace_mode<ClosestHit>(options.method, v, rays, hits, options.first_index, options.threads,
                           counters, options.wide_isa);
  else
    trace_mode<AnyHit>(options.method, v, rays, hits, options.first_index, options.threads,
                       counters, options.wide_isa);
}

std::vector<uint32_t> oracle_counts(const Accel& accel, std::span<const Ray> rays,
                                    std::span<const Hit> hits, uint32_t threads) {
  if (hits.size() != rays.size()) throw Error("oracle: hits and rays differ in length");
  check_thread_count(threads);
  if (accel.nodes<Layout::Bvh32>().empty() && !accel.tree.empty())
    throw Error(
        "oracle: the accel has no bvh32 layout (build it with stack-dist among its methods)");
  std::vector<uint32_t> out(rays.size(), 0);
  const Bvh32View bvh = accel.view<Layout::Bvh32>();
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
