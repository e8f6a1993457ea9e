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
          // gpu-stack-aila has no CPU run: its hits are stack-dist's (the same closest t).
          const bool cpu_runs = runs_on(m, Device::Cpu);
          std::vector<Hit> cpu(rays.size()), gpu(rays.size()), gpu_counted(rays.size());
          std::vector<RayCounters> cpu_c, gpu_c;
          const TraceOptions opt{.method = m, .mode = mode, .threads = 1};
          trace(accel, rays, cpu, cpu_runs ? opt : TraceOptions{.method = Method::StackDist, .mode = mode, .threads = 1},
                &cpu_c);
          gpu_trace(accel, rays, gpu, opt);
          gpu_trace(accel, rays, gpu_counted, opt, 1, &gpu_c);
          ASSERT_EQ(gpu_c.size(), rays.size());
          size_t bad = 0, bad_counters = 0;
          for (size_t i = 0; i < rays.size(); ++i) {
            const bool same = cpu[i].is_hit() == gpu[i].is_hit() &&
                              (!cpu[i].is_hit() || mode == HitMode::Any ||
                               (cpu[i].t == gpu[i].t && (!cpu_runs || cpu[i].prim == gpu[i].prim)));
            bad += !same;
            bad += gpu_counted[i].t != gpu[i].t || gpu_counted[i].prim != gpu[i].prim;
            // The counters: the same header, so the same numbers, but for gpu-stack-aila, whose
            // speculation depends on the warp: there only its own invariant.
            const RayCounters& c = gpu_c[i];
            if (cpu_runs)
              bad_counters += c.node_visits != cpu_c[i].node_visits ||
                              c.box_tests != cpu_c[i].box_tests || c.tri_tests != cpu_c[i].tri_tests ||
                              c.parent_steps != cpu_c[i].parent_steps ||
                              c.box_beside != cpu_c[i].box_beside ||
                              c.box_behind != cpu_c[i].box_behind ||
                              c.box_beyond != cpu_c[i].box_beyond;
            else
              bad_counters += c.box_tests != 2 * c.node_visits;
          }
          EXPECT_EQ(bad, 0u) << ns.name << " " << builder_id(b) << " " << method_id(m) << " "
                             << hit_mode_id(mode);
          EXPECT_EQ(bad_counters, 0u) << ns.name << " " << builder_id(b) << " " << method_id(m)
                                      << " " << hit_mode_id(mode) << " counters";
        }
    }
  }
}

// The CPU refuses the GPU-only method with the message the CLI shows; gpu_trace accepts it
// (and, with no device, fails for the device's reason instead).
TEST(Gpu, GpuOnlyMethodIsRefusedOnTheCpu) {
  const Accel accel = build_accel(test::adversarial_scenes().at(1).scene, Builder::Sah);
  std::vector<Ray> rays(1);
  rays[0].dir = {0, 0, 1};
  std::vector<Hit> hits(1);
  const TraceOptions aila{.method = Method::GpuStackAila};
  EXPECT_THROW(trace(accel, rays, hits, aila), Error);
  std::string why;
  if (gpu_available(&why)) {
    EXPECT_NO_THROW(gpu_trace(accel, rays, hits, aila));
  } else {
    try {
      gpu_trace(accel, rays, hits, aila);
      ADD_FAILURE() << "gpu_trace ran without a device";
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()).find("GPU only"), std::string::npos) << e.what();
    }
  }
}

TEST(Gpu, ReportsWhyWhenUnavailable) {
  std::string why;
  if (gpu_available(&why)) GTEST_SKIP() << "a GPU is present: " << gpu_name();
  EXPECT_FALSE(why.empty());
  const Accel accel =
      build_accel(Scene{"one", {{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}}, {}, {}}, Builder::Sah);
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
  accel.nodes<Layout::SkipFixed>().clear();
  const TraceOptions skip{.method = Method::SkipFixed};
  const std::string cpu_skip = message([&] { trace(accel, rays, hits, skip); });
  EXPECT_NE(cpu_skip.find("'skip-fixed' is unavailable"), std::string::npos) << cpu_skip;
  EXPECT_EQ(message([&] { gpu_trace(accel, rays, hits, skip); }), cpu_skip);
}
