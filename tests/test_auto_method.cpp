// --method auto (choose_method, docs/methods.md): the rule picks per ISA and device, passes over
// layouts an accel lacks, and auto traces exactly as the method it chose. And the memory cuts of
// a build made for fewer methods (per-reference triangles dropped for wide-only accels) leave
// the hits and counters as they are.
#include <gtest/gtest.h>

#include <cstring>
#include <functional>

#include "raycode/core/error.hpp"
#include "raycode/layout/wide_layout.hpp"
#include "raycode/trace.hpp"
#include "support.hpp"

namespace raycode {
namespace {

void expect_same(const std::vector<Hit>& a, const std::vector<Hit>& b, const std::string& ctx) {
  ASSERT_EQ(a.size(), b.size()) << ctx;
  for (size_t i = 0; i < a.size(); ++i)
    ASSERT_EQ(std::memcmp(&a[i], &b[i], sizeof(Hit)), 0) << ctx << ": ray " << i;
}

void expect_same(const std::vector<RayCounters>& a, const std::vector<RayCounters>& b,
                 const std::string& ctx) {
  ASSERT_EQ(a.size(), b.size()) << ctx;
  for (size_t i = 0; i < a.size(); ++i)
    ASSERT_EQ(std::memcmp(&a[i], &b[i], sizeof(RayCounters)), 0) << ctx << ": ray " << i;
}

TEST(AutoMethod, RuleByIsaAndDevice) {
  EXPECT_EQ(choose_method(WideIsa::Scalar).method, Method::Wide8Stack);
  EXPECT_EQ(choose_method(WideIsa::Avx2).method, Method::Wide8Stack);
  EXPECT_EQ(choose_method(WideIsa::Avx512).method, Method::Wide8Stack);
  EXPECT_EQ(choose_method(WideIsa::Auto).method, choose_method(best_wide_isa()).method);
  EXPECT_EQ(choose_method(WideIsa::Auto, Device::Gpu).method, Method::GpuStackAila);
  for (WideIsa isa : {WideIsa::Scalar, WideIsa::Avx2, WideIsa::Avx512}) {
    EXPECT_FALSE(choose_method(isa).reason.empty());
    EXPECT_TRUE(runs_on(choose_method(isa).method, Device::Cpu));
  }
  EXPECT_EQ(parse_method_or_auto("auto", WideIsa::Scalar), Method::Wide8Stack);
  EXPECT_EQ(parse_method_or_auto("raycode-geo", WideIsa::Avx2), Method::RaycodeGeo);
  EXPECT_THROW(parse_method_or_auto("fastest", WideIsa::Auto), Error);
}

TEST(AutoMethod, PassesOverLayoutsTheAccelLacks) {
  const Scene scene = make_procedural_scene("soup", 2000);
  BuildOptions only_binary;
  only_binary.methods = {Method::StackDist};
  const Accel a = build_accel(scene, Builder::Sah, only_binary);
  EXPECT_EQ(choose_method(a, WideIsa::Avx2).method, Method::StackDist);
  BuildOptions only_wide;
  only_wide.methods = {Method::Wide8Stack};
  const Accel w = build_accel(scene, Builder::Sah, only_wide);
  EXPECT_EQ(choose_method(w, WideIsa::Avx2).method, Method::Wide8Stack);
  EXPECT_EQ(choose_method(w, WideIsa::Scalar).method, Method::Wide8Stack);
  // An accel with neither layout: no row matches.
  BuildOptions only_skip;
  only_skip.methods = {Method::SkipFixed};
  EXPECT_THROW(choose_method(build_accel(scene, Builder::Sah, only_skip), WideIsa::Avx2), Error);
}

TEST(AutoMethod, TracesAsTheChosenMethod) {
  const Scene scene = make_procedural_scene("atrium", 20000);
  const Accel a = build_accel(scene, Builder::Sbvh);
  const std::vector<Ray> rays = test::test_rays(scene, 3000);
  for (WideIsa isa : {WideIsa::Scalar, WideIsa::Auto}) {
    const Method chosen = choose_method(a, isa).method;
    EXPECT_EQ(chosen, choose_method(isa).method);
    for (HitMode mode : {HitMode::Closest, HitMode::Any}) {
      std::vector<Hit> via_auto(rays.size()), named(rays.size());
      trace(a, rays, via_auto, {.method = parse_method_or_auto("auto", isa), .mode = mode, .wide_isa = isa});
      trace(a, rays, named, {.method = chosen, .mode = mode, .wide_isa = isa});
      expect_same(via_auto, named, std::string(method_id(chosen)));
      EXPECT_EQ(test::compare_with_brute(a, rays, chosen, mode, "auto"), 0u) << method_id(chosen);
    }
  }
}

// The hits and counters of `a` over rays with method m in mode.
struct Traced {
  std::vector<Hit> hits;
  std::vector<RayCounters> counters;
};
Traced traced(const Accel& a, const std::vector<Ray>& rays, Method m, HitMode mode) {
  Traced t{std::vector<Hit>(rays.size()), {}};
  trace(a, rays, t.hits, {.method = m, .mode = mode}, &t.counters);
  return t;
}

// A wide-only accel drops the per-reference triangles once its leaf blocks exist; what it
// traces is the same, bit for bit, counters included, for every builder. With
// BuildOptions::cut_at_wide_leaves, no node of at most 4 references is split, and the wide
// layouts are those of the full build, bit for bit, on SAH and median trees (hits, counters and
// bytes); on an SBVH they may differ where spatial splits would have grown such a node, and the
// hits are brute's. Binary layouts are refused, at the build and later.
TEST(AutoMethod, WideOnlyAccelsKeepTheWideLayouts) {
  const Scene scene = make_procedural_scene("spheres", 30000);
  const std::vector<Ray> rays = test::test_rays(scene, 2000);
  for (Builder b : {Builder::Sah, Builder::Median, Builder::Sbvh}) {
    const std::string name(builder_id(b));
    const Accel all = build_accel(scene, b);
    BuildOptions o;
    o.methods = {Method::Wide8Stack, Method::Wide4Raycode};
    const Accel wide = build_accel(scene, b, o);
    o.cut_at_wide_leaves = true;
    Accel cut = build_accel(scene, b, o);
    EXPECT_TRUE(wide.ref_tris.empty() && wide.ref_prims.empty()) << name;
    EXPECT_FALSE(all.ref_tris.empty()) << name;
    EXPECT_EQ(wide.stats.sah_cost, all.stats.sah_cost) << name;
    EXPECT_FALSE(wide.cut_at_wide_leaves) << name;
    EXPECT_TRUE(cut.cut_at_wide_leaves) << name;
    const std::function<uint64_t(uint32_t)> refs_below = [&](uint32_t k) -> uint64_t {
      const BinaryNode& n = cut.tree.nodes[k];
      return n.is_leaf() ? n.ref_count : refs_below(n.child[0]) + refs_below(n.child[1]);
    };
    for (uint32_t k = 0; k < cut.tree.nodes.size(); ++k)
      if (!cut.tree.nodes[k].is_leaf()) EXPECT_GT(refs_below(k), kWideLeafRefs) << name << k;
    if (b == Builder::Sah) EXPECT_LT(cut.tree.nodes.size(), all.tree.nodes.size() * 7 / 10);
    const std::vector<Hit> brute = test::brute_hits(all, rays);
    for (Method m : o.methods)
      for (HitMode mode : {HitMode::Closest, HitMode::Any}) {
        const Traced t1 = traced(all, rays, m, mode), t2 = traced(wide, rays, m, mode),
                     t3 = traced(cut, rays, m, mode);
        const std::string ctx = name + " " + std::string(method_id(m));
        expect_same(t1.hits, t2.hits, ctx);
        expect_same(t1.counters, t2.counters, ctx);
        EXPECT_EQ(wide.triangle_bytes(m), all.triangle_bytes(m)) << ctx;
        if (b == Builder::Sbvh) {  // brute's hits: the same t (closest), the same hit or miss
          size_t differ = 0;
          for (size_t i = 0; i < rays.size(); ++i)
            differ += t3.hits[i].is_hit() != brute[i].is_hit() ||
                      (mode == HitMode::Closest && t3.hits[i].t != brute[i].t);
          EXPECT_EQ(differ, 0u) << ctx << " cut";
          continue;
        }
        expect_same(t1.hits, t3.hits, ctx + " cut");
        expect_same(t1.counters, t3.counters, ctx + " cut");
        EXPECT_EQ(cut.layout_bytes(m), all.layout_bytes(m)) << ctx;
        EXPECT_EQ(cut.triangle_bytes(m), all.triangle_bytes(m)) << ctx;
      }
    EXPECT_THROW(add_layouts(cut, scene, {Method::StackDist}), Error) << name;
    add_layouts(cut, scene, {Method::Wide4Stack});  // a wide one is made as ever
    EXPECT_TRUE(has_layout(cut, Method::Wide4Stack)) << name;
  }
  BuildOptions mixed;
  mixed.methods = {Method::Wide8Stack, Method::StackDist};
  mixed.cut_at_wide_leaves = true;
  EXPECT_THROW(build_accel(scene, Builder::Sah, mixed), Error);
}

}  // namespace
}  // namespace raycode
