// The procedural scenes (names, spec errors, determinism, the atrium's shape) and the shared
// benchmark scenes that the tests use (skipped, saying so, when ../shared/scenes is absent).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "raycode/core/error.hpp"
#include "raycode/geom/watertight.hpp"
#include "raycode/scene.hpp"
#include "scene_files.hpp"
#include "support.hpp"

namespace raycode {
namespace {

namespace fs = std::filesystem;
using test::expect_error;

uint64_t scene_hash(const Scene& s) { return test::triangles_hash(s.triangles); }

// ---- procedural scenes --------------------------------------------------------------------

TEST(SceneProcedural, NamesAndSpecErrors) {
  EXPECT_EQ(procedural_scene_names(), (std::vector<std::string>{"atrium", "soup", "spheres", "terrain"}));
  EXPECT_EQ(std::string(kDefaultScene), "proc:atrium");
  expect_error([] { load_scene("proc:teapot"); }, {"teapot", "atrium", "soup", "spheres", "terrain"}, "unknown name");
  expect_error([] { make_procedural_scene("teapot"); }, {"teapot", "atrium"}, "unknown name (direct)");
  expect_error([] { load_scene("proc:atrium:abc"); }, {"proc:atrium:abc", "positive integer"}, "non-numeric size");
  expect_error([] { load_scene("proc:atrium:"); }, {"positive integer"}, "empty size");
  expect_error([] { load_scene("proc:soup:-5"); }, {"positive integer"}, "negative size");
  expect_error([] { load_scene("proc:soup:99999999999999"); }, {"too large"}, "huge size");
  expect_error([] { make_procedural_scene("terrain", 50'000'001); }, {"too large"}, "over the limit");
  EXPECT_EQ(load_scene("proc:soup:123").name, "proc:soup:123");
}

TEST(SceneProcedural, DeterministicFiniteAndSized) {
  const std::pair<const char*, uint32_t> defaults[] = {
      {"atrium", 70'000}, {"soup", 10'000}, {"spheres", 50'000}, {"terrain", 65'000}};
  for (auto [name, def] : defaults) {
    SCOPED_TRACE(name);
    const Scene a = load_scene(std::string("proc:") + name), b = make_procedural_scene(name, 0);
    EXPECT_EQ(scene_hash(a), scene_hash(b)) << "not deterministic";
    EXPECT_GE(a.triangles.size(), def / 2);
    EXPECT_LE(a.triangles.size(), def * 2);
    EXPECT_NO_THROW(check_scene(a));
    EXPECT_FALSE(a.bounds().is_empty());
    for (uint32_t size : {2'000u, 30'000u}) {
      const Scene s = make_procedural_scene(name, size);
      EXPECT_GE(s.triangles.size(), size / 2) << size;
      EXPECT_LE(s.triangles.size(), size * 2) << size;
      EXPECT_NO_THROW(check_scene(s));
      EXPECT_EQ(scene_hash(s), scene_hash(make_procedural_scene(name, size)));
      double area = 0;
      for (const Triangle& t : s.triangles) area += t.area();
      EXPECT_GT(area, 0.0);
    }
  }
  EXPECT_EQ(make_procedural_scene("soup", 12'345).triangles.size(), 12'345u);
}

// First hit of a ray against every triangle (no acceleration structure needed here).
Hit brute_hit(const Scene& s, Ray r) {
  const WatertightRay w = make_watertight_ray(r);
  Hit best;
  for (size_t i = 0; i < s.triangles.size(); ++i) {
    const TriangleHit h = intersect_triangle(s.triangles[i], w, r.tmin, best.t);
    if (h.hit) best = {h.t, uint32_t(i), h.u, h.v};
  }
  return best;
}

TEST(SceneProcedural, AtriumIsAnInteriorAroundAnOpenCourtyard) {
  const Scene s = make_procedural_scene("atrium");
  const Box3f b = s.bounds();
  EXPECT_NEAR(b.extent().x, 36.f, 1.f);
  EXPECT_NEAR(b.extent().y, 16.f, 1.f);
  EXPECT_NEAR(b.extent().z, 16.f, 1.f);
  const Vec3f c = b.center();
  // The centre is in free space: straight up it escapes through the roof opening ...
  EXPECT_FALSE(brute_hit(s, {c, 0.f, {0, 1, 0}, INFINITY}).is_hit());
  EXPECT_FALSE(brute_hit(s, {c, 0.f, {0.2f, 1, 0.1f}, INFINITY}).is_hit());
  // ... straight down it meets the floor, and sideways it is enclosed.
  const Hit down = brute_hit(s, {c, 0.f, {0, -1, 0}, INFINITY});
  ASSERT_TRUE(down.is_hit());
  EXPECT_NEAR(down.t, c.y - b.lo.y, 1e-3f * b.extent().y);
  for (Vec3f d : {Vec3f{1, 0, 0}, Vec3f{-1, 0, 0}, Vec3f{0, 0, 1}, Vec3f{0, 0, -1}, Vec3f{1, -0.1f, 1}})
    EXPECT_TRUE(brute_hit(s, {c, 0.f, d, INFINITY}).is_hit());
  // From the default camera region (inside, near one end, looking along the long axis) the
  // view is blocked by geometry (it is an interior, not an open scene).
  const Vec3f eye{b.lo.x + 0.1f * b.extent().x, b.lo.y + 0.15f * b.extent().y, c.z};
  EXPECT_TRUE(brute_hit(s, {eye, 0.f, {1, 0, 0}, INFINITY}).is_hit());
}

// ---- shared benchmark scenes --------------------------------------------------------------

TEST(SceneShared, Sponza) {
  const fs::path p = test::shared_scene("dabrovic_sponza.obj.gz");
  if (p.empty()) GTEST_SKIP() << "dabrovic_sponza.obj.gz not in ../shared/scenes";
  const Scene s = load_scene(p.string());
  EXPECT_EQ(s.triangles.size(), 66'454u);
  const Box3f b = s.bounds();
  EXPECT_NEAR(b.lo.x, -17.40f, 0.01f);
  EXPECT_NEAR(b.lo.y, -0.91f, 0.01f);
  EXPECT_NEAR(b.lo.z, -7.80f, 0.01f);
  EXPECT_NEAR(b.hi.x, 17.42f, 0.01f);
  EXPECT_NEAR(b.hi.y, 15.65f, 0.01f);
  EXPECT_NEAR(b.hi.z, 7.80f, 0.01f);
  // Through the cache: the same triangles, bit for bit.
  const fs::path cache = test::temp_dir("scene-sponza-cache");
  const Scene c1 = load_scene(p.string(), cache), c2 = load_scene(p.string(), cache);
  EXPECT_EQ(scene_hash(c1), scene_hash(s));
  EXPECT_EQ(scene_hash(c2), scene_hash(s));
}

TEST(SceneShared, Bunny) {
  const fs::path p = test::shared_scene("stanford_bunny_bun_zipper.ply.gz");
  if (p.empty()) GTEST_SKIP() << "stanford_bunny_bun_zipper.ply.gz not in ../shared/scenes";
  const Scene s = load_scene(p.string());
  EXPECT_EQ(s.triangles.size(), 69'451u);
  const Box3f b = s.bounds();
  EXPECT_NEAR(b.lo.x, -0.0947f, 1e-4f);
  EXPECT_NEAR(b.hi.y, 0.1873f, 1e-4f);
}

}  // namespace
}  // namespace raycode
