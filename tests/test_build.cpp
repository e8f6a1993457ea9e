// Builders (binned SAH, median) and tree statistics (SAH cost, EPO).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <random>

#include "raycode/build/median.hpp"
#include "raycode/build/sah.hpp"
#include "raycode/build/sbvh.hpp"
#include "raycode/build/tree_stats.hpp"
#include "raycode/core/error.hpp"
#include "support.hpp"

namespace raycode {
namespace {

// Each reference range of a leaf, its depth and the number of refs below each node.
struct Walk {
  std::vector<uint32_t> depth, refs_below;
};
Walk walk(const BinaryTree& t) {
  Walk w;
  w.depth.assign(t.nodes.size(), 0);
  w.refs_below.assign(t.nodes.size(), 0);
  std::function<uint32_t(uint32_t, uint32_t)> rec = [&](uint32_t k, uint32_t d) -> uint32_t {
    w.depth[k] = d;
    const BinaryNode& n = t.nodes[k];
    return w.refs_below[k] = n.is_leaf() ? n.ref_count : rec(n.child[0], d + 1) + rec(n.child[1], d + 1);
  };
  if (!t.empty()) rec(0, 1);
  return w;
}

// Every triangle referenced exactly once (object-split builders).
void expect_permutation(const BinaryTree& t, size_t n, const std::string& ctx) {
  ASSERT_EQ(t.refs.size(), n) << ctx;
  std::vector<uint32_t> seen(n, 0);
  for (const BinaryNode& node : t.nodes)
    for (uint32_t i = 0; i < node.ref_count; ++i) ++seen[t.refs[node.first_ref + i]];
  for (size_t i = 0; i < n; ++i) ASSERT_EQ(seen[i], 1u) << ctx << " triangle " << i;
}

// Exact centre of a reference box along an axis (double: no rounding).
double centre(const Triangle& t, int axis) {
  const Box3f b = t.bounds();
  return (double(b.lo[axis]) + double(b.hi[axis])) * 0.5;
}

// child[0] holds the lower side: along split_axis every centre below child[0] is <= every
// centre below child[1] (centroid binning is monotone in the centre).
void expect_lower_child_first(const BinaryTree& t, std::span<const Triangle> tris, const std::string& ctx) {
  std::vector<double> lo(t.nodes.size()), hi(t.nodes.size());
  for (int axis = 0; axis < 3; ++axis) {
    std::function<void(uint32_t)> rec = [&](uint32_t k) {
      const BinaryNode& n = t.nodes[k];
      lo[k] = INFINITY, hi[k] = -INFINITY;
      if (n.is_leaf()) {
        for (uint32_t i = 0; i < n.ref_count; ++i) {
          const double c = centre(tris[t.refs[n.first_ref + i]], axis);
          lo[k] = std::min(lo[k], c), hi[k] = std::max(hi[k], c);
        }
        return;
      }
      rec(n.child[0]), rec(n.child[1]);
      lo[k] = std::min(lo[n.child[0]], lo[n.child[1]]);
      hi[k] = std::max(hi[n.child[0]], hi[n.child[1]]);
    };
    rec(0);
    for (size_t k = 0; k < t.nodes.size(); ++k) {
      const BinaryNode& n = t.nodes[k];
      if (n.is_leaf() || n.split_axis != axis) continue;
      ASSERT_LE(hi[n.child[0]], lo[n.child[1]]) << ctx << " node " << k << " axis " << axis;
    }
  }
}

bool same_tree(const BinaryTree& a, const BinaryTree& b, bool compare_boxes) {
  if (a.nodes.size() != b.nodes.size() || a.refs != b.refs) return false;
  for (size_t k = 0; k < a.nodes.size(); ++k) {
    const BinaryNode &x = a.nodes[k], &y = b.nodes[k];
    if (x.child[0] != y.child[0] || x.child[1] != y.child[1] || x.first_ref != y.first_ref ||
        x.ref_count != y.ref_count || x.split_axis != y.split_axis)
      return false;
    if (compare_boxes && std::memcmp(&x.box, &y.box, sizeof(Box3f)) != 0) return false;
  }
  return true;
}

// EPO by brute force: every node against every triangle not referenced below it.
double brute_epo(const BinaryTree& t, std::span<const Triangle> tris, const SahCosts& k) {
  std::vector<std::vector<uint32_t>> below(t.nodes.size());
  std::function<void(uint32_t)> rec = [&](uint32_t n) {
    const BinaryNode& node = t.nodes[n];
    if (node.is_leaf()) {
      below[n].assign(t.refs.begin() + node.first_ref, t.refs.begin() + node.first_ref + node.ref_count);
      return;
    }
    rec(node.child[0]), rec(node.child[1]);
    below[n] = below[node.child[0]];
    below[n].insert(below[n].end(), below[node.child[1]].begin(), below[node.child[1]].end());
  };
  rec(0);
  double total = 0.0, sum = 0.0;
  for (const Triangle& tri : tris) total += clipped_triangle_area(tri, tri.bounds());  // double
  for (size_t n = 0; n < t.nodes.size(); ++n) {
    std::vector<uint8_t> in(tris.size(), 0);
    for (uint32_t r : below[n]) in[r] = 1;
    const BinaryNode& node = t.nodes[n];
    const double c = node.is_leaf() ? k.intersection * node.ref_count : k.traversal;
    for (size_t i = 0; i < tris.size(); ++i)
      if (!in[i]) sum += c * clipped_triangle_area(tris[i], node.box);
  }
  return sum / total;
}

std::vector<Triangle> random_triangles(uint32_t n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  std::vector<Triangle> v(n);
  for (Triangle& t : v) {
    const Vec3f c{u(rng) * 100, u(rng) * 100, u(rng) * 100};
    t = {c, c + Vec3f{u(rng), u(rng), u(rng)}, c + Vec3f{u(rng), u(rng), u(rng)}};
  }
  return v;
}

TEST(Build, EveryBuilderValidOnAdversarialScenes) {
  for (const auto& [name, scene] : test::adversarial_scenes()) {
    const auto& tris = scene.triangles;
    std::vector<std::pair<std::string, BinaryTree>> trees;
    trees.emplace_back("sah", build_sah(tris));
    trees.emplace_back("sah-1thread", build_sah(tris, {.threads = 1}));
    trees.emplace_back("sah-32bins", build_sah(tris, {.bins = 32}));
    trees.emplace_back("sah-leaf1", build_sah(tris, {.max_leaf_refs = 1}));
    trees.emplace_back("sah-leaf255", build_sah(tris, {.min_leaf_refs = 255, .max_leaf_refs = 255}));
    trees.emplace_back("median", build_median(tris));
    for (const auto& [builder, tree] : trees) {
      const std::string ctx = name + "/" + builder;
      ASSERT_NO_THROW(validate(tree, uint32_t(tris.size()))) << ctx;
      if (tris.empty()) {
        EXPECT_TRUE(tree.empty()) << ctx;
        continue;
      }
      expect_permutation(tree, tris.size(), ctx);
      const TreeStats s = compute_tree_stats(tree, tris);
      EXPECT_EQ(s.nodes, tree.nodes.size()) << ctx;
      EXPECT_EQ(s.leaves * 2 - 1, s.nodes) << ctx;
      EXPECT_EQ(s.refs, tris.size()) << ctx;
      EXPECT_LE(s.depth, kMaxDepth) << ctx;
      EXPECT_GE(s.sah_cost, 0.0) << ctx;
      if (builder.rfind("sah", 0) == 0) expect_lower_child_first(tree, tris, ctx);
    }
    if (tris.size() == 1) {
      const BinaryTree t = build_sah(tris);
      ASSERT_EQ(t.nodes.size(), 1u);
      EXPECT_EQ(t.nodes[0].ref_count, 1u);
    }
  }
}

TEST(Build, SahCostOfTwoDistantTriangles) {
  // Two unit right triangles in z = 0, ten apart along x. Leaf boxes [0,1]x[0,1]x{0} and
  // [10,11]x[0,1]x{0}: area 2(1·1) = 2 each; root box [0,11]x[0,1]x{0}: area 2(11·1) = 22.
  // Splitting (22 + 1·2 + 1·2 = 26) beats a leaf of two (1·2·22 = 44), so the tree is a root
  // with two leaves and SAH = (C_trav·22 + C_int·1·2 + C_int·1·2) / 22 = 26/22.
  const std::vector<Triangle> tris = {{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}},
                                      {{10, 0, 0}, {11, 0, 0}, {10, 1, 0}}};
  const BinaryTree t = build_sah(tris);
  validate(t, 2);
  ASSERT_EQ(t.nodes.size(), 3u);
  EXPECT_EQ(t.nodes[0].split_axis, 0);
  EXPECT_EQ(t.refs[t.nodes[t.nodes[0].child[0]].first_ref], 0u);  // lower x first
  const TreeStats s = compute_tree_stats(t, tris, {}, true);
  EXPECT_NEAR(s.sah_cost, 26.0 / 22.0, 1e-6);
  EXPECT_EQ(s.epo, 0.0);  // no leaf box touches the other triangle
  EXPECT_EQ(s.depth, 2u);
  EXPECT_EQ(s.max_leaf_refs, 1u);
  // Other constants: C_trav = 2, C_int = 3: (2·22 + 3·2 + 3·2) / 22 = 56/22.
  EXPECT_NEAR(compute_tree_stats(t, tris, {2.f, 3.f}).sah_cost, 56.0 / 22.0, 1e-6);
}

TEST(Build, EpoOfOverlappingSubtrees) {
  // Big B = (0,0,0),(4,0,0),(0,4,0) (area 8) in leaf 1, small S = (1,1,0),(2,1,0),(1,2,0)
  // (area 0.5) in leaf 2, both in z = 0. S lies inside box(B) = [0,4]²x{0}: A(S ∩ box B) = 0.5.
  // box(S) = [1,2]²x{0} lies under B (x + y <= 4): A(B ∩ box S) = 1. The root references both.
  // EPO = (C_int·1·0.5 + C_int·1·1) / (8 + 0.5) = 1.5 / 8.5.
  const std::vector<Triangle> tris = {{{0, 0, 0}, {4, 0, 0}, {0, 4, 0}},
                                      {{1, 1, 0}, {2, 1, 0}, {1, 2, 0}}};
  BinaryTree t;
  t.refs = {0, 1};
  t.nodes.resize(3);
  t.nodes[0].box = tris[0].bounds();
  t.nodes[0].child[0] = 1, t.nodes[0].child[1] = 2, t.nodes[0].split_axis = 0;
  t.nodes[1].box = tris[0].bounds(), t.nodes[1].first_ref = 0, t.nodes[1].ref_count = 1;
  t.nodes[2].box = tris[1].bounds(), t.nodes[2].first_ref = 1, t.nodes[2].ref_count = 1;
  validate(t, 2);
  EXPECT_NEAR(compute_tree_stats(t, tris, {}, true).epo, 1.5 / 8.5, 1e-9);
  EXPECT_NEAR(compute_tree_stats(t, tris, {5.f, 2.f}, true).epo, 3.0 / 8.5, 1e-9);
  // SAH: root area 2·16 = 32, leaf B 32, leaf S 2: (32 + 32 + 2) / 32.
  EXPECT_NEAR(compute_tree_stats(t, tris).sah_cost, 66.0 / 32.0, 1e-9);
  // The same scene from the builder: EPO agrees with the brute-force definition.
  const BinaryTree b = build_sah(tris);
  EXPECT_NEAR(compute_tree_stats(b, tris, {}, true).epo, brute_epo(b, tris, {}), 1e-9);
}

TEST(Build, ClippedTriangleArea) {
  const Triangle t{{0, 0, 0}, {2, 0, 0}, {0, 2, 0}};
  EXPECT_NEAR(clipped_triangle_area(t, {{-1, -1, -1}, {3, 3, 1}}), 2.0, 1e-12);  // inside
  EXPECT_NEAR(clipped_triangle_area(t, {{0, 0, -1}, {1, 1, 1}}), 1.0, 1e-12);    // unit square
  EXPECT_NEAR(clipped_triangle_area(t, {{0, 0, -1}, {1, 3, 1}}), 1.5, 1e-12);    // ∫(2-x), x<1
  EXPECT_NEAR(clipped_triangle_area(t, {{1.5, 1.5, -1}, {3, 3, 1}}), 0.0, 1e-12);  // beyond x+y=2
  EXPECT_NEAR(clipped_triangle_area(t, {{0, 0, 0.5}, {2, 2, 1}}), 0.0, 1e-12);   // other plane
  // Scale: areas scale by k².
  const Triangle s{{0, 0, 0}, {2e4f, 0, 0}, {0, 2e4f, 0}};
  EXPECT_NEAR(clipped_triangle_area(s, {{0, 0, -1}, {1e4f, 3e4f, 1}}) / 1e8, 1.5, 1e-6);
}

TEST(Build, EpoMatchesBruteForce) {
  const test::NamedScene* soup = nullptr;
  const auto scenes = test::adversarial_scenes();
  for (const auto& s : scenes)
    if (s.name == "duplicated") soup = &s;
  ASSERT_NE(soup, nullptr);
  const auto& tris = soup->scene.triangles;
  for (const BinaryTree& t : {build_sah(tris), build_median(tris)}) {
    const SahCosts k{1.5f, 1.f};
    const TreeStats s = compute_tree_stats(t, tris, k, true);
    EXPECT_GT(s.epo, 0.0);
    EXPECT_NEAR(s.epo, brute_epo(t, tris, k), 1e-9 * std::max(1.0, s.epo));
  }
  // Median trees of a soup overlap more than SAH trees.
  const Scene* plain = nullptr;
  for (const auto& s : scenes)
    if (s.name == "soup") plain = &s.scene;
  ASSERT_NE(plain, nullptr);
  const auto& soup2 = plain->triangles;
  EXPECT_LT(compute_tree_stats(build_sah(soup2), soup2, {}, true).epo,
            compute_tree_stats(build_median(soup2), soup2, {}, true).epo);
}

TEST(Build, SahBeatsMedianOnSoup) {
  for (const auto& [name, scene] : test::adversarial_scenes()) {
    if (name.rfind("soup", 0) != 0) continue;
    const auto& tris = scene.triangles;
    const double sah = compute_tree_stats(build_sah(tris), tris).sah_cost;
    const double median = compute_tree_stats(build_median(tris), tris).sah_cost;
    EXPECT_LE(sah, median) << name;
  }
}

TEST(Build, SahDeterministicAcrossThreadCounts) {
  const std::vector<Triangle> tris = random_triangles(100000, 3);  // above the parallel threshold
  const BinaryTree one = build_sah(tris, {.threads = 1});
  const BinaryTree two = build_sah(tris, {.threads = 2});
  const BinaryTree all = build_sah(tris, {.threads = 0});
  validate(one, uint32_t(tris.size()));
  EXPECT_TRUE(same_tree(one, two, true));
  EXPECT_TRUE(same_tree(one, all, true));
  EXPECT_TRUE(same_tree(one, build_sah(tris, {.threads = 1}), true));
  expect_lower_child_first(one, tris, "random-100k");
}

TEST(Build, SahConfigRespected) {
  const std::vector<Triangle> tris = random_triangles(5000, 5);
  for (uint32_t max_leaf : {1u, 2u, 4u, 16u, 64u, 255u})
    for (uint32_t bins : {2u, 7u, 16u, 32u, 256u}) {
      const BinaryTree t = build_sah(tris, {.bins = bins, .max_leaf_refs = max_leaf, .threads = 1});
      validate(t, uint32_t(tris.size()));
      EXPECT_LE(compute_tree_stats(t, tris).max_leaf_refs, max_leaf) << bins << " bins";
    }
  // min_leaf_refs: no inner node has that few references.
  const BinaryTree t = build_sah(tris, {.min_leaf_refs = 6, .max_leaf_refs = 8});
  const Walk w = walk(t);
  for (size_t k = 0; k < t.nodes.size(); ++k)
    if (!t.nodes[k].is_leaf()) {
      EXPECT_GT(w.refs_below[k], 6u);
    }
  // An expensive traversal makes every node of <= max_leaf_refs a leaf.
  const BinaryTree big = build_sah(tris, {.max_leaf_refs = 12, .costs = {1000.f, 1.f}});
  const Walk wb = walk(big);
  for (size_t k = 0; k < big.nodes.size(); ++k)
    if (!big.nodes[k].is_leaf()) {
      EXPECT_GT(wb.refs_below[k], 12u);
    }
  // Costs change the tree: a cheap traversal gives at least as many nodes.
  EXPECT_GE(build_sah(tris, {.costs = {0.1f, 1.f}}).nodes.size(), big.nodes.size());
  // Bad settings are errors.
  EXPECT_THROW(build_sah(tris, {.bins = 1}), Error);
  EXPECT_THROW(build_sah(tris, {.bins = 257}), Error);
  EXPECT_THROW(build_sah(tris, {.costs = {-1.f, 1.f}}), Error);
  EXPECT_THROW(build_sah(tris, {.costs = {1.f, 0.f}}), Error);
  EXPECT_THROW(build_sah(tris, {.costs = {1.f, NAN}}), Error);
  std::vector<Triangle> bad = tris;
  bad[17].v1.y = NAN;
  EXPECT_THROW(build_sah(bad), Error);
  // Also from the parallel set-up of a big input (the error crosses the TBB tasks).
  std::vector<Triangle> big_bad = random_triangles(70000, 9);
  big_bad[69999].v2.z = INFINITY;
  EXPECT_THROW(build_sah(big_bad, {.threads = 2}), Error);
  EXPECT_THROW(build_sah(big_bad, {.threads = 1}), Error);
}

TEST(Build, SahScaleInvariant) {
  // No absolute epsilons: a scene scaled by a power of two (exact in float) gives the same tree,
  // reference for reference. soup-1e-4 and soup-1e4 are not exact scalings (the vertices are
  // rounded), which moves a few centres across bin boundaries and changes a few subtrees
  // (nodes may differ by position): for them the SAH cost must agree to 1e-5.
  const auto scenes = test::adversarial_scenes();
  const Scene* base = nullptr;
  for (const auto& s : scenes)
    if (s.name == "soup") base = &s.scene;
  ASSERT_NE(base, nullptr);
  const BinaryTree t0 = build_sah(base->triangles);
  const double sah0 = compute_tree_stats(t0, base->triangles).sah_cost;
  for (float k : {0x1p-14f, 0x1p14f}) {
    std::vector<Triangle> tris = base->triangles;
    for (Triangle& t : tris) t.v0 = t.v0 * k, t.v1 = t.v1 * k, t.v2 = t.v2 * k;
    EXPECT_TRUE(same_tree(t0, build_sah(tris), false)) << "scale " << k;
  }
  int checked = 0;
  for (const auto& [name, scene] : scenes) {
    if (name != "soup-1e-4" && name != "soup-1e4") continue;
    ++checked;
    const BinaryTree t = build_sah(scene.triangles);
    EXPECT_NEAR(compute_tree_stats(t, scene.triangles).sah_cost, sah0, 1e-5 * sah0) << name;
    EXPECT_NEAR(double(t.nodes.size()), double(t0.nodes.size()), 0.02 * t0.nodes.size()) << name;
  }
  EXPECT_EQ(checked, 2);
}

TEST(Build, SahDepthLimitOnExponentialChain) {
  // Centres at 1.02^i: the SAH keeps peeling a few far triangles off a long chain, which would
  // exceed the depth limit without the halving guard. 1.02^2100 ≈ 1.3e18 stays within
  // kMaxCoordinate (2^61).
  std::vector<Triangle> tris;
  for (int i = 0; i < 2100; ++i) {
    const float x = std::pow(1.02f, float(i));
    tris.push_back({{x, 0, 0}, {x * 1.001f, 1, 0}, {x, 0, 1}});
  }
  for (uint32_t max_leaf : {1u, 8u, 255u}) {
    const BinaryTree t = build_sah(tris, {.max_leaf_refs = max_leaf});
    ASSERT_NO_THROW(validate(t, uint32_t(tris.size())));
    EXPECT_LE(compute_tree_stats(t, tris).depth, kMaxDepth);
  }
  // Identical triangles: no usable centroid axis, split by index.
  std::vector<Triangle> same(1000, Triangle{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
  const BinaryTree t = build_sah(same, {.max_leaf_refs = 4});
  validate(t, 1000);
  EXPECT_LE(compute_tree_stats(t, same).max_leaf_refs, 4u);
}

TEST(Build, StatsOfEmptyAndPeakEstimate) {
  const TreeStats s = compute_tree_stats(BinaryTree{}, {}, {}, true);
  EXPECT_EQ(s.nodes, 0u);
  EXPECT_EQ(s.sah_cost, 0.0);
  EXPECT_EQ(s.epo, 0.0);
  // Every builder reports its measured peak working memory; none for an empty scene.
  EXPECT_EQ(build_sah({}).peak_bytes, 0u);
  const std::vector<Triangle> tris = random_triangles(1000, 7);
  for (const BinaryTree& t : {build_sah(tris), build_median(tris), build_sbvh(tris)})
    EXPECT_GT(t.peak_bytes, 1000u * sizeof(Triangle) / 2);
}

}  // namespace
}  // namespace raycode
