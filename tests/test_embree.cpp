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
  size_t ill_conditioned = 0;      // t differs beyond 1e-4 but both are within rounding of exact
  size_t near_origin = 0;          // any-hit: hit/miss differs only for hits just past tmin
};

double max_abs(Vec3f v) { return std::max({std::fabs(v.x), std::fabs(v.y), std::fabs(v.z)}); }

// The exact (double) distance to the plane of `tri`, and a bound on the error of any float
// evaluation of it: coordinates carry rounding of ~2^-24 of their magnitude, amplified by
// 1/|cos θ| for a ray at angle θ to the normal (grazing rays are ill-conditioned).
struct PlaneT {
  double t, err;
};
PlaneT plane_t(const Triangle& tri, const Ray& r) {
  const double ox = r.org.x, oy = r.org.y, oz = r.org.z, dx = r.dir.x, dy = r.dir.y, dz = r.dir.z;
  const double ax = tri.v1.x - double(tri.v0.x), ay = tri.v1.y - double(tri.v0.y), az = tri.v1.z - double(tri.v0.z);
  const double bx = tri.v2.x - double(tri.v0.x), by = tri.v2.y - double(tri.v0.y), bz = tri.v2.z - double(tri.v0.z);
  const double nx = ay * bz - az * by, ny = az * bx - ax * bz, nz = ax * by - ay * bx;
  const double nd = nx * dx + ny * dy + nz * dz;
  const double t = (nx * (tri.v0.x - ox) + ny * (tri.v0.y - oy) + nz * (tri.v0.z - oz)) / nd;
  const double nlen = std::sqrt(nx * nx + ny * ny + nz * nz), dlen = std::sqrt(dx * dx + dy * dy + dz * dz);
  const double cos_theta = std::fabs(nd) / (nlen * dlen);
  const double mag = max_abs(r.org) + std::max({max_abs(tri.v0), max_abs(tri.v1), max_abs(tri.v2)});
  return {t, 64.0 * 0x1p-24 * mag / (dlen * cos_theta)};
}

// Closest hit: same hit/miss, and t within 1e-4 relative, or else (same prim) both within the
// float rounding bound of the exact plane distance. Any hit: same occlusion, except for rays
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
    if (a.prim == b.prim) {
      const PlaneT p = plane_t(scene.triangles[a.prim], rays[i]);
      if (std::fabs(a.t - p.t) <= p.err && std::fabs(b.t - p.t) <= p.err) {
        ++d.ill_conditioned;
        continue;
      }
    }
    if (++d.t_far <= 10)
      std::printf("%s ray %zu: t %.9g (prim %u) vs embree %.9g (prim %u)\n", what, i, a.t, a.prim, b.t, b.prim);
  }
  std::printf("%s: %zu rays; disagreements: %zu hit/miss, %zu t; explained by rounding: %zu grazing t, "
              "%zu near the origin\n", what, rays.size(), d.hit_miss, d.t_far, d.ill_conditioned, d.near_origin);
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
    EXPECT_LE(d.ill_conditioned + d.near_origin, rays.size() / 1000) << ray_kind_id(kind);
  }
}

#else

TEST(Embree, AgreesOnSponza) {
  GTEST_SKIP() << "raycode was built without Embree 3 (RAYCODE_EMBREE=OFF, or AUTO and not found): skipped";
}

#endif  // RAYCODE_HAVE_EMBREE
