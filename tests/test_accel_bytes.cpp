// Accels and scenes as bytes (pickling): a round trip traces the same hits bit for bit with
// every CPU method, rebuilds nothing, and damaged or foreign bytes are an Error, never a crash.
// Layouts added later (add_layouts) trace as those made by build_accel.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "raycode/accel.hpp"
#include "raycode/core/error.hpp"
#include "raycode/method.hpp"
#include "raycode/trace.hpp"
#include "support.hpp"

namespace raycode {
namespace {

std::vector<Hit> hits_of(const Accel& a, const std::vector<Ray>& rays, Method m, HitMode mode) {
  std::vector<Hit> out(rays.size());
  trace(a, rays, out, {.method = m, .mode = mode, .threads = 2});
  return out;
}

// Bit for bit: t, prim, u and v of every hit.
void expect_same_hits(const std::vector<Hit>& a, const std::vector<Hit>& b,
                      const std::string& what) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(Hit)), 0) << what;
}

void expect_error(const std::string& bytes, const Scene& scene, const std::string& part) {
  try {
    (void)accel_from_bytes(bytes, scene);
    ADD_FAILURE() << "accepted bytes that should hold '" << part << "'";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

TEST(AccelBytes, RoundTripTracesTheSameHitsWithEveryMethod) {
  for (const auto& [name, scene] : test::adversarial_scenes()) {
    for (Builder b : {Builder::Sah, Builder::Sbvh}) {
      const Accel a = build_accel(scene, b);
      const std::string bytes = accel_to_bytes(a, scene);
      const Accel r = accel_from_bytes(bytes, scene);
      EXPECT_EQ(accel_to_bytes(r, scene), bytes) << name;  // nothing lost, nothing added
      EXPECT_EQ(r.stats.nodes, a.stats.nodes);
      EXPECT_EQ(r.stats.sah_cost, a.stats.sah_cost);
      const std::vector<Ray> rays = test::test_rays(scene, 300);
      for (Method m : methods_on(Device::Cpu)) {
        ASSERT_EQ(has_layout(r, m), has_layout(a, m)) << name << " " << method_id(m);
        if (!a.layouts[layout_of(m)].unavailable.empty()) continue;
        for (HitMode mode : {HitMode::Closest, HitMode::Any})
          expect_same_hits(hits_of(a, rays, m, mode), hits_of(r, rays, m, mode),
                           name + " " + std::string(method_id(m)));
      }
    }
  }
}

// A wide-only accel frees its per-reference triangles; its bytes hold no triangles at all, and
// a layout added after the round trip is made from the scene and traces as one built at once.
TEST(AccelBytes, WideOnlyAccelsStayCompactAndGrowOnDemand) {
  const Scene scene = make_procedural_scene("atrium", 20000);
  BuildOptions o;
  o.methods = {Method::Wide8Stack};
  const Accel a = build_accel(scene, Builder::Sah, o);
  EXPECT_TRUE(a.ref_tris.empty());
  const std::string bytes = accel_to_bytes(a, scene);
  const uint64_t tree = a.tree.nodes.size() * 44 + a.tree.refs.size() * 4;
  EXPECT_LT(bytes.size(), tree + a.layout_bytes(Method::Wide8Stack) +
                              a.triangle_bytes(Method::Wide8Stack) + 4096);
  Accel r = accel_from_bytes(bytes, scene);
  EXPECT_TRUE(r.ref_tris.empty());
  EXPECT_FALSE(has_layout(r, Method::StackDist));
  const Accel all = build_accel(scene, Builder::Sah);
  const std::vector<Ray> rays = test::test_rays(scene, 500);
  for (Method m : {Method::StackDist, Method::RaycodeGeo, Method::Wide4Stack, Method::Brute}) {
    add_layouts(r, scene, {m});
    EXPECT_TRUE(has_layout(r, m));
    expect_same_hits(hits_of(all, rays, m, HitMode::Closest), hits_of(r, rays, m, HitMode::Closest),
                     std::string(method_id(m)) + " added later");
  }
  // The wide8 layout read back is the one it had, untouched by the blocks made again for wide4.
  expect_same_hits(hits_of(all, rays, Method::Wide8Stack, HitMode::Closest),
                   hits_of(r, rays, Method::Wide8Stack, HitMode::Closest), "wide8 after wide4");
  EXPECT_THROW(add_layouts(r, make_procedural_scene("soup", 10), {Method::SkipFixed}), Error);
}

TEST(AccelBytes, DamagedOrForeignBytesAreRefused) {
  const Scene scene = make_procedural_scene("soup", 800);
  const std::string good = accel_to_bytes(build_accel(scene, Builder::Sah), scene);
  // Every truncation: a clear Error, never a crash or an accel.
  for (size_t n = 0; n < good.size(); n += 1 + n / 7) expect_error(good.substr(0, n), scene, "");
  expect_error(good.substr(0, 10), scene, "truncated");
  expect_error(good.substr(0, good.size() - 1), scene, "truncated");
  expect_error(good + "x", scene, "oversized");
  std::string flipped = good;
  flipped[good.size() / 2] ^= 0x20;
  expect_error(flipped, scene, "checksum");
  std::string magic = good;
  magic[0] = 'X';
  expect_error(magic, scene, "bad magic");
  std::string version = good;
  version[8] = 9;
  expect_error(version, scene, "unsupported accel data version 9");
  expect_error(scene_to_bytes(scene), scene, "bad magic");  // a scene's bytes are no accel's
  Scene other = scene;
  other.triangles[5].v1.x += 1.f;
  expect_error(good, other, "another scene");
  expect_error(good, make_procedural_scene("soup", 801), "another scene");
}

TEST(AccelBytes, WideBlocksMustHoldTheScenesTriangles) {
  const Scene scene = make_procedural_scene("soup", 800);
  Accel a = build_accel(scene, Builder::Sah, {.methods = {Method::Wide8Stack}});
  ASSERT_FALSE(a.nodes<Layout::WideBlocks>().empty());
  const std::string good = accel_to_bytes(a, scene);
  EXPECT_NO_THROW(accel_from_bytes(good, scene));
  // A lane naming another triangle, or a prim past the scene: bytes that pass every structural
  // check but would report hits of no triangle (and prims past the callers' tables).
  a.nodes<Layout::WideBlocks>()[0].prim[0] ^= 1u;
  expect_error(accel_to_bytes(a, scene), scene, "is not triangle");
  a.nodes<Layout::WideBlocks>()[0].prim[0] = 900;
  expect_error(accel_to_bytes(a, scene), scene, "is not triangle 900");
}

TEST(SceneBytes, IndexedMeshRoundTripsAndDamageIsRefused) {
  Scene s = make_procedural_scene("terrain", 300);  // a grid: corners shared
  s.triangles[2].v0.y = -0.f;                       // bits, not values
  EXPECT_TRUE(s.vertices.empty());
  index_scene(s);
  ASSERT_TRUE(s.indexed());
  EXPECT_LT(s.vertices.size(), s.triangles.size());
  for (size_t i = 0; i < s.triangles.size(); ++i) {
    const Triangle t{s.vertices[s.faces[i][0]], s.vertices[s.faces[i][1]],
                     s.vertices[s.faces[i][2]]};
    ASSERT_EQ(std::memcmp(&t, &s.triangles[i], sizeof t), 0) << i;
  }
  s.name = "named";
  const std::string bytes = scene_to_bytes(s);
  EXPECT_LT(bytes.size(), s.triangles.size() * sizeof(Triangle));  // the mesh, not the soup
  const Scene r = scene_from_bytes(bytes);
  EXPECT_EQ(r.name, "named");
  ASSERT_EQ(r.triangles.size(), s.triangles.size());
  EXPECT_EQ(
      std::memcmp(r.triangles.data(), s.triangles.data(), s.triangles.size() * sizeof(Triangle)),
      0);
  EXPECT_EQ(r.faces, s.faces);
  // One encoding per scene: what is read back writes the same bytes (the cache fuzzer's rule).
  EXPECT_EQ(scene_to_bytes(r), bytes);
  const std::string empty = scene_to_bytes(Scene{});
  EXPECT_EQ(scene_to_bytes(scene_from_bytes(empty)), empty);
  for (size_t n = 0; n < bytes.size(); n += 1 + n / 5)
    EXPECT_THROW((void)scene_from_bytes(bytes.substr(0, n)), Error) << n;
  // A face index past the vertices, with a checksum that matches: refused by the index check.
  Scene bad = s;
  bad.faces[7][1] = uint32_t(bad.vertices.size());
  try {
    (void)scene_from_bytes(scene_to_bytes(bad));
    ADD_FAILURE() << "a face past the vertices was read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("face 7"), std::string::npos) << e.what();
  }
  drop_indexed_mesh(s);
  EXPECT_TRUE(s.vertices.empty() && s.faces.empty());
  EXPECT_EQ(scene_from_bytes(scene_to_bytes(s)).triangles.size(), s.triangles.size());
}

TEST(SceneBytes, FileScenesKeepTheirIndexedMesh) {
  const std::filesystem::path dir = test::temp_dir("scene-indexed");
  const std::string obj = (dir / "quad.obj").string();
  FILE* f = std::fopen(obj.c_str(), "w");
  ASSERT_NE(f, nullptr);
  std::fputs("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 5 5 5\nf 1 2 3\nf 1 3 4\n", f);
  std::fclose(f);
  const Scene s = load_scene(obj);
  ASSERT_EQ(s.vertices.size(), 4u);
  ASSERT_EQ(s.faces.size(), 2u);
  EXPECT_EQ(s.faces[1], (Face{0, 2, 3}));
  EXPECT_EQ(s.triangles[1].v2.y, 1.f);
  EXPECT_TRUE(s.indexed());
  // The CLI's load: the triangles alone, the same ones.
  const Scene bare = load_scene(obj, {}, false);
  EXPECT_TRUE(bare.vertices.empty() && bare.faces.empty());
  ASSERT_EQ(bare.triangles.size(), 2u);
  EXPECT_EQ(std::memcmp(bare.triangles.data(), s.triangles.data(), 2 * sizeof(Triangle)), 0);
}

}  // namespace
}  // namespace raycode
