// Agreement with Embree 3 (robust mode) on Sponza: primary and diffuse rays (≥ 10^5 each),
// closest hit: same hit/miss and t within 1e-4 relative; shadow rays, any hit: same occlusion.
#include <gtest/gtest.h>

#if RAYCODE_HAVE_EMBREE
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "peer/embree_peer.hpp"
#include "raycode/raygen.hpp"
#include "raycode/trace.hpp"
#include "support.hpp"

using namespace raycode;

namespace {

struct Disagreement {
  size_t hit_miss = 0, t_far = 0;  // unexplained by rounding (below)
  size_t grazing = 0;              // t differs beyond 1e-4 on a grazing hit
  size_t embree_off = 0;           // t differs beyond 1e-4 where raycode's is the exact one
  size_t near_origin = 0;          // any-hit: hit/miss differs only for hits just past tmin
};

// Closest hit: same hit/miss, and t within 1e-4 relative except for grazing hits (|cos| < 1e-3
// between the ray and either triangle's normal, where the distance is ill-conditioned) and where
// raycode's t is the exact distance (within one float rounding) and Embree's is not. Any hit: same occlusion, except for rays
// whose closest hit (raycode's or Embree's) lies within 16 · tmin (rounding at the ray's start, where watertight and
// Embree's test legitimately differ). Disagreements are printed.
Disagreement compare(const Scene& scene, const std::vector<Ray>& rays, const std::vector<Hit>& ours,
                     const std::vector<Hit>& theirs, const std::vector<Hit>* closest,
                     const std::vector<Hit>* embree_closest, const char* what) {
  Disagreement d;
  for (size_t i = 0; i < rays.size(); ++i) {
    const Hit& a = ours[i];
    const Hit& b = theirs[i];
    if (a.is_hit() != b.is_hit()) {
      const float near = 16.f * rays[i].tmin;
      if (closest && (((*closest)[i].is_hit() && (*closest)[i].t <= near) ||
                      ((*embree_closest)[i].is_hit() && (*embree_closest)[i].t <= near))) {
        ++d.near_origin;
        continue;
      }
      if (++d.hit_miss <= 10)
        std::printf("%s ray %zu: raycode %s (t %g prim %u), embree %s (t %g prim %u), tmin %g\n", what, i,
                    a.is_hit() ? "hit" : "miss", a.t, a.prim, b.is_hit() ? "hit" : "miss", b.t, b.prim,
                    rays[i].tmin);
      continue;
    }
    if (closest || !a.is_hit()) continue;  // any hit: t is not defined
    if (std::fabs(a.t - b.t) <= 1e-4f * std::max(std::fabs(a.t), std::fabs(b.t))) continue;
    const test::ExactPlaneT ea = test::exact_plane_t(scene.triangles[a.prim], rays[i]);
    const test::ExactPlaneT eb = test::exact_plane_t(scene.triangles[b.prim], rays[i]);
    if (!(ea.cos_theta >= 1e-3) || !(eb.cos_theta >= 1e-3)) {
      ++d.grazing;
      continue;
    }
    if (std::fabs(a.t - ea.t) <= 0x1p-23 * ea.t && ea.t <= eb.t * (1 + 1e-6)) {
      ++d.embree_off;  // raycode's t is the exact distance to the nearer triangle
      continue;
    }
    if (++d.t_far <= 10)
      std::printf("%s ray %zu: t %.9g (prim %u) vs embree %.9g (prim %u)\n", what, i, a.t, a.prim, b.t, b.prim);
  }
  std::printf("%s: %zu rays; disagreements: %zu hit/miss, %zu t; explained: %zu grazing t, %zu "
              "Embree's t off the exact distance, %zu near the origin\n",
              what, rays.size(), d.hit_miss, d.t_far, d.grazing, d.embree_off, d.near_origin);
  return d;
}

}  // namespace

TEST(Embree, AgreesOnSponza) {
  const auto path = test::shared_scene("dabrovic_sponza.obj.gz");
  if (path.empty()) GTEST_SKIP() << "../shared/scenes/dabrovic_sponza.obj.gz is absent: skipped";
  const Scene scene = load_scene(path.string());
  ASSERT_GT(scene.triangles.size(), 60000u);
  const Accel accel = build_accel(scene, Builder::Sah);
  const peer::EmbreeScene embree(scene);

  RayGenOptions o;
  o.camera = test::sponza_camera();
  o.width = 640;
  o.height = 480;
  o.seed = 3;
  for (RayKind kind : {RayKind::Primary, RayKind::Diffuse, RayKind::Shadow}) {
    o.kind = kind;
    const std::vector<Ray> rays = generate_rays(scene, accel, o);
    const bool any = kind == RayKind::Shadow;
    if (!any) {
      ASSERT_GE(rays.size(), 100000u);
    }
    std::vector<Hit> ours(rays.size()), theirs(rays.size());
    trace(accel, rays, ours, {.method = Method::StackDist, .mode = any ? HitMode::Any : HitMode::Closest});
    embree.trace(rays, theirs, any, 0);
    size_t hits = 0;
    for (const Hit& h : ours) hits += h.is_hit();
    EXPECT_GT(hits, rays.size() / 10) << ray_kind_id(kind);
    std::vector<Hit> closest, embree_closest;
    if (any) {
      closest.resize(rays.size());
      embree_closest.resize(rays.size());
      trace(accel, rays, closest, {.method = Method::StackDist, .mode = HitMode::Closest});
      embree.trace(rays, embree_closest, false, 0);
    }
    const Disagreement d = compare(scene, rays, ours, theirs, any ? &closest : nullptr,
                                   any ? &embree_closest : nullptr,
                                   std::string(ray_kind_id(kind)).c_str());
    EXPECT_EQ(d.hit_miss, 0u) << ray_kind_id(kind);
    EXPECT_EQ(d.t_far, 0u) << ray_kind_id(kind);
    // Rounding-explained cases stay rare: at most 1e-3 of the rays.
    EXPECT_LE(d.grazing + d.near_origin, rays.size() / 1000) << ray_kind_id(kind);
  }
}

#else

TEST(Embree, AgreesOnSponza) {
  GTEST_SKIP() << "raycode was built without Embree 3 (RAYCODE_EMBREE=OFF, or AUTO and not found): skipped";
}

#endif  // RAYCODE_HAVE_EMBREE
