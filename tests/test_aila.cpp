// gpu-stack-aila on the host: its layout against the tree, its traversal header called directly
// (the public CPU tracer refuses the method) against brute on every adversarial scene, under both
// extremes of the warp vote (no speculation, and speculation as far as a lane can go).
#include <gtest/gtest.h>

#include "raycode/core/error.hpp"
#include "raycode/layout/aila_layout.hpp"
#include "raycode/trace.hpp"
#include "raycode/traverse/stack_aila.hpp"
#include "support.hpp"

using namespace raycode;

namespace {

// What trace_ray does for a method, with gpu-stack-aila's traversal and the vote given.
template <class HitKind, class Vote, class CountKind = Counting>
Hit aila_host(const Accel& a, const Ray& ray, Counters<CountKind>& ctr) {
  Hit hit{};
  if (ray_problem(ray)) return hit;
  float tmax = ray.tmax;
  TriangleLeaf<HitKind, CountKind> leaf{a.ref_tris.data(),
                                        a.ref_prims.data(),
                                        uint32_t(a.ref_tris.size()),
                                        make_watertight_ray(ray),
                                        ray.tmin,
                                        &hit,
                                        &ctr};
  traverse_stack_aila<HitKind>(Accel::view(a.nodes<Layout::Aila64>()), make_box_ray(ray), ray.tmin,
                               tmax, leaf, ctr, Vote{});
  return hit;
}

template <class Vote>
size_t compare(const Accel& a, const std::vector<Ray>& rays, const std::vector<Hit>& brute,
               HitMode mode, const std::string& ctx) {
  size_t bad = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    Counters<Counting> ctr;
    const Hit g = mode == HitMode::Closest ? aila_host<ClosestHit, Vote>(a, rays[i], ctr)
                                           : aila_host<AnyHit, Vote>(a, rays[i], ctr);
    bool ok = g.is_hit() == brute[i].is_hit();
    if (ok && g.is_hit()) {
      const TriangleHit th = intersect_triangle(
          a.triangles.at(g.prim), make_watertight_ray(rays[i]), rays[i].tmin, rays[i].tmax);
      ok = th.hit && th.t == g.t && (mode == HitMode::Any || g.t == brute[i].t);
    }
    // Two box tests per node fetch; the stack's sentinel is pushed and popped like any entry.
    ok = ok && ctr.c.box_tests == 2 * ctr.c.node_visits;
    if (!ok && ++bad <= 3)
      ADD_FAILURE() << ctx << " ray " << i << ": brute t=" << brute[i].t << " got t=" << g.t;
  }
  return bad;
}

}  // namespace

TEST(Aila, LayoutHoldsTheTreesInnerNodesAndValidates) {
  for (const auto& ns : test::adversarial_scenes()) {
    const Accel a = build_accel(ns.scene, Builder::Sah, {.methods = {Method::GpuStackAila}});
    uint32_t inner = 0;
    for (const BinaryNode& n : a.tree.nodes) inner += !n.is_leaf();
    const uint32_t expect = a.tree.empty() ? 0 : std::max(inner, 1u);  // a lone leaf: one node
    EXPECT_EQ(a.nodes<Layout::Aila64>().size(), expect) << ns.name;
    EXPECT_NO_THROW(validate(a.nodes<Layout::Aila64>(), uint32_t(a.ref_tris.size()))) << ns.name;
    EXPECT_EQ(a.layout_bytes(Method::GpuStackAila), 64u * a.nodes<Layout::Aila64>().size())
        << ns.name;
    // Only the layouts asked for are built.
    EXPECT_TRUE(a.nodes<Layout::Bvh32>().empty() || a.tree.empty()) << ns.name;
  }
}

TEST(Aila, ValidateRejectsABrokenLayout) {
  const Accel a = build_accel(make_procedural_scene("soup", 500), Builder::Sah,
                              {.methods = {Method::GpuStackAila}});
  ASSERT_GT(a.nodes<Layout::Aila64>().size(), 2u);
  NodeArray<AilaNode> bad = a.nodes<Layout::Aila64>();
  bad[0].child[1] = 0;  // a cycle to the root
  EXPECT_THROW(validate(bad, uint32_t(a.ref_tris.size())), Error);
  bad = a.nodes<Layout::Aila64>();
  bad[0].pad[0] = 1;
  EXPECT_THROW(validate(bad, uint32_t(a.ref_tris.size())), Error);
  bad = a.nodes<Layout::Aila64>();
  for (AilaNode& n : bad)
    for (int32_t& c : n.child)
      if (c < 0) c = aila_leaf_word(uint32_t(a.ref_tris.size()), 1);  // past the references
  EXPECT_THROW(validate(bad, uint32_t(a.ref_tris.size())), Error);
}

TEST(Aila, LeafWordRoundTrips) {
  for (uint32_t first : {0u, 1u, 12345u, kAilaMaxRefs - 1})
    for (uint32_t count : {0u, 1u, 7u, kMaxLeafRefs}) {
      const int32_t w = aila_leaf_word(first, count);
      EXPECT_LT(w, 0);
      EXPECT_EQ(aila_leaf_first(w), first);
      EXPECT_EQ(aila_leaf_count(w), count);
    }
  EXPECT_NE(aila_limit_problem(1, uint64_t(kAilaMaxRefs) + 1).find("23-bit"), std::string::npos);
  EXPECT_TRUE(aila_limit_problem(10, 100).empty());
}

TEST(Aila, HeaderMatchesBruteOnEveryAdversarialScene) {
  for (const auto& ns : test::adversarial_scenes()) {
    const std::vector<Ray> rays = test::test_rays(ns.scene, 2000);
    for (Builder b : {Builder::Sah, Builder::Median, Builder::Sbvh}) {
      const Accel a = build_accel(ns.scene, b, {.methods = {Method::Brute, Method::GpuStackAila}});
      const std::vector<Hit> brute = test::brute_hits(a, rays);
      const std::string ctx = ns.name + "/" + std::string(builder_id(b));
      for (HitMode mode : {HitMode::Closest, HitMode::Any}) {
        EXPECT_EQ(compare<WarpVote>(a, rays, brute, mode, ctx + " own vote"), 0u);
        EXPECT_EQ(compare<NeverAllVote>(a, rays, brute, mode, ctx + " speculating"), 0u);
      }
    }
  }
}

// Without speculation the traversal visits what stack-dist visits, less the culling of popped
// entries by their distance: never fewer triangle tests than stack-dist, the same closest hits.
TEST(Aila, SpeculationOnlyAddsWork) {
  const Scene scene = make_procedural_scene("atrium", 3000);
  const Accel a = build_accel(scene, Builder::Sah);
  const std::vector<Ray> rays = test::test_rays(scene, 2000);
  uint64_t own = 0, spec = 0;
  for (const Ray& r : rays) {
    Counters<Counting> c0, c1;
    const Hit h0 = aila_host<ClosestHit, WarpVote>(a, r, c0);
    const Hit h1 = aila_host<ClosestHit, NeverAllVote>(a, r, c1);
    EXPECT_EQ(h0.t, h1.t);
    own += c0.c.node_visits;
    spec += c1.c.node_visits;
  }
  EXPECT_GE(spec, own);
}

TEST(Aila, StackTrafficIsCounted) {
  const Scene scene = make_procedural_scene("atrium", 3000);
  const Accel a = build_accel(scene, Builder::Sah, {.methods = {Method::GpuStackAila}});
  uint64_t pushes = 0;
  for (const Ray& r : test::test_rays(scene, 500)) {
    Counters<Recording> ctr;
    aila_host<ClosestHit, WarpVote, Recording>(a, r, ctr);
    if (ray_problem(r)) continue;
    // The sentinel and every pushed child are written once; a closest-hit walk reads them all.
    EXPECT_EQ(ctr.pushes, ctr.pops);
    EXPECT_GE(ctr.peak_depth, 1u);
    EXPECT_LE(ctr.peak_depth, kMaxDepth);
    EXPECT_EQ(ctr.fetches, ctr.c.node_visits);
    pushes += ctr.pushes;
  }
  EXPECT_GT(pushes, 500u);
}

TEST(Aila, CpuTracerRefusesIt) {
  const Accel a = build_accel(make_procedural_scene("soup", 200), Builder::Sah);
  std::vector<Ray> rays(1);
  rays[0].dir = {0, 0, 1};
  std::vector<Hit> hits(1);
  try {
    trace(a, rays, hits, {.method = Method::GpuStackAila});
    ADD_FAILURE() << "the CPU tracer ran gpu-stack-aila";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "method 'gpu-stack-aila' runs on the GPU only (--device gpu)");
  }
  EXPECT_NO_THROW(check_method(a, Method::GpuStackAila, Device::Gpu));
  const std::vector<Method> cpu = methods_on(Device::Cpu);
  EXPECT_EQ(std::count(cpu.begin(), cpu.end(), Method::GpuStackAila), 0);
  EXPECT_EQ(cpu.size() + 1, all_methods().size());
}
