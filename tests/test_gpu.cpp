// The CUDA kernels against the CPU tracer: the same header per method, so the same hits.
// Skips with a message when raycode was built without CUDA or no device is present.
#include <gtest/gtest.h>

#include "raycode/core/error.hpp"
#include "raycode/gpu.hpp"
#include "raycode/trace.hpp"
#include "support.hpp"

using namespace raycode;

TEST(Gpu, EveryMethodMatchesCpu) {
  std::string why;
  if (!gpu_available(&why)) GTEST_SKIP() << "GPU tests skipped: " << why;
  for (const auto& ns : test::adversarial_scenes()) {
    const std::vector<Ray> rays = test::test_rays(ns.scene, 2000);
    for (Builder b : {Builder::Sah, Builder::Sbvh}) {
      const Accel accel = build_accel(ns.scene, b);
      for (Method m : all_methods())
        for (HitMode mode : {HitMode::Closest, HitMode::Any}) {
          std::vector<Hit> cpu(rays.size()), gpu(rays.size());
          const TraceOptions opt{.method = m, .mode = mode, .threads = 1};
          trace(accel, rays, cpu, opt);
          gpu_trace(accel, rays, gpu, opt);
          size_t bad = 0;
          for (size_t i = 0; i < rays.size(); ++i) {
            const bool same = cpu[i].is_hit() == gpu[i].is_hit() &&
                              (!cpu[i].is_hit() || mode == HitMode::Any ||
                               (cpu[i].t == gpu[i].t && cpu[i].prim == gpu[i].prim));
            bad += !same;
          }
          EXPECT_EQ(bad, 0u) << ns.name << " " << builder_id(b) << " " << method_id(m) << " "
                             << hit_mode_id(mode);
        }
    }
  }
}

TEST(Gpu, ReportsWhyWhenUnavailable) {
  std::string why;
  if (gpu_available(&why)) GTEST_SKIP() << "a GPU is present: " << gpu_name();
  EXPECT_FALSE(why.empty());
  const Accel accel =
      build_accel(Scene{"one", {{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}}}, Builder::Sah);
  std::vector<Ray> rays(1);
  rays[0].dir = {0, 0, 1};
  std::vector<Hit> hits(1);
  EXPECT_THROW(gpu_trace(accel, rays, hits, {}), Error);
}

// An unknown method, or one whose layout the accel lacks, is the same Error on both devices
// (checked before the device is, so this runs with or without a GPU).
TEST(Gpu, BadMethodFailsAsOnCpu) {
  Accel accel = build_accel(test::adversarial_scenes().at(1).scene, Builder::Sah);
  std::vector<Ray> rays(1);
  rays[0].dir = {0, 0, 1};
  std::vector<Hit> hits(1);
  auto message = [&](auto&& run) -> std::string {
    try {
      run();
    } catch (const Error& e) {
      return e.what();
    }
    return "no error";
  };
  const TraceOptions unknown{.method = static_cast<Method>(kMethodCount + 3)};
  const std::string cpu = message([&] { trace(accel, rays, hits, unknown); });
  EXPECT_NE(cpu.find("unknown method"), std::string::npos) << cpu;
  EXPECT_EQ(message([&] { gpu_trace(accel, rays, hits, unknown); }), cpu);
  EXPECT_THROW((void)accel.layout_nodes(unknown.method), Error);
  accel.skip_fixed.clear();
  const TraceOptions skip{.method = Method::SkipFixed};
  const std::string cpu_skip = message([&] { trace(accel, rays, hits, skip); });
  EXPECT_NE(cpu_skip.find("'skip-fixed' is unavailable"), std::string::npos) << cpu_skip;
  EXPECT_EQ(message([&] { gpu_trace(accel, rays, hits, skip); }), cpu_skip);
}
