// The SBVH builder (Stich, Friedrich, Dietrich 2009): structure, chopped reference boxes, the
// reference budget, determinism across thread counts, SAH against binned SAH on a scene made
// for spatial splits, and traversal against brute.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "raycode/build/sbvh.hpp"
#include "raycode/core/error.hpp"
#include "raycode/trace.hpp"
#include "support.hpp"

using namespace raycode;

namespace {

// SAH cost (Σ_inner C_trav·A + Σ_leaf C_int·N·A) / A(root), C_trav = C_int = 1, computed here so
// the test depends on nothing but the tree.
double sah_cost(const BinaryTree& t) {
  if (t.empty()) return 0.0;
  double s = 0.0;
  for (const BinaryNode& n : t.nodes)
    s += double(n.box.area()) * (n.is_leaf() ? double(n.ref_count) : 1.0);
  return s / double(t.nodes[0].box.area());
}

// Long thin triangles, all slanted along about the cube diagonal (combed hair, rain, grass in
// wind): each one's box is large and overlaps many others', so object splits cannot separate
// them, while spatial splits cut them into pieces with small boxes.
Scene long_thin_scene(uint32_t count, uint64_t seed = 11) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  Scene s{"long-thin", {}, {}, {}};
  for (uint32_t i = 0; i < count; ++i) {
    const Vec3f c{u(rng) * 10.f, u(rng) * 10.f, u(rng) * 10.f};
    const Vec3f d =
        normalize(Vec3f{1.f + 0.2f * u(rng), 1.f + 0.2f * u(rng), 1.f + 0.2f * u(rng)}) * 6.f;
    const Vec3f w = normalize(cross(d, Vec3f{u(rng), u(rng), u(rng)} + Vec3f{0, 1e-3f, 0})) * 0.02f;
    s.triangles.push_back({c - d, c + d, c - d + w});
  }
  return s;
}

// Every structural property the builder promises, with messages naming the scene.
void check_tree(const BinaryTree& t, std::span<const Triangle> tris, const SbvhConfig& cfg,
                const std::string& name) {
  SCOPED_TRACE(name);
  ASSERT_NO_THROW(validate(t, uint32_t(tris.size())));
  if (tris.empty()) {
    EXPECT_TRUE(t.empty());
    return;
  }
  ASSERT_EQ(t.ref_boxes.size(), t.refs.size());
  EXPECT_LE(double(t.refs.size()), std::floor(double(cfg.ref_budget) * double(tris.size())));
  EXPECT_GT(t.peak_bytes, 0u);
  std::vector<uint32_t> seen(tris.size(), 0);
  uint64_t leaf_refs = 0;
  for (const BinaryNode& n : t.nodes) {
    if (!n.is_leaf()) continue;
    leaf_refs += n.ref_count;
    for (uint32_t i = n.first_ref; i < n.first_ref + n.ref_count; ++i) {
      const uint32_t tri = t.refs[i];
      const Box3f& rb = t.ref_boxes[i];
      ++seen[tri];
      ASSERT_FALSE(rb.is_empty()) << "reference " << i << " has an empty box";
      ASSERT_TRUE(tris[tri].bounds().contains(rb))
          << "reference " << i << " leaves its triangle's box";
      ASSERT_TRUE(n.box.contains(rb)) << "reference " << i << " leaves its leaf's box";
    }
  }
  EXPECT_EQ(leaf_refs, t.refs.size());
  for (size_t i = 0; i < tris.size(); ++i)
    ASSERT_GT(seen[i], 0u) << "triangle " << i << " unreachable";
}

// The chopped boxes of a triangle must together cover it: every point of the triangle lies in
// some box of one of its references (else a ray could miss the leaf holding that part).
void check_coverage(const BinaryTree& t, std::span<const Triangle> tris, const std::string& name) {
  SCOPED_TRACE(name);
  std::vector<std::vector<uint32_t>> by_tri(tris.size());
  for (uint32_t i = 0; i < t.refs.size(); ++i) by_tri[t.refs[i]].push_back(i);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  size_t misses = 0;
  for (size_t k = 0; k < tris.size(); ++k) {
    if (by_tri[k].size() < 2) continue;  // a single reference keeps the whole triangle box
    const Triangle& tr = tris[k];
    std::vector<Vec3f> pts{tr.v0,
                           tr.v1,
                           tr.v2,
                           (tr.v0 + tr.v1) * 0.5f,
                           (tr.v1 + tr.v2) * 0.5f,
                           (tr.v2 + tr.v0) * 0.5f};
    for (int s = 0; s < 32; ++s) {
      float a = u(rng), c = u(rng);
      if (a + c > 1.f) a = 1.f - a, c = 1.f - c;
      pts.push_back(tr.v0 + (tr.v1 - tr.v0) * a + (tr.v2 - tr.v0) * c);
    }
    for (const Vec3f& p : pts) {
      Box3f pb;
      pb.extend(p);
      bool in = false;
      for (uint32_t r : by_tri[k]) in = in || t.ref_boxes[r].contains(pb);
      if (!in && ++misses <= 3)
        ADD_FAILURE() << "triangle " << k << " point (" << p.x << "," << p.y << "," << p.z
                      << ") in none of its " << by_tri[k].size() << " reference boxes";
    }
  }
  EXPECT_EQ(misses, 0u);
}

bool same_tree(const BinaryTree& a, const BinaryTree& b) {
  if (a.nodes.size() != b.nodes.size() || a.refs != b.refs ||
      a.ref_boxes.size() != b.ref_boxes.size())
    return false;
  for (size_t i = 0; i < a.nodes.size(); ++i) {
    const BinaryNode &x = a.nodes[i], &y = b.nodes[i];
    if (std::memcmp(&x.box, &y.box, sizeof(Box3f)) || x.child[0] != y.child[0] ||
        x.child[1] != y.child[1] || x.first_ref != y.first_ref || x.ref_count != y.ref_count ||
        x.split_axis != y.split_axis)
      return false;
  }
  return std::memcmp(a.ref_boxes.data(), b.ref_boxes.data(), a.ref_boxes.size() * sizeof(Box3f)) ==
         0;
}

std::vector<test::NamedScene> scenes() {
  std::vector<test::NamedScene> v = test::adversarial_scenes();
  v.push_back({"long-thin", long_thin_scene(3000)});
  return v;
}

}  // namespace

TEST(Sbvh, StructureAndReferenceBoxes) {
  for (const auto& ns : scenes()) {
    const SbvhConfig cfg;
    const BinaryTree t = build_sbvh(ns.scene.triangles, cfg);
    check_tree(t, ns.scene.triangles, cfg, ns.name);
    check_coverage(t, ns.scene.triangles, ns.name);
  }
}

TEST(Sbvh, SmallLeavesAndManyBinsKeepTheLimits) {
  // Leaves of one reference and fine bins push duplication and depth as far as they go.
  SbvhConfig cfg;
  cfg.sah.max_leaf_refs = 1;
  cfg.sah.bins = 64;
  cfg.spatial_bins = 64;
  cfg.ref_budget = 4.f;
  cfg.alpha = 0.f;
  for (const auto& ns : scenes()) {
    const BinaryTree t = build_sbvh(ns.scene.triangles, cfg);
    check_tree(t, ns.scene.triangles, cfg, ns.name + " (leaf 1)");
    check_coverage(t, ns.scene.triangles, ns.name + " (leaf 1)");
  }
}

TEST(Sbvh, SameTreeWhateverTheThreadCount) {
  const Scene big = make_procedural_scene("soup", 30000);  // large enough for parallel binning
  for (const Scene* s : {&big}) {
    SbvhConfig one, two, all;
    one.sah.threads = 1;
    two.sah.threads = 2;
    all.sah.threads = 0;
    const BinaryTree a = build_sbvh(s->triangles, one);
    const BinaryTree b = build_sbvh(s->triangles, two);
    const BinaryTree c = build_sbvh(s->triangles, all);
    EXPECT_GT(a.refs.size(), s->triangles.size()) << "the scene should get spatial splits";
    EXPECT_TRUE(same_tree(a, b)) << "1 vs 2 threads";
    EXPECT_TRUE(same_tree(a, c)) << "1 thread vs all";
  }
  const Scene thin = long_thin_scene(20000);
  SbvhConfig one, two;
  one.sah.threads = 1;
  two.sah.threads = 2;
  EXPECT_TRUE(same_tree(build_sbvh(thin.triangles, one), build_sbvh(thin.triangles, two)));
}

TEST(Sbvh, ReferenceBudgetIsRespected) {
  const Scene s = long_thin_scene(4000);
  const uint32_t n = uint32_t(s.triangles.size());
  SbvhConfig cfg;
  cfg.ref_budget = 1.f;
  const BinaryTree none = build_sbvh(s.triangles, cfg);
  check_tree(none, s.triangles, cfg, "budget 1");
  EXPECT_EQ(none.refs.size(), n);
  size_t prev = none.refs.size();
  for (float budget : {1.1f, 1.5f, 3.f}) {
    cfg.ref_budget = budget;
    const BinaryTree t = build_sbvh(s.triangles, cfg);
    check_tree(t, s.triangles, cfg, "budget " + std::to_string(budget));
    EXPECT_LE(t.refs.size(), size_t(std::floor(double(budget) * n)));
    // (A small room may find no spatial split that fits: the room is handed down in
    // proportion to the counts, and the splits near the root would need more.)
    if (budget >= 1.5f) {
      EXPECT_GT(t.refs.size(), n) << "budget " << budget << " should be used";
    }
    EXPECT_GE(t.refs.size(), prev);
    prev = t.refs.size();
  }
}

TEST(Sbvh, BeatsBinnedSahOnLongThinTriangles) {
  const Scene s = long_thin_scene(5000);
  SbvhConfig cfg;
  const BinaryTree sbvh = build_sbvh(s.triangles, cfg);
  const BinaryTree sah = build_sah(s.triangles, cfg.sah);
  SbvhConfig objects_only = cfg;
  objects_only.ref_budget = 1.f;  // no room: object splits only
  const BinaryTree obj = build_sbvh(s.triangles, objects_only);
  const double c_sbvh = sah_cost(sbvh), c_sah = sah_cost(sah), c_obj = sah_cost(obj);
  EXPECT_LT(c_sbvh, 0.85 * c_sah) << "SBVH " << c_sbvh << " vs binned SAH " << c_sah;
  EXPECT_LT(c_sbvh, 0.85 * c_obj) << "SBVH " << c_sbvh << " vs SBVH without spatial splits "
                                  << c_obj;
  // A larger alpha tries spatial splits in fewer nodes: never better than the default here.
  SbvhConfig picky = cfg;
  picky.alpha = 0.5f;
  EXPECT_LE(c_sbvh, sah_cost(build_sbvh(s.triangles, picky)) * 1.0001);
}

TEST(Sbvh, BadConfigurationIsAnError) {
  const Scene s = long_thin_scene(10);
  auto with = [](auto f) {
    SbvhConfig c;
    f(c);
    return c;
  };
  EXPECT_THROW(build_sbvh(s.triangles, with([](SbvhConfig& c) { c.ref_budget = 0.5f; })), Error);
  EXPECT_THROW(build_sbvh(s.triangles, with([](SbvhConfig& c) { c.ref_budget = NAN; })), Error);
  EXPECT_THROW(build_sbvh(s.triangles, with([](SbvhConfig& c) { c.alpha = -1.f; })), Error);
  EXPECT_THROW(build_sbvh(s.triangles, with([](SbvhConfig& c) { c.spatial_bins = 1; })), Error);
  EXPECT_THROW(build_sbvh(s.triangles, with([](SbvhConfig& c) { c.sah.bins = 1000; })), Error);
  std::vector<Triangle> bad = s.triangles;
  bad[3].v1.y = NAN;
  EXPECT_THROW(build_sbvh(bad, {}), Error);
  EXPECT_TRUE(build_sbvh(std::span<const Triangle>{}, {}).empty());
}

// A few huge triangles (floor, walls) among many small ones, as in architectural scenes: the
// big ones straddle the slabs of every node down the tree and are chopped again and again (the
// chopped references of deep nodes are the costly case of spatial binning).
Scene big_and_small_scene(uint32_t small, uint64_t seed = 3) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  Scene s{"big-and-small", {}, {}, {}};
  const float L = 100.f;
  s.triangles.push_back({{0, 0, 0}, {L, 0, 0}, {L, 0, L}});  // floor
  s.triangles.push_back({{0, 0, 0}, {L, 0, L}, {0, 0, L}});
  s.triangles.push_back({{0, 0, 0}, {0, L, 0}, {0, L, L}});         // wall
  s.triangles.push_back({{0, 0, 0}, {L, L, 0}, {0, L * 0.3f, L}});  // slanted
  for (uint32_t i = 0; i < small; ++i) {
    const Vec3f c{u(rng) * L, u(rng) * L, u(rng) * L};
    const Vec3f d{u(rng) - 0.5f, u(rng) - 0.5f, u(rng) - 0.5f};
    const Vec3f e{u(rng) - 0.5f, u(rng) - 0.5f, u(rng) - 0.5f};
    s.triangles.push_back({c, c + d, c + e});
  }
  return s;
}

TEST(Sbvh, BigTrianglesAmongSmallOnes) {
  const Scene s = big_and_small_scene(6000);
  SbvhConfig one, two;
  one.sah.threads = 1;
  two.sah.threads = 2;
  const BinaryTree t = build_sbvh(s.triangles, one);
  check_tree(t, s.triangles, one, s.name);
  check_coverage(t, s.triangles, s.name);
  uint32_t big_refs = 0;
  for (uint32_t tri : t.refs) big_refs += tri < 4;
  EXPECT_GT(big_refs, 8u) << "the big triangles should be split";
  EXPECT_TRUE(same_tree(t, build_sbvh(s.triangles, two))) << "1 vs 2 threads";
  const double c_sbvh = sah_cost(t), c_sah = sah_cost(build_sah(s.triangles, one.sah));
  EXPECT_LT(c_sbvh, c_sah) << "SBVH " << c_sbvh << " vs binned SAH " << c_sah;
}

TEST(Sbvh, TraversalMatchesBrute) {
  for (const auto& ns : scenes()) {
    const std::vector<Ray> rays = test::test_rays(ns.scene, 2000);
    const Accel accel = build_accel(ns.scene, Builder::Sbvh);
    for (Method m : {Method::StackDist, Method::RaycodeAxis, Method::SkipFixed})
      for (HitMode mode : {HitMode::Closest, HitMode::Any})
        EXPECT_EQ(test::compare_with_brute(accel, rays, m, mode, ns.name + "/sbvh"), 0u);
  }
}
