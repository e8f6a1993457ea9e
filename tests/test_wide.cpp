// The wide layouts and their traversals (docs/wide.md): the collapse and its check, the octant
// orders, every instruction set against the scalar code, the registers' levels running out, and
// the figures the counting build reports. (Hits against brute for every builder, scene and mode:
// test_traversal.cpp, which runs every method.)
#include <gtest/gtest.h>

#include <cstring>

#include "raycode/core/error.hpp"
#include "raycode/layout/wide_layout.hpp"
#include "raycode/raygen.hpp"
#include "raycode/trace.hpp"
#include "support.hpp"

namespace raycode {
namespace {

constexpr Method kWideMethods[] = {Method::Wide4Stack, Method::Wide8Stack, Method::Wide4Raycode,
                                   Method::Wide8Raycode};

template <uint32_t N>
const NodeArray<WideNode<N>>& nodes_of(const Accel& a) {
  if constexpr (N == 4) {
    return a.nodes<Layout::Wide4>();
  } else {
    return a.nodes<Layout::Wide8>();
  }
}

// Every node splits its binary node (layout/wide_layout.hpp: the SAH-optimal collapse).
template <uint32_t N>
void expect_full_nodes(const Accel& a, const std::string& ctx) {
  // The SAH-optimal collapse may leave a slot free when the child's own node costs less than
  // opening it, but a node always splits its binary node: two children at least (a root that
  // is one leaf aside).
  const auto& nodes = nodes_of<N>(a);
  for (uint32_t k = 0; k < nodes.size(); ++k)
    if (!(k == 0 && nodes[k].child_count == 1 && wide_is_leaf(nodes[k].child[0])))
      EXPECT_GE(nodes[k].child_count, 2u) << ctx << ": node " << k;
}

TEST(Wide, LayoutsAreValidAndNodesFullOnEveryScene) {
  for (const auto& [name, scene] : test::adversarial_scenes()) {
    for (Builder b : {Builder::Sah, Builder::Median, Builder::Sbvh}) {
      const std::string ctx = name + "/" + std::string(builder_id(b));
      const Accel a = build_accel(scene, b);  // validates both wide layouts
      if (a.tree.empty()) {
        EXPECT_TRUE(a.nodes<Layout::Wide4>().empty() && a.nodes<Layout::Wide8>().empty() &&
                    a.nodes<Layout::WideBlocks>().empty())
            << ctx;
        continue;
      }
      ASSERT_FALSE(a.nodes<Layout::Wide8>().empty()) << ctx;
      expect_full_nodes<4>(a, ctx);
      expect_full_nodes<8>(a, ctx);
      // Each wide node but the root is an inner node of the tree.
      EXPECT_LE(a.nodes<Layout::Wide4>().size(), a.stats.nodes - a.stats.leaves + 1) << ctx;
      EXPECT_LE(a.nodes<Layout::Wide8>().size(), a.stats.nodes - a.stats.leaves + 1) << ctx;
      // Each prim of the scene is in some block (a leaf's duplicates of one prim are merged).
      std::vector<uint8_t> seen(scene.triangles.size(), 0);
      for (const WideTriangles4& blk : a.nodes<Layout::WideBlocks>())
        for (uint32_t p : blk.prim)
          if (p != kWideNoPrim) seen.at(p) = 1;
      for (uint32_t r : a.tree.refs) EXPECT_TRUE(seen[r]) << ctx << ": prim " << r << " lost";
    }
  }
}

TEST(Wide, SmallSubtreesBecomeOneLeafBlock) {
  const Scene scene = load_scene("proc:atrium:3000");
  const Accel a = build_accel(scene, Builder::Sah);
  // Leaves hold about 2 references in the binary tree; merged subtrees fill the blocks better.
  uint64_t lanes = 0;
  for (const WideTriangles4& blk : a.nodes<Layout::WideBlocks>())
    for (uint32_t p : blk.prim) lanes += p != kWideNoPrim;
  EXPECT_GT(double(lanes) / double(a.nodes<Layout::WideBlocks>().size()), 2.5);
  EXPECT_LT(a.nodes<Layout::WideBlocks>().size(), a.stats.leaves);
}

// Leaves share blocks by their tails (make_wide_leaves): on SAH trees almost every lane holds a
// triangle, and on every builder some blocks are in more than one leaf's run.
TEST(Wide, LeavesShareBlocksByTheirTails) {
  const Scene scene = load_scene("proc:atrium:3000");
  for (Builder b : {Builder::Sah, Builder::Median, Builder::Sbvh}) {
    const Accel a = build_accel(scene, b);
    const auto& blocks = a.nodes<Layout::WideBlocks>();
    uint64_t lanes = 0, runs = 0, run_blocks = 0;
    for (const WideTriangles4& blk : blocks)
      for (uint32_t p : blk.prim) lanes += p != kWideNoPrim;
    for (const WideNode8& n : a.nodes<Layout::Wide8>())
      for (uint32_t s = 0; s < n.child_count; ++s)
        if (wide_is_leaf(n.child[s])) {
          ++runs;
          run_blocks += wide_leaf_count(n.child[s]);
        }
    // The median builder's leaves hold 3 or 4 references, whose tails of 3 rarely pair.
    EXPECT_GT(double(lanes) / double(blocks.size()), b == Builder::Median ? 2.9 : 3.6)
        << builder_id(b) << " lanes " << lanes << " blocks " << blocks.size();
    // Shared blocks are named by more than one leaf.
    EXPECT_GT(run_blocks, blocks.size()) << builder_id(b);
    EXPECT_GT(runs, 0u) << builder_id(b);
  }
}

// The order of each octant is raycode-geo's order of the binary subtree: for octant c and its
// opposite 7 − c the order is reversed, since geo masks flip with the diagonal (ties aside:
// children whose centres differ along the diagonal are ordered strictly).
TEST(Wide, OppositeOctantsVisitInOppositeOrder) {
  const Scene scene = load_scene("proc:atrium:3000");
  const Accel a = build_accel(scene, Builder::Sah);
  uint64_t nodes = 0, reversed = 0;
  for (const WideNode8& n : a.nodes<Layout::Wide8>()) {
    if (n.child_count < 2) continue;
    ++nodes;
    bool all = true;
    for (uint32_t c = 0; c < 8; ++c)
      for (uint32_t p = 0; p < n.child_count; ++p)
        all = all && n.order_slot(c, p) == n.order_slot(7 - c, n.child_count - 1 - p);
    reversed += all;
  }
  ASSERT_GT(nodes, 100u);
  EXPECT_GT(double(reversed) / double(nodes), 0.9);
}

TEST(Wide, ValidateRejectsCorruptLayouts) {
  const Scene scene = load_scene("proc:atrium:2000");
  const Accel a = build_accel(scene, Builder::Sah);
  const uint32_t refs = uint32_t(a.ref_tris.size());
  ASSERT_GT(a.nodes<Layout::Wide8>().size(), 4u);
  const auto rejects = [&](auto edit, const char* what) {
    NodeArray<WideNode8> nodes = a.nodes<Layout::Wide8>();
    NodeArray<WideTriangles4> blocks = a.nodes<Layout::WideBlocks>();
    edit(nodes, blocks);
    EXPECT_THROW(validate(nodes, blocks, refs), Error) << what;
  };
  EXPECT_NO_THROW(validate(a.nodes<Layout::Wide8>(), a.nodes<Layout::WideBlocks>(), refs));
  rejects([](auto& n, auto&) { n[2].parent ^= 8u; }, "wrong parent link");
  // A link far out of range is refused before the parent's box is read through it.
  rejects([](auto& n, auto&) { n[2].parent = 0xFFFFFFF0u; }, "parent link out of range");
  rejects([](auto& n, auto&) { n[1].parent ^= 1u; }, "wrong slot in parent");
  rejects([](auto& n, auto&) { n[0].order[0] = n[0].order[1] = 0; }, "order not a permutation");
  rejects([](auto& n, auto&) { n[0].child[n[0].child_count - 1] = kWideEmpty; }, "empty child");
  rejects([](auto& n, auto&) { n[3].child_count = 0; }, "no children");
  rejects([](auto& n, auto&) { n[1].bounds[0][0] -= 1e3f; }, "child box outside its node");
  rejects([](auto& n, auto&) { n[1].child[0] = 0; }, "a cycle back to the root");
  rejects([](auto&, auto& b) { b.emplace_back(b.back()); }, "a block in no leaf");
  rejects(
      [](auto&, auto& b) {
        b[0].prim[1] = kWideNoPrim;
        if (b[0].prim[2] == kWideNoPrim) b[0].prim[2] = 0;
      },
      "an unused lane before a used one");
}

// Every instruction set this CPU has gives the scalar code's hits and counters, bit for bit.
TEST(Wide, EveryIsaMatchesTheScalarCode) {
  std::vector<WideIsa> isas;
  for (WideIsa i : {WideIsa::Avx2, WideIsa::Avx512})
    if (wide_isa_available(i)) isas.push_back(i);
  if (isas.empty())
    GTEST_SKIP() << "this CPU has neither AVX2 nor AVX-512: only the scalar code runs";
  std::vector<test::NamedScene> scenes = test::adversarial_scenes();
  if (const auto sponza = test::shared_scene("dabrovic_sponza.obj.gz"); !sponza.empty())
    scenes.push_back({"sponza", load_scene(sponza.string())});
  for (const auto& [name, scene] : scenes) {
    for (Builder b : {Builder::Sah, Builder::Sbvh}) {
      const Accel a = build_accel(scene, b);
      const std::vector<Ray> rays = test::test_rays(scene, 3000);
      for (Method m : kWideMethods)
        for (HitMode mode : {HitMode::Closest, HitMode::Any}) {
          const std::string ctx = name + "/" + std::string(builder_id(b)) + "/" +
                                  std::string(method_id(m)) + "/" + std::string(hit_mode_id(mode));
          std::vector<Hit> ref(rays.size()), got(rays.size());
          std::vector<RayCounters> ref_c, got_c;
          trace(a, rays, ref, {.method = m, .mode = mode, .wide_isa = WideIsa::Scalar}, &ref_c);
          for (WideIsa isa : isas) {
            trace(a, rays, got, {.method = m, .mode = mode, .wide_isa = isa}, &got_c);
            ASSERT_EQ(std::memcmp(ref.data(), got.data(), ref.size() * sizeof(Hit)), 0)
                << ctx << " " << wide_isa_id(isa);
            ASSERT_EQ(std::memcmp(ref_c.data(), got_c.data(), ref_c.size() * sizeof(RayCounters)),
                      0)
                << ctx << " " << wide_isa_id(isa) << " counters";
            trace(a, rays, got, {.method = m, .mode = mode, .wide_isa = isa});
            ASSERT_EQ(std::memcmp(ref.data(), got.data(), ref.size() * sizeof(Hit)), 0)
                << ctx << " " << wide_isa_id(isa) << " plain";
          }
        }
    }
  }
}

TEST(Wide, AnIsaTheCpuLacksIsAnError) {
  const Scene scene = load_scene("proc:atrium:500");
  const Accel a = build_accel(scene, Builder::Sah);
  std::vector<Ray> rays = test::test_rays(scene, 10);
  std::vector<Hit> hits(rays.size());
  for (WideIsa i : {WideIsa::Avx2, WideIsa::Avx512}) {
    if (wide_isa_available(i)) continue;
    EXPECT_THROW(trace(a, rays, hits, {.method = Method::Wide8Raycode, .wide_isa = i}), Error);
  }
  EXPECT_NO_THROW(
      trace(a, rays, hits, {.method = Method::Wide8Raycode, .wide_isa = WideIsa::Scalar}));
  EXPECT_EQ(parse_wide_isa("avx2"), WideIsa::Avx2);
  EXPECT_THROW(parse_wide_isa("sse9"), Error);
  EXPECT_NE(best_wide_isa(), WideIsa::Auto);
}

// The stackless traversal with fewer register levels than the tree's depth resumes the levels
// that fell out by testing their children again: the hits stay brute's.
template <uint32_t N, uint32_t Levels, class HitKind>
std::vector<Hit> trace_with_levels(const Accel& a, const std::vector<Ray>& rays,
                                   std::vector<RayCounters>& counters) {
  const TraceViews v = make_trace_views(a);
  const WideView<N> wv = view<(N == 4 ? Layout::Wide4 : Layout::Wide8)>(v.layouts);
  std::vector<Hit> hits(rays.size());
  counters.assign(rays.size(), {});
  for (size_t i = 0; i < rays.size(); ++i) {
    const Ray& r = rays[i];
    Counters<Counting> ctr;
    hits[i] = Hit{};
    if (!ray_problem(r)) {
      float tmax = r.tmax;
      const WatertightRay wr = make_watertight_ray(r);
      WideTriangleLeaf<HitKind, Counting, ScalarWideTriangles> leaf{
          wv.blocks, wv.block_count, ScalarWideTriangles(wr), r.tmin, &hits[i], &ctr};
      const BoxRay br = make_box_ray(r);
      const ScalarWideBoxes<N> boxes(br);
      traverse_wide_raycode<N, HitKind, Counting, ScalarWideBoxes<N>, decltype(leaf)&, Levels>(
          wv, boxes, br, r.tmin, tmax, leaf, ctr);
    }
    counters[i] = ctr.c;
  }
  return hits;
}

template <uint32_t N>
uint32_t wide_depth(const NodeArray<WideNode<N>>& nodes) {
  uint32_t depth = 0;
  for (uint32_t k = 0; k < nodes.size(); ++k) {
    uint32_t d = 1;
    for (uint32_t j = k; j != 0; j = nodes[j].parent_node()) ++d;
    depth = std::max(depth, d);
  }
  return depth;
}

TEST(Wide, LevelsThatLeaveTheRegistersAreResumedExactly) {
  const Scene scene = load_scene("proc:atrium:6000");
  for (Builder b : {Builder::Sah, Builder::Sbvh}) {
    const Accel a = build_accel(scene, b);
    ASSERT_GE(wide_depth(a.nodes<Layout::Wide8>()), 4u);
    const std::vector<Ray> rays = test::test_rays(scene, 4000);
    const std::vector<Hit> brute = test::brute_hits(a, rays);
    std::vector<RayCounters> c8, c1, c2;
    const std::vector<Hit> full = trace_with_levels<8, kWideLevels, ClosestHit>(a, rays, c8);
    const std::vector<Hit> one = trace_with_levels<8, 1, ClosestHit>(a, rays, c1);
    const std::vector<Hit> two4 = trace_with_levels<4, 2, ClosestHit>(a, rays, c2);
    uint64_t tests_full = 0, tests_one = 0;
    for (size_t i = 0; i < rays.size(); ++i) {
      EXPECT_EQ(std::memcmp(&full[i], &one[i], sizeof(Hit)), 0) << builder_id(b) << " ray " << i;
      EXPECT_EQ(std::memcmp(&full[i], &two4[i], sizeof(Hit)), 0) << builder_id(b) << " ray " << i;
      EXPECT_EQ(full[i].t, brute[i].t) << builder_id(b) << " ray " << i;
      tests_full += c8[i].node_visits;
      tests_one += c1[i].node_visits;
    }
    // Resuming by testing again costs node tests: one level in registers tests more.
    EXPECT_GT(tests_one, tests_full) << builder_id(b);
    std::vector<RayCounters> any_c;
    const std::vector<Hit> any = trace_with_levels<8, 1, AnyHit>(a, rays, any_c);
    for (size_t i = 0; i < rays.size(); ++i)
      EXPECT_EQ(any[i].is_hit(), brute[i].is_hit()) << builder_id(b) << " any ray " << i;
  }
}

// The counters the wide methods report: box tests are the non-empty slots of each node tested,
// so at most N per node visit; the stack method climbs never, the stackless one once per node
// entered but the root, at most.
TEST(Wide, CountersAreConsistent) {
  const Scene scene = load_scene("proc:atrium:4000");
  const Accel a = build_accel(scene, Builder::Sah);
  const std::vector<Ray> rays = test::test_rays(scene, 3000);
  for (Method m : kWideMethods) {
    std::vector<Hit> hits(rays.size());
    std::vector<RayCounters> c;
    trace(a, rays, hits, {.method = m}, &c);
    const uint32_t n = wide_width(m);
    const bool stackless = m == Method::Wide4Raycode || m == Method::Wide8Raycode;
    uint64_t visits = 0;
    for (size_t i = 0; i < rays.size(); ++i) {
      if (ray_problem(rays[i])) continue;
      EXPECT_GE(c[i].node_visits, 1u) << method_id(m);
      EXPECT_LE(c[i].box_tests, n * c[i].node_visits) << method_id(m);
      EXPECT_GE(c[i].box_tests, c[i].node_visits) << method_id(m);
      if (stackless) {
        EXPECT_LE(c[i].parent_steps, c[i].node_visits) << method_id(m);
      } else {
        EXPECT_EQ(c[i].parent_steps, 0u) << method_id(m);
      }
      EXPECT_EQ(c[i].box_tests,
                c[i].box_entered() + c[i].box_beside + c[i].box_behind + c[i].box_beyond)
          << method_id(m);
      visits += c[i].node_visits;
    }
    EXPECT_GT(visits, rays.size()) << method_id(m);
  }
}

TEST(Wide, MemoryPerTriangleIsReported) {
  const Scene scene = load_scene("proc:atrium:4000");
  const Accel a = build_accel(scene, Builder::Sah);
  EXPECT_EQ(a.layout_bytes(Method::Wide8Raycode),
            a.nodes<Layout::Wide8>().size() * sizeof(WideNode8));
  EXPECT_EQ(a.layout_bytes(Method::Wide4Stack),
            a.nodes<Layout::Wide4>().size() * sizeof(WideNode4));
  EXPECT_EQ(a.triangle_bytes(Method::Wide8Stack),
            a.nodes<Layout::WideBlocks>().size() * sizeof(WideTriangles4));
  EXPECT_EQ(node_bytes(Layout::Wide8), 256u);
  EXPECT_EQ(node_bytes(Layout::Wide4), 128u);
}

}  // namespace
}  // namespace raycode
