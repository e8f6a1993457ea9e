#pragma once
// Batch tracing over ray arrays on the CPU: one thread, or all cores with oneTBB. Host only.
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "raycode/accel.hpp"
#include "raycode/geom/ray.hpp"
#include "raycode/method.hpp"
#include "raycode/traverse/tags.hpp"
#include "raycode/traverse/trace_ray.hpp"

namespace raycode {

// The instruction set of the CPU tracer's wide methods (wide4-*, wide8-*): the AVX2 or AVX-512
// code, or the portable scalar code the GPU also runs; Auto takes the best this CPU and build
// have (docs/wide.md). Every choice gives the same hits and counters; the other methods ignore
// it.
enum class WideIsa : uint32_t { Auto, Scalar, Avx2, Avx512 };
std::string_view wide_isa_id(WideIsa isa);  // "auto", "scalar", "avx2", "avx512"
// Throws Error naming the valid ids when the id is unknown.
WideIsa parse_wide_isa(std::string_view id);
// Whether this build and CPU can run isa (Auto and Scalar always can).
bool wide_isa_available(WideIsa isa);
// What Auto resolves to here: Avx512, else Avx2, else Scalar.
WideIsa best_wide_isa();

// --method auto (the default of trace, bench, render and the Python calls): the method
// choose_method picks. "auto" is no row of RAYCODE_METHODS; every caller resolves it to a real
// method before a build and records both (stats JSON "method" = chosen, "method_requested" =
// "auto").
inline constexpr std::string_view kAutoMethodId = "auto";
// A method the rule chose, and the reason its row gives (docs/methods.md, "auto").
struct MethodChoice {
  Method method = Method::StackDist;
  std::string_view reason;
};
// The rule of auto: the first row of its table (src/trace/choose_method.cpp; docs/methods.md
// prints it) for `device` whose instruction set `isa` reaches (Auto = best_wide_isa()). The
// last row of each device always matches. Before a build: which layout to make.
MethodChoice choose_method(WideIsa isa, Device device = Device::Cpu);
// The same rule for an accel already built: rows whose layout `accel` lacks are passed over
// (an accel made for other methods), ending at the first method check_method accepts.
MethodChoice choose_method(const Accel& accel, WideIsa isa, Device device = Device::Cpu);
// parse_method, plus "auto" → choose_method(isa, device).method.
Method parse_method_or_auto(std::string_view id, WideIsa isa, Device device = Device::Cpu);

struct TraceOptions {
  Method method = Method::StackDist;
  HitMode mode = HitMode::Closest;
  uint32_t threads = 0;   // 0 = all cores, else at most kMaxThreads
  uint64_t seed = 1;      // stack-random's per-ray order
  // The index of rays[0] in the whole ray set: stack-random's order depends on a ray's index, so
  // a set traced in pieces (the Python module's interruptible chunks) traces as the whole does
  // (the CPU tracer; gpu_trace traces whole sets).
  uint64_t first_index = 0;
  // The wide methods' instruction set; one this CPU or build lacks is an Error.
  WideIsa wide_isa = WideIsa::Auto;
};

// The largest explicit thread count: oneTBB's task arena crashes with more slots than this.
inline constexpr uint32_t kMaxThreads = 65536;

// Throws Error when `threads` exceeds kMaxThreads; `what` names the option in the message.
void check_thread_count(uint64_t threads, const char* what = "threads");

// Traces rays[i] into hits[i]. Rays that fail ray_problem (geom/ray.hpp) are misses; callers
// that must reject them use check_rays. Throws Error for an unknown or unavailable method
// (check_method) and for more than kMaxThreads threads. When counters is non-null it receives the per-ray counters (and the
// counting build of the method runs instead of the plain one).
void trace(const Accel& accel, std::span<const Ray> rays, std::span<Hit> hits,
           const TraceOptions& options, std::vector<RayCounters>* counters = nullptr);

// The oracle (docs/metrics.md) per ray: the number of nodes of the tree whose box the segment
// [tmin, t_hit] meets (t_hit = tmax for misses), every ancestor's box being met too. Walks the
// standard layout: Error when the accel was built without it (BuildOptions::methods).
std::vector<uint32_t> oracle_counts(const Accel& accel, std::span<const Ray> rays,
                                    std::span<const Hit> hits, uint32_t threads = 0);

// Where an accel's arrays live for the tracer: the host copy itself (trace(), the tests).
struct HostArrays {
  template <class Array>
  auto operator()(const Array& a) const { return a.data(); }
};

// An accel's arrays as trace_ray sees them. `place(array)` returns the pointer to use for one of
// the accel's arrays (a NodeArray or std::vector; the host data, or a device copy made by the
// GPU tracer); the counts and the seed come from the accel and the caller.
template <class Place = HostArrays>
TraceViews make_trace_views(const Accel& a, uint64_t seed = 1, Place&& place = {}) {
  auto count = [](const auto& array) { return static_cast<uint32_t>(array.size()); };
  TraceViews v;
  for_each_layout([&](auto tag) {
    const auto& nodes = a.template nodes<decltype(tag)::value>();
    v.layouts[decltype(tag)::value] = {place(nodes), count(nodes)};  // each array once
  });
  v.ref_tris = place(a.ref_tris);
  v.ref_prims = place(a.ref_prims);
  v.ref_count = count(a.ref_tris);
  v.tris = place(a.triangles);
  v.triangle_count = a.triangle_count;
  v.seed = seed;
  return v;
}

// Throws Error naming the first ray that ray_problem rejects: "ray <index>: <problem>".
void check_rays(std::span<const Ray> rays);

}  // namespace raycode
