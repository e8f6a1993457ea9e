// Every builder × method against brute on the adversarial scene set, closest and any-hit.
#include <gtest/gtest.h>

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
      for (Method m : all_methods())
        for (HitMode mode : {HitMode::Closest, HitMode::Any})
          EXPECT_EQ(test::compare_with_brute(accel, rays, brute, m, mode,
                                             ns.name + "/" + std::string(builder_id(b))),
                    0u);
    }
  }
}

// Every traversal finds the hits stack-dist finds (which agree with Embree: tests/test_embree.cpp): the same t,
// bit for bit, for closest hits, and the same hit/miss for any-hit, on Sponza with SAH and SBVH.
TEST(Traversal, EveryMethodFindsTheHitsOfStackDistOnSponza) {
  const auto path = test::shared_scene("dabrovic_sponza.obj.gz");
  if (path.empty()) GTEST_SKIP() << "../shared/scenes/dabrovic_sponza.obj.gz is absent: skipped";
  const Scene scene = load_scene(path.string());
  for (Builder b : {Builder::Sah, Builder::Sbvh}) {
    const Accel accel = build_accel(scene, b);
    RayGenOptions o;
    o.camera = {{-14.f, 3.f, 0.f}, {0.f, 4.5f, 0.f}, {0.f, 1.f, 0.f}, 65.f};
    o.width = 200;
    o.height = 150;
    o.seed = 5;
    for (RayKind kind : {RayKind::Primary, RayKind::Diffuse, RayKind::Inside}) {
      o.kind = kind;
      const std::vector<Ray> rays = generate_rays(scene, accel, o);
      for (HitMode mode : {HitMode::Closest, HitMode::Any}) {
        std::vector<Hit> ref(rays.size()), got(rays.size());
        trace(accel, rays, ref, {.method = Method::StackDist, .mode = mode});
        for (Method m : all_methods()) {
          if (m == Method::Brute || m == Method::StackDist) continue;
          trace(accel, rays, got, {.method = m, .mode = mode});
          size_t differ = 0;
          for (size_t i = 0; i < rays.size(); ++i)
            differ += mode == HitMode::Closest ? got[i].t != ref[i].t
                                               : got[i].is_hit() != ref[i].is_hit();
          EXPECT_EQ(differ, 0u) << method_id(m) << " " << builder_id(b) << " "
                                << ray_kind_id(kind) << " " << hit_mode_id(mode);
        }
      }
    }
  }
}
