// Every builder × method against brute on the adversarial scene set, closest and any-hit.
#include <gtest/gtest.h>

#include <thread>

#include "raycode/raygen.hpp"
#include "raycode/trace.hpp"
#include "support.hpp"

using namespace raycode;

TEST(Traversal, EveryBuilderAndMethodMatchesBrute) {
  for (const auto& ns : test::adversarial_scenes()) {
    const std::vector<Ray> rays = test::test_rays(ns.scene, 3000);
    for (Builder b : {Builder::Sah, Builder::Median, Builder::Sbvh}) {
      const Accel accel = build_accel(ns.scene, b);
      const std::vector<Hit> brute = test::brute_hits(accel, rays);
      for (Method m : methods_on(Device::Cpu))
        for (HitMode mode : {HitMode::Closest, HitMode::Any})
          EXPECT_EQ(test::compare_with_brute(accel, rays, brute, m, mode,
                                             ns.name + "/" + std::string(builder_id(b))),
                    0u);
    }
  }
}

// One Accel traced by many threads at once gives each thread the hits of a lone trace. The
// Accel is built in parallel and a quarter of the threads trace with oneTBB tasks of their own, so
// a ThreadSanitizer run (`make test-tsan`) checks both the sharing of the Accel and the builder's
// and tracer's tasks.
TEST(Traversal, OneAccelTracedFromManyThreadsAtOnce) {
  // Big enough for every parallel part of the build (set-up and binning in chunks, subtrees).
  const Scene scene = make_procedural_scene("soup", 20000);
  const std::vector<Ray> rays = test::test_rays(scene, 500);
  const Accel accel = build_accel(scene, Builder::Sah);
  const std::vector<Method> methods = methods_on(Device::Cpu);
  std::vector<std::vector<Hit>> expected(methods.size(), std::vector<Hit>(rays.size()));
  for (size_t m = 0; m < methods.size(); ++m)
    trace(accel, rays, expected[m], {.method = methods[m], .threads = 1});
  size_t hits = 0;
  for (const Hit& h : expected[0]) hits += h.is_hit();
  ASSERT_GT(hits, rays.size() / 10);
  constexpr int kThreads = 8;
  std::vector<std::vector<std::vector<Hit>>> got(kThreads);
  std::vector<std::thread> pool;
  for (int t = 0; t < kThreads; ++t)
    pool.emplace_back([&, t] {
      got[t].assign(methods.size(), std::vector<Hit>(rays.size()));
      // Each thread starts at a different method, so different traversals run side by side.
      for (size_t j = 0; j < methods.size(); ++j) {
        const size_t m = (j + size_t(t)) % methods.size();
        trace(accel, rays, got[t][m], {.method = methods[m], .threads = t % 4 ? 1u : 2u});
      }
    });
  for (std::thread& th : pool) th.join();
  for (int t = 0; t < kThreads; ++t)
    for (size_t m = 0; m < methods.size(); ++m)
      for (size_t i = 0; i < rays.size(); ++i) {
        const Hit& a = got[t][m][i];
        const Hit& b = expected[m][i];
        ASSERT_TRUE(a.is_hit() == b.is_hit() && (!a.is_hit() || (a.t == b.t && a.prim == b.prim)))
            << "thread " << t << " method " << method_id(methods[m]) << " ray " << i;
      }
}

// Every traversal finds the hits stack-dist finds (which agree with Embree: tests/test_embree.cpp):
// the same t, bit for bit, for closest hits, and the same hit/miss for any-hit, on Sponza with SAH
// and SBVH.
TEST(Traversal, EveryMethodFindsTheHitsOfStackDistOnSponza) {
  const auto path = test::shared_scene("dabrovic_sponza.obj.gz");
  if (path.empty()) GTEST_SKIP() << "../shared/scenes/dabrovic_sponza.obj.gz is absent: skipped";
  const Scene scene = load_scene(path.string());
  for (Builder b : {Builder::Sah, Builder::Sbvh}) {
    const Accel accel = build_accel(scene, b);
    RayGenOptions o;
    o.camera = test::sponza_camera();
    o.width = 200;
    o.height = 150;
    o.seed = 5;
    for (RayKind kind : {RayKind::Primary, RayKind::Diffuse, RayKind::Inside}) {
      o.kind = kind;
      const std::vector<Ray> rays = generate_rays(scene, accel, o);
      for (HitMode mode : {HitMode::Closest, HitMode::Any}) {
        std::vector<Hit> ref(rays.size()), got(rays.size());
        trace(accel, rays, ref, {.method = Method::StackDist, .mode = mode});
        for (Method m : methods_on(Device::Cpu)) {
          if (m == Method::Brute || m == Method::StackDist) continue;
          trace(accel, rays, got, {.method = m, .mode = mode});
          size_t differ = 0;
          for (size_t i = 0; i < rays.size(); ++i)
            differ += mode == HitMode::Closest ? got[i].t != ref[i].t
                                               : got[i].is_hit() != ref[i].is_hit();
          EXPECT_EQ(differ, 0u) << method_id(m) << " " << builder_id(b) << " " << ray_kind_id(kind)
                                << " " << hit_mode_id(mode);
        }
      }
    }
  }
}
