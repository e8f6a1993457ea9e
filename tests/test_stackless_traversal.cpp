// The stackless traversals against each other: stack-axis, raycode-axis and hapala test the same
// boxes, raycode-trail those of raycode-geo; the counters' consistency, stack-random's seeding, and
// the bounded loops on adversarial and corrupted trees.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <numeric>
#include <random>

#include "raycode/core/error.hpp"
#include "raycode/layout/raycode_layout.hpp"
#include "raycode/layout/skip_layout.hpp"
#include "raycode/raygen.hpp"
#include "raycode/trace.hpp"
#include "raycode/traverse/trace_ray.hpp"
#include "support.hpp"
#include "stackless_fixtures.hpp"
#include "traversal_fixtures.hpp"

using namespace raycode;
using test::NoHit;
using test::bvh32_tree_nodes;
using test::make_shape;
using test::octant_rays;
using test::RayCodeLayout;
using test::SkipLayout;
using test::raycode_layout;
using test::skip_layout;
using test::tested_boxes;

TEST(StacklessTraversal, StackAxisRaycodeAxisAndHapalaTestTheSameBoxes) {
  const std::vector<std::string> scenes = {"soup", "coplanar", "duplicated", "fan", "soup-1e4"};
  size_t rays_checked = 0;
  for (const auto& ns : test::adversarial_scenes()) {
    if (std::find(scenes.begin(), scenes.end(), ns.name) == scenes.end() &&
        ns.name.rfind("proc-", 0) != 0)
      continue;
    const std::vector<Ray> rays = test::test_rays(ns.scene, 600, 21);
    for (Builder b : {Builder::Sah, Builder::Median, Builder::Sbvh}) {
      const Accel acc = build_accel(ns.scene, b);
      const TraceViews v = make_trace_views(acc);
      const std::vector<uint32_t> from_bvh = bvh32_tree_nodes(acc);
      const std::vector<uint32_t> from_rc = raycode_layout(acc.tree, MaskPolicy::Axis).tree_node;
      for (size_t i = 0; i < rays.size(); ++i) {
        Hit h0, h1, h2;
        const auto s = tested_boxes<Method::StackAxis, ClosestHit>(v, rays[i], from_bvh, h0);
        const auto r = tested_boxes<Method::RaycodeAxis, ClosestHit>(v, rays[i], from_rc, h1);
        const auto h = tested_boxes<Method::Hapala, ClosestHit>(v, rays[i], from_rc, h2);
        ASSERT_EQ(s, r) << ns.name << "/" << builder_id(b) << " ray " << i;
        ASSERT_EQ(s, h) << ns.name << "/" << builder_id(b) << " ray " << i;
        EXPECT_EQ(h0.t, h1.t);
        EXPECT_EQ(h0.t, h2.t);
        const auto sa = tested_boxes<Method::StackAxis, AnyHit>(v, rays[i], from_bvh, h0);
        const auto ra = tested_boxes<Method::RaycodeAxis, AnyHit>(v, rays[i], from_rc, h1);
        const auto ha = tested_boxes<Method::Hapala, AnyHit>(v, rays[i], from_rc, h2);
        ASSERT_EQ(sa, ra) << ns.name << "/" << builder_id(b) << " any, ray " << i;
        ASSERT_EQ(sa, ha) << ns.name << "/" << builder_id(b) << " any, ray " << i;
        ++rays_checked;
      }
    }
  }
  EXPECT_GT(rays_checked, 5000u);
}

// raycode-trail changes only how the walk resumes after a subtree (one bit scan and the parent
// links), not the order: it tests raycode-geo's boxes, in raycode-geo's order, for every ray.
TEST(StacklessTraversal, RaycodeTrailTestsTheBoxesOfRaycodeGeo) {
  size_t rays_checked = 0;
  for (const auto& ns : test::adversarial_scenes()) {
    const std::vector<Ray> rays = test::test_rays(ns.scene, 400, 23);
    for (Builder b : {Builder::Sah, Builder::Median, Builder::Sbvh}) {
      const Accel acc = build_accel(ns.scene, b);
      const TraceViews v = make_trace_views(acc);
      const std::vector<uint32_t> from_geo = raycode_layout(acc.tree, MaskPolicy::Geo).tree_node;
      for (size_t i = 0; i < rays.size(); ++i) {
        Hit g, t;
        const std::string ctx = ns.name + "/" + std::string(builder_id(b)) + " ray " + std::to_string(i);
        ASSERT_EQ((tested_boxes<Method::RaycodeGeo, ClosestHit>(v, rays[i], from_geo, g)),
                  (tested_boxes<Method::RaycodeTrail, ClosestHit>(v, rays[i], from_geo, t)))
            << ctx;
        EXPECT_EQ(g.t, t.t) << ctx;
        EXPECT_EQ(g.prim, t.prim) << ctx;
        ASSERT_EQ((tested_boxes<Method::RaycodeGeo, AnyHit>(v, rays[i], from_geo, g)),
                  (tested_boxes<Method::RaycodeTrail, AnyHit>(v, rays[i], from_geo, t)))
            << "any, " << ctx;
        ++rays_checked;
      }
    }
  }
  EXPECT_GT(rays_checked, 5000u);
}

TEST(StacklessTraversal, CountersAreConsistent) {
  const Scene s = make_procedural_scene("soup", 3000);
  const Accel acc = build_accel(s, Builder::Sah);
  const std::vector<Ray> rays = test::test_rays(s, 2000, 5);
  std::vector<Hit> hits(rays.size());
  std::vector<RayCounters> axis, hap, geo, skip, naive, trail;
  trace(acc, rays, hits, {.method = Method::RaycodeAxis, .threads = 1}, &axis);
  trace(acc, rays, hits, {.method = Method::Hapala, .threads = 1}, &hap);
  trace(acc, rays, hits, {.method = Method::RaycodeGeo, .threads = 1}, &geo);
  trace(acc, rays, hits, {.method = Method::SkipFixed, .threads = 1}, &skip);
  trace(acc, rays, hits, {.method = Method::StackNaive, .threads = 1}, &naive);
  trace(acc, rays, hits, {.method = Method::RaycodeTrail, .threads = 1}, &trail);
  const uint32_t n = uint32_t(acc.nodes<Layout::RaycodeAxis>().size());
  for (size_t i = 0; i < rays.size(); ++i) {
    // Same boxes; hapala fetches no parent after a near child, so it never fetches more.
    EXPECT_EQ(axis[i].box_tests, hap[i].box_tests);
    EXPECT_EQ(axis[i].parent_steps, hap[i].parent_steps);
    EXPECT_LE(hap[i].node_visits, axis[i].node_visits);
    // One box test per node made current; the rest of the visits are parent fetches.
    EXPECT_GE(axis[i].node_visits, axis[i].box_tests + axis[i].parent_steps);
    EXPECT_LE(axis[i].node_visits, 2 * n - 1);
    EXPECT_LE(geo[i].node_visits, 2 * n - 1);
    EXPECT_EQ(skip[i].node_visits, skip[i].box_tests);
    EXPECT_EQ(skip[i].parent_steps, 0u);
    EXPECT_EQ(naive[i].node_visits, naive[i].box_tests);
    // The trail tests geo's boxes; it fetches no record to leave a first child or for the last
    // level of a climb, and stops without climbing once no sibling is pending.
    EXPECT_EQ(trail[i].box_tests, geo[i].box_tests);
    EXPECT_LE(trail[i].parent_steps, geo[i].parent_steps);
    EXPECT_LE(trail[i].node_visits, geo[i].node_visits);
    EXPECT_GE(trail[i].node_visits, trail[i].box_tests);
  }
}

TEST(StacklessTraversal, StackRandomIsReproduciblePerSeed) {
  const Scene s = make_procedural_scene("soup", 3000);
  const Accel acc = build_accel(s, Builder::Sah);
  const std::vector<Ray> rays = test::test_rays(s, 1000, 9);
  std::vector<Hit> hits(rays.size());
  std::vector<RayCounters> a, b, c;
  trace(acc, rays, hits, {.method = Method::StackRandom, .threads = 1, .seed = 5}, &a);
  trace(acc, rays, hits, {.method = Method::StackRandom, .threads = 0, .seed = 5}, &b);
  trace(acc, rays, hits, {.method = Method::StackRandom, .threads = 1, .seed = 6}, &c);
  size_t differ = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    EXPECT_EQ(a[i].box_tests, b[i].box_tests) << "ray " << i;  // independent of threads
    differ += a[i].box_tests != c[i].box_tests;
  }
  EXPECT_GT(differ, rays.size() / 20);
}

// A set traced in pieces (TraceOptions::first_index) traces as the whole: stack-random's order
// follows a ray's index in the set, so any-hit finds the same hits and counters the same tests.
TEST(StacklessTraversal, StackRandomInPiecesTracesAsTheWhole) {
  const Scene s = make_procedural_scene("soup", 3000);
  const Accel acc = build_accel(s, Builder::Sah);
  const std::vector<Ray> rays = test::test_rays(s, 1000, 9);
  const TraceOptions whole{.method = Method::StackRandom, .mode = HitMode::Any, .seed = 5};
  std::vector<Hit> a(rays.size()), b(rays.size());
  std::vector<RayCounters> ca, cb, piece;
  trace(acc, rays, a, whole, &ca);
  cb.resize(rays.size());
  for (size_t first = 0; first < rays.size(); first += 300) {
    const size_t n = std::min<size_t>(300, rays.size() - first);
    TraceOptions o = whole;
    o.first_index = first;
    trace(acc, std::span(rays).subspan(first, n), std::span(b).subspan(first, n), o, &piece);
    std::copy(piece.begin(), piece.end(), cb.begin() + first);
  }
  size_t hits = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    EXPECT_EQ(a[i].prim, b[i].prim) << "ray " << i;
    EXPECT_EQ(a[i].t, b[i].t) << "ray " << i;
    EXPECT_EQ(ca[i].box_tests, cb[i].box_tests) << "ray " << i;
    hits += a[i].is_hit();
  }
  EXPECT_GT(hits, rays.size() / 10);
  // The index matters: the same rays traced as if they came later in the set differ.
  TraceOptions shifted = whole;
  shifted.first_index = 12345;
  std::vector<RayCounters> cs;
  trace(acc, rays, b, shifted, &cs);
  size_t differ = 0;
  for (size_t i = 0; i < rays.size(); ++i) differ += ca[i].box_tests != cs[i].box_tests;
  EXPECT_GT(differ, rays.size() / 20);
}

// --- bounded loops -----------------------------------------------------------------------

TEST(StacklessTraversal, LoopsAreBoundedOnAdversarialTrees) {
  for (const std::string shape : {"caterpillar", "balanced", "random"}) {
    for (uint32_t size : {1u, 2u, 3u, 65u, 1000u}) {
      const BinaryTree t = make_shape(shape, size);
      validate(t, 1);
      const uint32_t n = uint32_t(t.nodes.size());
      const RayCodeLayout rc = raycode_layout(t, MaskPolicy::Axis);
      const RayCodeLayout geo = raycode_layout(t, MaskPolicy::Geo);
      const SkipLayout skip = skip_layout(t, SkipOrder::Random, 7);
      validate(rc.nodes, 1, MaskPolicy::Axis);
      validate(geo.nodes, 1, MaskPolicy::Geo);
      validate(skip.nodes, 1);
      for (const Ray& r : octant_rays()) {
        // Every box is the same and no leaf hits: the whole tree is walked.
        const BoxRay br = make_box_ray(r);
        float tmax = INFINITY;
        Counters<Counting> a, h, g, s, tr;
        traverse_raycode<ClosestHit>(Accel::view(rc.nodes), br, 0.f, tmax, NoHit{}, a);
        traverse_raycode_trail<ClosestHit>(Accel::view(geo.nodes), br, 0.f, tmax, NoHit{}, tr);
        traverse_hapala<ClosestHit>(Accel::view(rc.nodes), br, 0.f, tmax, NoHit{}, h);
        traverse_raycode<ClosestHit>(Accel::view(geo.nodes), br, 0.f, tmax, NoHit{}, g);
        traverse_skip<ClosestHit>(Accel::view(skip.nodes), br, 0.f, tmax, NoHit{}, s);
        const std::string ctx = shape + " " + std::to_string(size);
        // Each node once, and one parent fetch per sibling move and per climb: exactly 2n − 1.
        EXPECT_EQ(a.c.box_tests, n) << ctx;
        EXPECT_EQ(a.c.node_visits, 2 * n - 1) << ctx;
        EXPECT_EQ(a.c.parent_steps, (n - 1) / 2) << ctx;
        EXPECT_EQ(g.c.node_visits, 2 * n - 1) << ctx;
        EXPECT_EQ(h.c.box_tests, n) << ctx;
        EXPECT_LE(h.c.node_visits, 2 * n - 1) << ctx;
        EXPECT_EQ(s.c.box_tests, n) << ctx;
        // The trail: each node once; an ancestor record once per climb through it, and no
        // climb at all once no sibling is pending (geo climbs back to the root to learn that).
        EXPECT_EQ(tr.c.box_tests, n) << ctx;
        EXPECT_LE(tr.c.parent_steps, g.c.parent_steps) << ctx;
        EXPECT_LE(tr.c.node_visits, 2 * n - 1) << ctx;
      }
    }
  }
}

TEST(StacklessTraversal, CorruptedTreesTerminate) {
  const BinaryTree t = make_shape("balanced", 64);
  const RayCodeLayout rc = raycode_layout(t, MaskPolicy::Axis);
  const SkipLayout skip = skip_layout(t, SkipOrder::Fixed);
  const uint32_t n = uint32_t(rc.nodes.size());
  std::mt19937_64 rng(17);
  uint32_t caught = 0;
  for (int trial = 0; trial < 200; ++trial) {
    // A parent index moved to another node in range (cycles included), or a skip index moved
    // backwards: validate() rejects it, traversal still ends within its guard.
    NodeArray<RayCodeNode> bad = rc.nodes;
    const uint32_t k = kFirstPairIndex + uint32_t(rng() % (n - kFirstPairIndex));
    const uint32_t p = uint32_t(rng() % n);
    if (p == raycode_parent(bad.data(), k)) continue;
    set_raycode_parent(bad.data(), k, p);
    EXPECT_THROW(validate(bad, 1), Error);
    NodeArray<SkipNode> bads = skip.nodes;
    const auto inner = uint32_t(rng() % bads.size());
    if (!bads[inner].is_leaf()) bads[inner].index = uint32_t(rng() % (inner + 1));
    for (const Ray& r : octant_rays()) {
      const BoxRay br = make_box_ray(r);
      float tmax = INFINITY;
      Counters<Counting> a, h, s, tr;
      traverse_raycode<ClosestHit>(Accel::view(bad), br, 0.f, tmax, NoHit{}, a);
      traverse_raycode_trail<ClosestHit>(Accel::view(bad), br, 0.f, tmax, NoHit{}, tr);
      traverse_hapala<ClosestHit>(Accel::view(bad), br, 0.f, tmax, NoHit{}, h);
      traverse_skip<ClosestHit>(Accel::view(bads), br, 0.f, tmax, NoHit{}, s);
      EXPECT_LE(a.c.node_visits, 2 * n + 2);
      EXPECT_LE(h.c.node_visits, 2 * n + 3);
      EXPECT_LE(s.c.node_visits, 2 * n + 2);
      EXPECT_LE(tr.c.node_visits, 2 * n + 2);
    }
    ++caught;
  }
  EXPECT_GT(caught, 100u);
}
