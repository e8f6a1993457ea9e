// Every builder × method against brute on the adversarial scene set, closest and any-hit.
#include <gtest/gtest.h>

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
