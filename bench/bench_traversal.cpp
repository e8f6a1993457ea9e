// Google Benchmark: each traversal method on proc:atrium primary rays (256×192, default camera,
// SAH tree), one thread and all threads; Embree 3's rtcIntersect1 on the same rays when raycode
// is built with it (RAYCODE_EMBREE).
// Counters: rays/s (items per second) and the method's mean box tests per ray.
#include <benchmark/benchmark.h>

#include <memory>

#include "raycode/raygen.hpp"
#include "raycode/stats.hpp"
#include "raycode/trace.hpp"
#if RAYCODE_HAVE_EMBREE
#include "peer/embree_peer.hpp"
#endif

namespace {

using namespace raycode;

struct Fixture {
  Scene scene = load_scene(kDefaultScene);
  Accel accel = build_accel(scene, Builder::Sah);
  std::vector<Ray> rays;
#if RAYCODE_HAVE_EMBREE
  std::unique_ptr<peer::EmbreeScene> embree;
#endif
  Fixture() {
    RayGenOptions o;
    o.width = 256;
    o.height = 192;
    rays = generate_rays(scene, accel, o);
#if RAYCODE_HAVE_EMBREE
    embree = std::make_unique<peer::EmbreeScene>(scene);
#endif
  }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

void bm_method(benchmark::State& state, Method m) {
  const Fixture& f = fixture();
  const uint32_t threads = uint32_t(state.range(0));
  std::vector<Hit> hits(f.rays.size());
  const TraceOptions o{.method = m, .mode = HitMode::Closest, .threads = threads};
  for (auto _ : state) {
    trace(f.accel, f.rays, hits, o);
    benchmark::DoNotOptimize(hits.data());
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(f.rays.size()));
  std::vector<RayCounters> ctr;
  trace(f.accel, f.rays, hits, o, &ctr);
  state.counters["box_tests"] = summarize_counters(ctr).box_tests;
  state.counters["threads"] = resolve_threads(threads);
}

#if RAYCODE_HAVE_EMBREE
void bm_embree(benchmark::State& state) {
  const Fixture& f = fixture();
  std::vector<Hit> hits(f.rays.size());
  for (auto _ : state) {
    f.embree->trace(f.rays, hits, false, unsigned(state.range(0)));
    benchmark::DoNotOptimize(hits.data());
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(f.rays.size()));
  state.counters["threads"] = resolve_threads(uint32_t(state.range(0)));
}
#endif

// Every method but brute (O(N) per ray; its cost says nothing about traversal order).
const bool registered = [] {
  for (Method m : methods_on(Device::Cpu)) {
    if (m == Method::Brute) continue;
    benchmark::RegisterBenchmark(("primary/" + std::string(method_id(m))).c_str(), bm_method, m)
        ->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->UseRealTime();
  }
#if RAYCODE_HAVE_EMBREE
  benchmark::RegisterBenchmark("primary/embree-rtcIntersect1", bm_embree)
      ->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->UseRealTime();
#endif
  return true;
}();

}  // namespace

BENCHMARK_MAIN();
