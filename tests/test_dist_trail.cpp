// dist-trail (traverse/dist_trail.hpp) is stack-dist without the stack: for every ray it visits
// stack-dist's nodes in its order, finds the same hit, and tests stack-dist's boxes in its order
// plus re-tests of stale pending siblings; its counters are consistent, its register depth limit
// is a clear error, its loops end on corrupted layouts. (Against brute: tests/test_traversal.cpp.)
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>
#include <string>
#include <unordered_set>

#include "raycode/build/tree_stats.hpp"
#include "raycode/core/error.hpp"
#include "raycode/layout/raycode_layout.hpp"
#include "raycode/raygen.hpp"
#include "raycode/trace.hpp"
#include "raycode/traverse/dist_trail.hpp"
#include "raycode/traverse/trace_ray.hpp"
#include "support.hpp"
#include "traversal_fixtures.hpp"

using namespace raycode;
using test::NoHit;
using test::bvh32_tree_nodes;
using test::make_shape;
using test::octant_rays;

namespace {

// What one method does for one ray: the nodes made current and the boxes tested, as BinaryTree
// node ids in order, the counters and the hit.
struct Walk {
  std::vector<uint32_t> visited, tested;
  RayCounters c;
  Hit hit;
};

// Through trace_ray (M), or, with Slots set, dist-trail with that many distance slots set up as
// trace_ray sets up a method (0: the two registers alone, every cull by a re-test).
constexpr uint32_t kThroughTraceRay = 0xFFFFFFFFu;
template <Method M, class HitKind, uint32_t Slots = kThroughTraceRay>
Walk walk(const TraceViews& v, const Ray& ray, const std::vector<uint32_t>& to_tree) {
  std::vector<uint32_t> vis(2 * to_tree.size() + 8), box(4 * to_tree.size() + 8);
  Counters<Recording> ctr;
  ctr.visited = vis.data();
  ctr.visit_capacity = uint32_t(vis.size());
  ctr.tested = box.data();
  ctr.capacity = uint32_t(box.size());
  Walk w;
  if constexpr (Slots == kThroughTraceRay) {
    trace_ray<M, HitKind, Recording>(v, ray, 0, w.hit, ctr);
  } else if (!ray_problem(ray)) {
    float tmax = ray.tmax;
    TriangleLeaf<HitKind, Recording> leaf{v.ref_tris, v.ref_prims, v.ref_count,
                                          make_watertight_ray(ray), ray.tmin, &w.hit, &ctr};
    traverse_dist_trail_slots<Slots, HitKind>(view<Layout::RaycodeGeo>(v.layouts),
                                              make_box_ray(ray), ray.tmin, tmax, leaf, ctr);
  }
  EXPECT_LE(ctr.visits, ctr.visit_capacity);
  EXPECT_LE(ctr.size, ctr.capacity);
  EXPECT_EQ(ctr.size, ctr.c.box_tests);
  vis.resize(std::min(ctr.visits, ctr.visit_capacity));
  box.resize(std::min(ctr.size, ctr.capacity));
  for (uint32_t& k : vis) k = to_tree.at(k);
  for (uint32_t& k : box) k = to_tree.at(k);
  w.visited = std::move(vis);
  w.tested = std::move(box);
  w.c = ctr.c;
  return w;
}

// Totals over many rays, to show that the paths the claim is about were taken.
struct Tally {
  size_t rays = 0, retests = 0, retest_misses = 0, climbs = 0;
};

// The claim for one ray: dist-trail (d) against stack-dist (s).
void expect_same_walk(const Walk& s, const Walk& d, const std::string& ctx, Tally& tally) {
  ASSERT_EQ(s.visited, d.visited) << ctx << ": visit order";
  EXPECT_EQ(s.hit.t, d.hit.t) << ctx;
  EXPECT_EQ(s.hit.prim, d.hit.prim) << ctx;
  EXPECT_EQ(s.c.tri_tests, d.c.tri_tests) << ctx;
  // Boxes: stack-dist tests each box once; dist-trail's tests, without the repeats, are the
  // same sequence, and its box_tests counter is stack-dist's plus the repeats (the re-tests).
  std::unordered_set<uint32_t> seen;
  std::vector<uint32_t> first_tests;
  size_t retests = 0, misses = 0;
  const std::unordered_set<uint32_t> visited(d.visited.begin(), d.visited.end());
  for (uint32_t k : d.tested) {
    if (seen.insert(k).second) {
      first_tests.push_back(k);
    } else {
      ++retests;
      misses += !visited.count(k);  // re-tested and then skipped
    }
  }
  ASSERT_EQ(first_tests, s.tested) << ctx << ": box order";
  EXPECT_EQ(d.c.box_tests, s.c.box_tests + retests) << ctx;
  // Records: the visits, one per re-test miss, and the ancestors fetched on climbs (never more
  // than the levels climbed).
  EXPECT_EQ(d.visited.size(), s.c.node_visits) << ctx;
  EXPECT_GE(d.c.node_visits, s.c.node_visits + misses) << ctx;
  EXPECT_LE(d.c.node_visits, s.c.node_visits + misses + d.c.parent_steps) << ctx;
  ++tally.rays;
  tally.retests += retests;
  tally.retest_misses += misses;
  tally.climbs += d.c.parent_steps;
}

// The eight octant diagonals as parallel ray sets (the `dir` kind) over a scene.
std::vector<Ray> diagonal_rays(const Scene& scene, const Accel& accel, uint32_t side) {
  std::vector<Ray> all;
  for (uint32_t c = 0; c < 8; ++c) {
    RayGenOptions o;
    o.kind = RayKind::Dir;
    o.width = o.height = side;
    o.dir = {(c & 1) ? -1.f : 1.f, (c & 2) ? -1.f : 1.f, (c & 4) ? -1.f : 1.f};
    const std::vector<Ray> r = generate_rays(scene, accel, o);
    all.insert(all.end(), r.begin(), r.end());
  }
  return all;
}

// A leaf callback that hits every leaf at distance t (so only the first leaf shrinks tmax).
struct HitAt {
  float t;
  bool operator()(uint32_t, uint32_t, float& tmax) const {
    if (t > tmax) return false;
    tmax = t;
    return true;
  }
};

// An accel assembled by hand from a tree (no validate(), so deeper trees than the builders
// make are possible); the triangle is the unit box's diagonal plane.
Accel hand_accel(const BinaryTree& t) {
  Accel a;
  a.tree = t;
  a.triangles = {{{0, 0, 0}, {1, 1, 0}, {0.5f, 0.5f, 1}}};
  a.triangle_count = 1;
  a.ref_tris = a.triangles;
  a.ref_prims = {0};
  a.stats = compute_tree_stats(t, a.triangles);
  a.nodes<Layout::Bvh32>() = make_bvh32(t);
  a.nodes<Layout::RaycodeGeo>() = make_raycode_layout(t, MaskPolicy::Geo);
  return a;
}

// dist-trail with 0 slots, 1 slot or the method's kDistTrailShortSlots, chosen at run time.
constexpr uint32_t kSlotCounts[] = {0, 1, kDistTrailShortSlots};
template <class HitKind, class Leaf, class Kind>
void dist_trail(uint32_t slots, const RayCodeView v, const BoxRay& br, float& tmax, Leaf leaf,
                Counters<Kind>& ctr) {
  if (slots == 0)
    traverse_dist_trail_slots<0, HitKind>(v, br, 0.f, tmax, leaf, ctr);
  else if (slots == 1)
    traverse_dist_trail_slots<1, HitKind>(v, br, 0.f, tmax, leaf, ctr);
  else
    traverse_dist_trail_short<HitKind>(v, br, 0.f, tmax, leaf, ctr);
}

}  // namespace

// --- the claim: stack-dist's walk without its stack ------------------------------------------

TEST(DistTrail, VisitsTheNodesOfStackDistInItsOrderOnEveryBuilderAndMode) {
  // The method (kDistTrailShortSlots distance slots), the two registers alone (every cull a re-test)
  // and one slot (distances pushed out often).
  Tally method, regs, one, any;
  for (const auto& ns : test::adversarial_scenes()) {
    std::vector<Ray> rays = test::test_rays(ns.scene, 400, 31);
    for (Builder b : {Builder::Sah, Builder::Median, Builder::Sbvh}) {
      const Accel acc = build_accel(ns.scene, b);
      std::vector<Ray> set = rays;
      if (!acc.tree.empty() && ns.scene.triangles.size() > 100) {
        const std::vector<Ray> diag = diagonal_rays(ns.scene, acc, 8);
        set.insert(set.end(), diag.begin(), diag.end());
      }
      const TraceViews v = make_trace_views(acc);
      const std::vector<uint32_t> from_bvh = bvh32_tree_nodes(acc);
      std::vector<uint32_t> from_rc;
      make_raycode_layout(acc.tree, MaskPolicy::Geo, &from_rc);
      for (size_t i = 0; i < set.size(); ++i) {
        const std::string ctx = ns.name + "/" + std::string(builder_id(b)) + " ray " + std::to_string(i);
        const Walk s = walk<Method::StackDist, ClosestHit>(v, set[i], from_bvh);
        expect_same_walk(s, walk<Method::DistTrailShort, ClosestHit>(v, set[i], from_rc), ctx, method);
        expect_same_walk(s, walk<Method::DistTrailShort, ClosestHit, 0>(v, set[i], from_rc),
                         ctx + " (0 slots)", regs);
        expect_same_walk(s, walk<Method::DistTrailShort, ClosestHit, 1>(v, set[i], from_rc),
                         ctx + " (1 slot)", one);
        const Walk sa = walk<Method::StackDist, AnyHit>(v, set[i], from_bvh);
        expect_same_walk(sa, walk<Method::DistTrailShort, AnyHit>(v, set[i], from_rc), ctx + " (any)", any);
        expect_same_walk(sa, walk<Method::DistTrailShort, AnyHit, 0>(v, set[i], from_rc),
                         ctx + " (any, 0 slots)", any);
        if (HasFatalFailure()) return;
      }
    }
  }
  EXPECT_GT(method.rays, 20000u);
  // Each path was taken: re-tests with misses (pending siblings culled by a closer hit), climbs;
  // the slots save re-tests.
  EXPECT_GT(regs.retests, 1000u);
  EXPECT_GT(regs.retest_misses, 100u);
  EXPECT_GT(one.retests, 100u);
  EXPECT_LT(one.retests, regs.retests);
  EXPECT_LE(method.retests, one.retests);
  EXPECT_GT(regs.climbs, 10000u);
  EXPECT_GT(method.climbs, 1000u);  // siblings pushed out of the slots are found by the climb
  EXPECT_EQ(any.retests, 0u);  // any-hit never shrinks tmax and goes on
}

TEST(DistTrail, StaleSiblingIsCulledLikeStackDist) {
  // Root with two leaves along +x: A = [0,1]^3 (near), B = [5,6]×[0,1]^2 (far). A hit in A at
  // t = 1.5 makes B (entered at t = 6) stale: with its distance kept it is culled without a test;
  // with none kept (0 slots) its box is re-tested, misses, and B is never visited.
  BinaryTree t;
  t.refs = {0, 0};
  t.nodes.resize(3);
  t.nodes[0] = {{{0, 0, 0}, {6, 1, 1}}, {1, 2}, 0, 0, 0};
  t.nodes[1] = {{{0, 0, 0}, {1, 1, 1}}, {0, 0}, 0, 1, -1};
  t.nodes[2] = {{{5, 0, 0}, {6, 1, 1}}, {0, 0}, 1, 1, -1};
  std::vector<uint32_t> to_tree;
  const NodeArray<RayCodeNode> rc = make_raycode_layout(t, MaskPolicy::Geo, &to_tree);
  const RayCodeView view = Accel::view(rc);
  const BoxRay br = make_box_ray({{-1.f, 0.5f, 0.5f}, 0.f, {1.f, 0.f, 0.f}, INFINITY});
  {
    std::vector<uint32_t> vis(8), box(8);
    Counters<Recording> ctr;
    ctr.visited = vis.data();
    ctr.visit_capacity = 8;
    ctr.tested = box.data();
    ctr.capacity = 8;
    float tmax = INFINITY;
    traverse_dist_trail_slots<0, ClosestHit>(view, br, 0.f, tmax, HitAt{1.5f}, ctr);
    EXPECT_EQ(tmax, 1.5f);
    ASSERT_EQ(ctr.visits, 2u);  // root, A
    EXPECT_EQ(to_tree[vis[0]], 0u);
    EXPECT_EQ(to_tree[vis[1]], 1u);
    ASSERT_EQ(ctr.size, 4u);  // root, A, B at the root, B re-tested
    EXPECT_EQ(to_tree[box[3]], 2u);
    EXPECT_EQ(ctr.c.box_tests, 4u);
    EXPECT_EQ(ctr.c.node_visits, 3u);   // root, A, B's record for the re-test
    EXPECT_EQ(ctr.c.parent_steps, 0u);  // B is A's sibling: no climb
  }
  {
    // The method keeps B's distance: culled with stack-dist's three box tests, B never fetched.
    Counters<Counting> ctr;
    float tmax = INFINITY;
    traverse_dist_trail_short<ClosestHit>(view, br, 0.f, tmax, HitAt{1.5f}, ctr);
    EXPECT_EQ(tmax, 1.5f);
    EXPECT_EQ(ctr.c.box_tests, 3u);
    EXPECT_EQ(ctr.c.node_visits, 2u);
  }
  for (int slots = 0; slots < 2; ++slots) {
    // A hit beyond B's entry (t = 6.5): B is still in reach and visited.
    Counters<Counting> ctr;
    float tmax = INFINITY;
    if (slots == 0)
      traverse_dist_trail_slots<0, ClosestHit>(view, br, 0.f, tmax, HitAt{6.5f}, ctr);
    else
      traverse_dist_trail_short<ClosestHit>(view, br, 0.f, tmax, HitAt{6.5f}, ctr);
    EXPECT_EQ(ctr.c.box_tests, slots == 0 ? 4u : 3u);
    EXPECT_EQ(ctr.c.node_visits, 3u);  // root, A, B
    // No hit: tmax never shrinks, so B is entered without a re-test.
    Counters<Counting> nohit;
    tmax = INFINITY;
    if (slots == 0)
      traverse_dist_trail_slots<0, ClosestHit>(view, br, 0.f, tmax, NoHit{}, nohit);
    else
      traverse_dist_trail_short<ClosestHit>(view, br, 0.f, tmax, NoHit{}, nohit);
    EXPECT_EQ(nohit.c.box_tests, 3u);
    EXPECT_EQ(nohit.c.node_visits, 3u);
    // Any-hit ends at A.
    Counters<Counting> anyhit;
    tmax = INFINITY;
    traverse_dist_trail_short<AnyHit>(view, br, 0.f, tmax, HitAt{1.5f}, anyhit);
    EXPECT_EQ(anyhit.c.box_tests, 3u);
    EXPECT_EQ(anyhit.c.node_visits, 2u);
  }
}

TEST(DistTrail, AgreesWithStackDistOnSponza) {
  // stack-dist agrees with Embree on Sponza (tests/test_embree.cpp); dist-trail finds stack-dist's
  // hits bit for bit, with stack-dist's visits, and the visit order on a sample of the rays.
  const auto path = test::shared_scene("dabrovic_sponza.obj.gz");
  if (path.empty()) GTEST_SKIP() << "../shared/scenes/dabrovic_sponza.obj.gz is absent: skipped";
  const Scene scene = load_scene(path.string());
  for (Builder b : {Builder::Sah, Builder::Sbvh}) {
    const Accel accel = build_accel(scene, b);
    const TraceViews v = make_trace_views(accel);
    const std::vector<uint32_t> from_bvh = bvh32_tree_nodes(accel);
    std::vector<uint32_t> from_rc;
    make_raycode_layout(accel.tree, MaskPolicy::Geo, &from_rc);
    RayGenOptions o;
    o.camera = test::sponza_camera();
    o.width = 320;
    o.height = 240;
    o.seed = 3;
    Tally tally;
    for (RayKind kind : {RayKind::Primary, RayKind::Diffuse, RayKind::Shadow, RayKind::Inside}) {
      o.kind = kind;
      const std::vector<Ray> rays = generate_rays(scene, accel, o);
      const HitMode mode = kind == RayKind::Shadow ? HitMode::Any : HitMode::Closest;
      std::vector<Hit> hs(rays.size()), hd(rays.size());
      std::vector<RayCounters> cs, cd;
      trace(accel, rays, hs, {.method = Method::StackDist, .mode = mode}, &cs);
      trace(accel, rays, hd, {.method = Method::DistTrailShort, .mode = mode}, &cd);
      size_t bad = 0, hits = 0;
      uint64_t box_s = 0, box_d = 0;
      for (size_t i = 0; i < rays.size(); ++i) {
        hits += hs[i].is_hit();
        box_s += cs[i].box_tests;
        box_d += cd[i].box_tests;
        bad += hs[i].t != hd[i].t || hs[i].prim != hd[i].prim || cs[i].tri_tests != cd[i].tri_tests ||
               cd[i].box_tests < cs[i].box_tests;
      }
      const std::string ctx = std::string(builder_id(b)) + "/" + std::string(ray_kind_id(kind));
      EXPECT_EQ(bad, 0u) << ctx;
      EXPECT_GT(hits, rays.size() / 10) << ctx;
      EXPECT_LE(double(box_d), 1.03 * double(box_s)) << ctx;
      for (size_t i = 0; i < rays.size(); i += 97) {
        if (mode == HitMode::Any)
          expect_same_walk(walk<Method::StackDist, AnyHit>(v, rays[i], from_bvh),
                           walk<Method::DistTrailShort, AnyHit>(v, rays[i], from_rc), ctx, tally);
        else
          expect_same_walk(walk<Method::StackDist, ClosestHit>(v, rays[i], from_bvh),
                           walk<Method::DistTrailShort, ClosestHit>(v, rays[i], from_rc), ctx, tally);
        if (HasFatalFailure()) return;
      }
    }
    EXPECT_GT(tally.retests, 0u);
  }
}

// --- counters and loop bounds ----------------------------------------------------------------

TEST(DistTrail, WalksWholeTreesWithinItsBounds) {
  for (const std::string shape : {"caterpillar", "balanced", "random"}) {
    for (uint32_t size : {1u, 2u, 3u, 65u, 1000u}) {
      const BinaryTree t = make_shape(shape, size);
      validate(t, 1);
      const uint32_t tree_nodes = uint32_t(t.nodes.size());
      const NodeArray<RayCodeNode> rc = make_raycode_layout(t, MaskPolicy::Geo);
      validate(rc, 1, MaskPolicy::Geo);
      const uint32_t n = uint32_t(rc.size());
      for (const Ray& r : octant_rays())
      for (uint32_t slots : kSlotCounts) {
        const BoxRay br = make_box_ray(r);
        const std::string ctx = shape + " " + std::to_string(size) + ", " + std::to_string(slots) + " slots";
        float tmax = INFINITY;
        Counters<Counting> a;
        dist_trail<ClosestHit>(slots, Accel::view(rc), br, tmax, NoHit{}, a);
        // Every box is the same and no leaf hits: every node is visited once, its box tested
        // once (root alone, then two per inner node), no re-test.
        EXPECT_EQ(a.c.box_tests, tree_nodes) << ctx;
        EXPECT_GE(a.c.node_visits, tree_nodes) << ctx;
        EXPECT_LE(a.c.node_visits, tree_nodes + a.c.parent_steps) << ctx;
        EXPECT_LE(a.c.parent_steps, (tree_nodes - 1) / 2) << ctx;
        EXPECT_LE(a.c.node_visits, 2 * n) << ctx;
        // Deeper than the slots: the climb is taken (and with no slots, at every resume).
        if (shape == "balanced" && size == 1000) {
          EXPECT_GT(a.c.parent_steps, 0u) << ctx;
        }
        // Every leaf hits at the same t, beyond every box: the first hit makes every pending
        // sibling stale; each is entered (by its kept distance, or by a re-test that hits), so
        // only box tests may be added, at most one per level.
        tmax = INFINITY;
        Counters<Counting> h;
        dist_trail<ClosestHit>(slots, Accel::view(rc), br, tmax, HitAt{6.f}, h);
        EXPECT_EQ(h.c.node_visits, a.c.node_visits) << ctx;
        EXPECT_GE(h.c.box_tests, a.c.box_tests) << ctx;
        EXPECT_LE(h.c.box_tests, a.c.box_tests + kMaxDepth) << ctx;
      }
    }
  }
}

TEST(DistTrail, UsesAllSixtyFourLevels) {
  // A caterpillar of exactly kMaxDepth levels: pending bits up to 63 are used and the walk
  // reaches every node (its deepest leaf included).
  const BinaryTree t = make_shape("caterpillar", 1000, kMaxDepth);
  EXPECT_EQ(compute_tree_stats(t, std::vector<Triangle>(1)).depth, kMaxDepth);
  validate(t, 1);
  std::vector<uint32_t> to_tree;
  const NodeArray<RayCodeNode> rc = make_raycode_layout(t, MaskPolicy::Geo, &to_tree);
  for (const Ray& r : octant_rays())
  for (uint32_t slots : kSlotCounts) {
    std::vector<uint32_t> vis(2 * rc.size());
    Counters<Recording> ctr;
    ctr.visited = vis.data();
    ctr.visit_capacity = uint32_t(vis.size());
    float tmax = INFINITY;
    dist_trail<ClosestHit>(slots, Accel::view(rc), make_box_ray(r), tmax, NoHit{}, ctr);
    ASSERT_EQ(ctr.visits, t.nodes.size());
    vis.resize(ctr.visits);
    std::set<uint32_t> nodes;
    for (uint32_t k : vis) nodes.insert(to_tree[k]);
    EXPECT_EQ(nodes.size(), t.nodes.size());
  }
  // And through trace(): the accel of the same tree traces with dist-trail like stack-dist.
  const Accel a = hand_accel(t);
  std::vector<Ray> rays = octant_rays();
  std::vector<Hit> hs(rays.size()), hd(rays.size());
  std::vector<RayCounters> cs, cd;
  trace(a, rays, hs, {.method = Method::StackDist, .threads = 1}, &cs);
  trace(a, rays, hd, {.method = Method::DistTrailShort, .threads = 1}, &cd);
  for (size_t i = 0; i < rays.size(); ++i) {
    EXPECT_EQ(hs[i].t, hd[i].t);
    EXPECT_EQ(cs[i].tri_tests, cd[i].tri_tests);
  }
}

TEST(DistTrail, DeeperThanSixtyFourLevelsIsAClearError) {
  // 65 levels: the builders never make it (they stop at kMaxDepth) and validate() rejects it;
  // an accel assembled by hand from it is refused by trace() for every traversal, naming the
  // limit.
  const BinaryTree t = make_shape("caterpillar", 1000, kMaxDepth + 1);
  ASSERT_EQ(compute_tree_stats(t, std::vector<Triangle>(1)).depth, kMaxDepth + 1);
  EXPECT_THROW(validate(t, 1), Error);
  const Accel a = hand_accel(t);
  EXPECT_THROW(validate(a.nodes<Layout::RaycodeGeo>(), 1), Error);
  std::vector<Ray> rays = octant_rays();
  std::vector<Hit> hits(rays.size());
  for (Method m : all_methods()) {
    // The hand-made accel has the standard and the geo layouts: every method on those.
    if (layout_of(m) != Layout::Bvh32 && layout_of(m) != Layout::RaycodeGeo) continue;
    try {
      trace(a, rays, hits, {.method = m, .threads = 1});
      ADD_FAILURE() << "a 65-level tree was accepted by " << method_id(m);
    } catch (const Error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(std::string(method_id(m))), std::string::npos) << what;
      EXPECT_NE(what.find("64 levels"), std::string::npos) << what;
      EXPECT_NE(what.find("65"), std::string::npos) << what;
    }
  }
  // The traversal itself stays bounded on such a layout (it stops at the depth bound).
  for (const Ray& r : rays) {
    for (uint32_t slots : kSlotCounts) {
      Counters<Counting> ctr;
      float tmax = INFINITY;
      dist_trail<ClosestHit>(slots, Accel::view(a.nodes<Layout::RaycodeGeo>()), make_box_ray(r),
                             tmax, NoHit{}, ctr);
      EXPECT_LE(ctr.c.node_visits, 2 * a.nodes<Layout::RaycodeGeo>().size() + 2);
    }
    Counters<Counting> ctr;
    float tmax = INFINITY;
    traverse_raycode_trail<ClosestHit>(Accel::view(a.nodes<Layout::RaycodeGeo>()), make_box_ray(r),
                                       0.f, tmax, NoHit{}, ctr);
    EXPECT_LE(ctr.c.node_visits, 2 * a.nodes<Layout::RaycodeGeo>().size() + 2);
  }
}

TEST(DistTrail, CorruptedParentLinksTerminate) {
  std::mt19937_64 rng(23);
  uint32_t trials = 0;
  for (const std::string shape : {"balanced", "random", "caterpillar"}) {
    const BinaryTree t = make_shape(shape, 64);
    const NodeArray<RayCodeNode> rc = make_raycode_layout(t, MaskPolicy::Geo);
    const uint32_t n = uint32_t(rc.size());
    for (int trial = 0; trial < 150; ++trial) {
      // One to three parent links moved: to another node in range (cycles and self-links
      // included), past the end, or to the no-parent value.
      NodeArray<RayCodeNode> bad = rc;
      const int links = 1 + int(rng() % 3);
      bool changed = false;
      for (int l = 0; l < links; ++l) {
        const uint32_t k = kFirstPairIndex + uint32_t(rng() % (n - kFirstPairIndex));
        uint32_t p = uint32_t(rng() % n);
        const uint32_t kind = uint32_t(rng() % 8);
        if (kind == 0) p = k;                        // itself
        if (kind == 1) p = n + uint32_t(rng() % 5);  // past the end
        if (kind == 2) p = kRayCodeNoParent;
        if (p == raycode_parent(bad.data(), k)) continue;
        set_raycode_parent(bad.data(), k, p);
        changed = true;
      }
      if (!changed) continue;
      EXPECT_THROW(validate(bad, 1), Error);
      for (const Ray& r : octant_rays()) {
        const BoxRay br = make_box_ray(r);
        for (int leaf = 0; leaf < 2; ++leaf)
        for (uint32_t slots : kSlotCounts) {
          float tmax = INFINITY;
          Counters<Counting> ctr;
          if (leaf == 0)
            dist_trail<ClosestHit>(slots, Accel::view(bad), br, tmax, NoHit{}, ctr);
          else
            dist_trail<ClosestHit>(slots, Accel::view(bad), br, tmax, HitAt{2.f}, ctr);
          EXPECT_LE(ctr.c.node_visits, 2 * n + 2) << shape;
          EXPECT_LE(ctr.c.box_tests, 2 * (2 * n + 2) + 1) << shape;
        }
      }
      ++trials;
    }
  }
  EXPECT_GT(trials, 300u);
}
