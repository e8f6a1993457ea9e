// raycode-sib (issue 8, item 1): the sibling-resident node and its conversion, the same box
// sequence as raycode-geo for every ray, the limits and the unavailable method past them, the
// bounded loop on adversarial and corrupted trees, and agreement on Sponza. (Every method ×
// builder × mode against brute, raycode-sib included, is tests/test_traversal.cpp.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <random>

#include "raycode/core/error.hpp"
#include "raycode/layout/raycode_layout.hpp"
#include "raycode/layout/raycode_sib_layout.hpp"
#include "raycode/raygen.hpp"
#include "raycode/trace.hpp"
#include "raycode/traverse/trace_ray.hpp"
#include "support.hpp"
#include "traversal_fixtures.hpp"

#if RAYCODE_HAVE_EMBREE
#include "peer/embree_peer.hpp"
#endif

using namespace raycode;
using test::NoHit;
using test::bvh32_tree_nodes;
using test::make_shape;
using test::octant_rays;

namespace {

struct SibLayout {
  NodeArray<RayCodeSibNode> nodes;
  std::vector<uint32_t> tree_node;
};
SibLayout sib_layout(const BinaryTree& t) {
  SibLayout l;
  l.nodes = make_raycode_sib_layout(t, &l.tree_node);
  return l;
}
struct GeoLayout {
  NodeArray<RayCodeNode> nodes;
  std::vector<uint32_t> tree_node;
};
GeoLayout geo_layout(const BinaryTree& t) {
  GeoLayout l;
  l.nodes = make_raycode_layout(t, MaskPolicy::Geo, &l.tree_node);
  return l;
}

// The boxes one method tests for one ray, in the method's own node numbering, in test order.
template <Method M, class HitKind>
std::vector<uint32_t> tested_boxes(const TraceViews& v, const Ray& ray, size_t node_count, Hit& hit,
                                   RayCounters& c) {
  std::vector<uint32_t> buf(4 * node_count + 8);
  Counters<Recording> ctr;
  ctr.tested = buf.data();
  ctr.capacity = static_cast<uint32_t>(buf.size());
  trace_ray<M, HitKind, Recording>(v, ray, 0, hit, ctr);
  EXPECT_LE(ctr.size, ctr.capacity);
  EXPECT_EQ(ctr.size, ctr.c.box_tests);
  buf.resize(std::min(ctr.size, ctr.capacity));
  c = ctr.c;
  return buf;
}

// The same tree with nested boxes: each child box a random sub-box of its parent (shrunk by up to
// a quarter of the parent's extent per side), so geo masks vary per node and octant.
BinaryTree nested_boxes(BinaryTree t, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(0.f, 0.25f);
  std::vector<uint32_t> todo{0};
  t.nodes[0].box = {{0, 0, 0}, {1, 1, 1}};
  while (!todo.empty()) {
    const uint32_t k = todo.back();
    todo.pop_back();
    const BinaryNode n = t.nodes[k];
    if (n.is_leaf()) continue;
    for (uint32_t ch : n.child) {
      const Vec3f ext = n.box.hi - n.box.lo;
      const Vec3f lo{n.box.lo.x + u(rng) * ext.x, n.box.lo.y + u(rng) * ext.y, n.box.lo.z + u(rng) * ext.z};
      const Vec3f hi{n.box.hi.x - u(rng) * ext.x, n.box.hi.y - u(rng) * ext.y, n.box.hi.z - u(rng) * ext.z};
      t.nodes[ch].box = {lo, hi};
      todo.push_back(ch);
    }
  }
  return t;
}

// Nodes made current by a whole-tree walk of a geo layout for octant c: every node but the
// padding; the extra fetches of raycode-sib: one per non-root inner node that is the second
// child of its parent for c (its climb reads its sibling's record and goes on).
uint32_t second_inner_children(const NodeArray<RayCodeNode>& geo, uint32_t c) {
  uint32_t n = 0;
  for (uint32_t k = kFirstPairIndex; k < geo.size(); ++k) {
    if (geo[k].is_leaf()) continue;
    if (geo[raycode_parent(geo.data(), k)].first_child(c) != k) ++n;
  }
  return n;
}

}  // namespace

// --- the node ----------------------------------------------------------------------------------

TEST(RayCodeSibNode, IsThirtyTwoBytesWithTheDocumentedBits) {
  EXPECT_EQ(sizeof(RayCodeSibNode), 32u);
  EXPECT_EQ(offsetof(RayCodeSibNode, index), 24u);
  EXPECT_EQ(offsetof(RayCodeSibNode, link), 28u);
  // Inner: leaf bit clear, own mask in bits 23..30, child 0 / 2 in bits 0..22.
  RayCodeSibNode inner{{}, (0xA5u << 23) | 0x7FFFFFu, (0x3Cu << 24) | 0x123456u};
  EXPECT_FALSE(inner.is_leaf());
  EXPECT_EQ(inner.mask(), 0xA5u);
  EXPECT_EQ(inner.child(), 0xFFFFFEu);
  EXPECT_EQ(inner.parent(), 0x123456u);
  EXPECT_EQ(inner.parent_mask(), 0x3Cu);
  for (uint32_t c = 0; c < 8; ++c) {
    EXPECT_EQ(inner.first_child(c), 0xFFFFFEu + ((0xA5u >> c) & 1u)) << c;
    // Node k is first iff bit c of the parent's mask equals k's parity.
    for (uint32_t k : {10u, 11u})
      EXPECT_EQ(inner.is_first(k, c), ((0x3Cu >> c) & 1u) == (k & 1u)) << k << " " << c;
  }
  // Leaf: leaf bit, count in bits 23..30, first reference in bits 0..22.
  const RayCodeSibNode leaf{{}, 0x80000000u | (255u << 23) | (kRayCodeSibMaxRefs - 1), 7u};
  EXPECT_TRUE(leaf.is_leaf());
  EXPECT_EQ(leaf.count(), 255u);
  EXPECT_EQ(leaf.first_ref(), kRayCodeSibMaxRefs - 1);
  // The root's link: no parent, a second child for every octant.
  const RayCodeSibNode root{{}, 0, kRayCodeSibRootLink};
  EXPECT_EQ(root.parent(), kRayCodeSibNoParent);
  for (uint32_t c = 0; c < 8; ++c) EXPECT_FALSE(root.is_first(0, c));
}

// --- the conversion --------------------------------------------------------------------------

TEST(RayCodeSibLayout, IsTheGeoLayoutWithParentMasksOnEveryBuilder) {
  for (const auto& ns : test::adversarial_scenes()) {
    for (Builder b : {Builder::Sah, Builder::Median, Builder::Sbvh}) {
      const Accel acc = build_accel(ns.scene, b);  // converts and validates every layout
      const std::string ctx = ns.name + "/" + std::string(builder_id(b));
      const SibLayout sib = sib_layout(acc.tree);
      const GeoLayout geo = geo_layout(acc.tree);
      ASSERT_EQ(acc.nodes<Layout::RaycodeSib>().size(), acc.nodes<Layout::RaycodeGeo>().size())
          << ctx;
      ASSERT_EQ(sib.nodes.size(), geo.nodes.size()) << ctx;
      EXPECT_TRUE(acc.layouts[Layout::RaycodeSib].unavailable.empty()) << ctx;
      EXPECT_EQ(acc.layout_bytes(Method::RaycodeSib), 32u * geo.nodes.size()) << ctx;
      EXPECT_EQ(sib.tree_node, geo.tree_node) << ctx;  // the same numbering
      if (sib.nodes.empty()) continue;
      EXPECT_EQ(sib.nodes[0].link, kRayCodeSibRootLink) << ctx;
      for (size_t k = 0; k < sib.nodes.size(); ++k) {
        const RayCodeSibNode& s = sib.nodes[k];
        const RayCodeNode& g = geo.nodes[k];
        ASSERT_EQ(s.is_leaf(), g.is_leaf()) << ctx << " node " << k;
        EXPECT_EQ(s.box.lo, g.box.lo);
        EXPECT_EQ(s.box.hi, g.box.hi);
        if (k == kPaddingNode && geo.tree_node[k] == kNoTreeNode) continue;
        if (s.is_leaf()) {
          EXPECT_EQ(s.first_ref(), g.first());
          EXPECT_EQ(s.count(), g.count());
        } else {
          EXPECT_EQ(s.mask(), g.mask()) << ctx << " node " << k;
          EXPECT_EQ(s.child(), g.first()) << ctx << " node " << k;
        }
        if (k == 0) continue;
        const uint32_t gp = raycode_parent(geo.nodes.data(), uint32_t(k));
        EXPECT_EQ(s.parent(), gp) << ctx << " node " << k;
        EXPECT_EQ(s.parent_mask(), geo.nodes[gp].mask()) << ctx << " node " << k;
        for (uint32_t c = 0; c < 8; ++c)
          EXPECT_EQ(s.is_first(uint32_t(k), c), geo.nodes[gp].first_child(c) == k);
      }
      EXPECT_NO_THROW(validate(sib.nodes, uint32_t(acc.ref_tris.size()))) << ctx;
    }
  }
}

TEST(RayCodeSibLayout, ValidateCatchesCorruption) {
  const Accel acc = build_accel(make_procedural_scene("soup", 2000), Builder::Sah);
  const uint32_t refs = uint32_t(acc.ref_tris.size());
  const NodeArray<RayCodeSibNode>& good = acc.nodes<Layout::RaycodeSib>();
  ASSERT_GT(good.size(), 8u);
  EXPECT_NO_THROW(validate(good, refs));
  const auto first_inner = uint32_t(std::find_if(good.begin() + kFirstPairIndex, good.end(),
                                                 [](const RayCodeSibNode& n) { return !n.is_leaf(); }) -
                                    good.begin());
  const auto first_leaf = uint32_t(std::find_if(good.begin() + kFirstPairIndex, good.end(),
                                                [](const RayCodeSibNode& n) { return n.is_leaf(); }) -
                                   good.begin());
  ASSERT_LT(first_inner, good.size());
  ASSERT_LT(first_leaf, good.size());
  auto expect_bad = [&](const NodeArray<RayCodeSibNode>& bad, const char* what) {
    EXPECT_THROW(validate(bad, refs), Error) << what;
  };
  for (uint32_t bit = 0; bit < 8; ++bit) {
    NodeArray<RayCodeSibNode> bad = good;
    bad[first_inner].index ^= 1u << (23 + bit);  // own mask
    expect_bad(bad, "own mask");
    bad = good;
    bad[first_leaf].link ^= 1u << (24 + bit);  // parent mask, held by a child
    expect_bad(bad, "parent mask");
  }
  for (uint32_t k : {2u, 3u, uint32_t(good.size() - 1)}) {
    NodeArray<RayCodeSibNode> bad = good;
    bad[k].link = (bad[k].link & 0xFF000000u) | ((bad[k].parent() + 1) % uint32_t(bad.size()));
    expect_bad(bad, "parent index");
  }
  {
    NodeArray<RayCodeSibNode> bad = good;
    bad[0].link = 0;  // the root with a parent mask and parent 0
    expect_bad(bad, "root link");
    bad = good;
    bad[first_leaf].index &= ~(0xFFu << 23);  // a leaf without references
    expect_bad(bad, "empty leaf");
    bad = good;
    bad[first_leaf].index = 0x80000000u | (255u << 23) | (refs - 1);
    expect_bad(bad, "leaf past the references");
    bad = good;
    bad[first_inner].index = (bad[first_inner].index & 0xFF800000u) | (first_inner >> 1);
    expect_bad(bad, "child before its parent");
  }
}

// --- the limits and the unavailable method -----------------------------------------------------

TEST(RayCodeSibLayout, LimitsAreCheckedWithAClearError) {
  EXPECT_EQ(raycode_sib_limit_problem(kRayCodeSibMaxNodes, kRayCodeSibMaxRefs, kMaxLeafRefs), "");
  EXPECT_EQ(raycode_sib_limit_problem(uint64_t(kRayCodeSibMaxNodes) + 1, 1, 1),
            "16777216 nodes exceed its limit of 16777215 by 1 (24-bit parent index)");
  EXPECT_EQ(raycode_sib_limit_problem(1, 9000000, 1),
            "9000000 references exceed its limit of 8388608 by 611392 (23-bit first reference)");
  EXPECT_NE(raycode_sib_limit_problem(1, 1, 256).find("255"), std::string::npos);
  // The limits hold at their edges: the last first reference, a full leaf count.
  EXPECT_EQ(kRayCodeSibMaxRefs, 8388608u);

  // A tree of 9,000,000 references (one small leaf using them; made by hand, no scene).
  BinaryTree big;
  big.refs.assign(9000000, 0);
  big.nodes.resize(1);
  big.nodes[0] = {{{0, 0, 0}, {1, 1, 1}}, {0, 0}, 0, 1, -1};
  try {
    make_raycode_sib_layout(big);
    ADD_FAILURE() << "9M references were accepted";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(),
                 "raycode-sib layout: 9000000 references exceed its limit of 8388608 by 611392 "
                 "(23-bit first reference)");
  }
  // What build_accel does: the layout is left empty with the reason, nothing throws.
  std::string why = "stale";
  EXPECT_TRUE(make_raycode_sib_layout(big, nullptr, &why).empty());
  EXPECT_EQ(why,
            "9000000 references exceed its limit of 8388608 by 611392 (23-bit first reference)");
  // The other layouts still take the tree.
  EXPECT_NO_THROW(make_raycode_layout(big, MaskPolicy::Geo));
  // A tree that fits clears the reason.
  EXPECT_FALSE(make_raycode_sib_layout(make_shape("balanced", 4), nullptr, &why).empty());
  EXPECT_EQ(why, "");
  // A 256-reference leaf is an error (every ray-code layout shares that limit).
  BinaryTree fat;
  fat.refs.assign(256, 0);
  fat.nodes.resize(1);
  fat.nodes[0] = {{{0, 0, 0}, {1, 1, 1}}, {0, 0}, 0, 256, -1};
  EXPECT_THROW(make_raycode_sib_layout(fat), Error);
}

TEST(RayCodeSibLayout, PastItsLimitsOnlyRaycodeSibIsUnavailable) {
  const Scene s = make_procedural_scene("soup", 500);
  Accel acc = build_accel(s, Builder::Sah);
  const std::vector<Ray> rays = test::test_rays(s, 200, 3);
  std::vector<Hit> hits(rays.size()), expect(rays.size());
  trace(acc, rays, expect, {.method = Method::StackDist, .threads = 1});
  // The accel as build_accel leaves it for a scene past raycode-sib's reference limit (the same
  // call, on a hand-made tree of 9M references).
  BinaryTree big;
  big.refs.assign(9000000, 0);
  big.nodes.resize(1);
  big.nodes[0] = {{{0, 0, 0}, {1, 1, 1}}, {0, 0}, 0, 1, -1};
  acc.nodes<Layout::RaycodeSib>() =
      make_raycode_sib_layout(big, nullptr, &acc.layouts[Layout::RaycodeSib].unavailable);
  ASSERT_TRUE(acc.nodes<Layout::RaycodeSib>().empty());
  try {
    check_method(acc, Method::RaycodeSib);
    ADD_FAILURE() << "raycode-sib reported available";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(),
                 "method 'raycode-sib' is unavailable: 9000000 references exceed its "
                 "limit of 8388608 by 611392 (23-bit first reference)");
  }
  EXPECT_THROW(trace(acc, rays, hits, {.method = Method::RaycodeSib, .threads = 1}), Error);
  EXPECT_EQ(acc.layout_nodes(Method::RaycodeSib), 0u);
  // Every other method is untouched.
  for (Method m : methods_on(Device::Cpu)) {
    if (m == Method::RaycodeSib) continue;
    EXPECT_NO_THROW(check_method(acc, m)) << method_id(m);
  }
  trace(acc, rays, hits, {.method = Method::RaycodeGeo, .threads = 1});
  for (size_t i = 0; i < rays.size(); ++i) EXPECT_EQ(hits[i].t, expect[i].t) << i;
}

// --- the same boxes as raycode-geo -------------------------------------------------------------

TEST(RayCodeSibTraversal, RaycodeGeoAndRaycodeSibTestTheSameBoxes) {
  size_t rays_checked = 0;
  for (const auto& ns : test::adversarial_scenes()) {
    const std::vector<Ray> rays = test::test_rays(ns.scene, 1500, 21);
    for (Builder b : {Builder::Sah, Builder::Median, Builder::Sbvh}) {
      const Accel acc = build_accel(ns.scene, b);
      const TraceViews v = make_trace_views(acc);
      const size_t n = acc.nodes<Layout::RaycodeGeo>().size();
      const std::string ctx = ns.name + "/" + std::string(builder_id(b));
      for (size_t i = 0; i < rays.size(); ++i) {
        Hit hg, hs;
        RayCounters cg, cs;
        // Same placement, so the same node numbering: the sequences compare directly.
        const auto g = tested_boxes<Method::RaycodeGeo, ClosestHit>(v, rays[i], n, hg, cg);
        const auto s = tested_boxes<Method::RaycodeSib, ClosestHit>(v, rays[i], n, hs, cs);
        ASSERT_EQ(g, s) << ctx << " ray " << i;
        EXPECT_EQ(hg.t, hs.t);
        EXPECT_EQ(hg.prim, hs.prim);
        EXPECT_EQ(cg.tri_tests, cs.tri_tests);
        EXPECT_EQ(cg.parent_steps, cs.parent_steps) << ctx << " ray " << i;
        // Never more fetches than geo; every fetch beyond the box tests is a climb.
        EXPECT_LE(cs.node_visits, cg.node_visits);
        EXPECT_GE(cs.node_visits, cs.box_tests);
        EXPECT_LE(cs.node_visits, cs.box_tests + cs.parent_steps);
        const auto ga = tested_boxes<Method::RaycodeGeo, AnyHit>(v, rays[i], n, hg, cg);
        const auto sa = tested_boxes<Method::RaycodeSib, AnyHit>(v, rays[i], n, hs, cs);
        ASSERT_EQ(ga, sa) << ctx << " any, ray " << i;
        EXPECT_EQ(hg.t, hs.t);
        EXPECT_EQ(cg.parent_steps, cs.parent_steps);
        ++rays_checked;
      }
    }
  }
  EXPECT_GT(rays_checked, 40000u);
}

// --- bounded loops -------------------------------------------------------------------------------

TEST(RayCodeSibTraversal, LoopsAreBoundedOnAdversarialTrees) {
  for (const std::string shape : {"caterpillar", "balanced", "random"}) {
    for (uint32_t size : {1u, 2u, 3u, 65u, 1000u}) {
      for (bool nested : {false, true}) {
        BinaryTree t = make_shape(shape, size);
        if (nested) t = nested_boxes(t, size);
        validate(t, 1);
        const uint32_t n = uint32_t(t.nodes.size());
        const SibLayout sib = sib_layout(t);
        const GeoLayout geo = geo_layout(t);
        validate(sib.nodes, 1);
        const std::string ctx = shape + " " + std::to_string(size) + (nested ? " nested" : "");
        for (const Ray& r : octant_rays()) {
          const BoxRay br = make_box_ray(r);
          float tmax = INFINITY;
          Counters<Counting> s, g;
          traverse_raycode_sib<ClosestHit>(Accel::view(sib.nodes), br, 0.f, tmax, NoHit{}, s);
          traverse_raycode<ClosestHit>(Accel::view(geo.nodes), br, 0.f, tmax, NoHit{}, g);
          EXPECT_EQ(s.c.box_tests, g.c.box_tests) << ctx;
          EXPECT_EQ(s.c.parent_steps, g.c.parent_steps) << ctx;
          if (nested) continue;  // nested boxes: not every box is met
          // Each node once; climbs into every inner node; one extra fetch per inner second child.
          EXPECT_EQ(s.c.box_tests, n) << ctx;
          EXPECT_EQ(s.c.parent_steps, (n - 1) / 2) << ctx;
          EXPECT_EQ(s.c.node_visits, n + second_inner_children(geo.nodes, br.code)) << ctx;
          EXPECT_LE(s.c.node_visits, 2 * n - 1) << ctx;
        }
      }
    }
  }
}

TEST(RayCodeSibTraversal, CorruptedTreesTerminate) {
  const BinaryTree t = nested_boxes(make_shape("balanced", 64), 5);
  const SibLayout sib = sib_layout(t);
  const uint32_t n = uint32_t(sib.nodes.size());
  std::mt19937_64 rng(17);
  uint32_t caught = 0;
  for (int trial = 0; trial < 400; ++trial) {
    // A parent index moved to another node in range (cycles, the padding node and the root
    // included), a parent mask or an own mask changed, or all at once.
    NodeArray<RayCodeSibNode> bad = sib.nodes;
    const int kind = trial % 4;
    const uint32_t k = kFirstPairIndex + uint32_t(rng() % (n - kFirstPairIndex));
    if (kind == 0 || kind == 3) {
      const uint32_t p = uint32_t(rng() % n);
      if (p == bad[k].parent()) continue;
      bad[k].link = (bad[k].link & 0xFF000000u) | p;
    }
    if (kind == 1 || kind == 3) bad[k].link ^= uint32_t(1 + rng() % 255) << 24;
    if (kind == 2 || kind == 3) {
      const uint32_t j = uint32_t(rng() % n);
      if (!bad[j].is_leaf()) bad[j].index ^= uint32_t(1 + rng() % 255) << 23;
      else bad[0].link ^= uint32_t(1 + rng() % 255) << 24;  // the root's link
    }
    EXPECT_THROW(validate(bad, 1), Error) << "trial " << trial;
    for (const Ray& r : octant_rays()) {
      const BoxRay br = make_box_ray(r);
      float tmax = INFINITY;
      Counters<Counting> c;
      traverse_raycode_sib<ClosestHit>(Accel::view(bad), br, 0.f, tmax, NoHit{}, c);
      EXPECT_LE(c.c.node_visits, 2 * n + 2);
      EXPECT_LE(c.c.box_tests, 2 * n + 2);
    }
    ++caught;
  }
  EXPECT_GT(caught, 300u);
}

TEST(RayCodeSibTraversal, EmptyAndSingleLeafTrees) {
  float tmax = INFINITY;
  Counters<Counting> ctr;
  const BoxRay br = make_box_ray({{-1, 0.5f, 0.5f}, 0.f, {1, 0, 0}, INFINITY});
  traverse_raycode_sib<ClosestHit>(RayCodeSibView{}, br, 0.f, tmax, NoHit{}, ctr);
  EXPECT_EQ(ctr.c.node_visits, 0u);
  const SibLayout one = sib_layout(make_shape("balanced", 1));
  ASSERT_EQ(one.nodes.size(), 1u);
  traverse_raycode_sib<ClosestHit>(Accel::view(one.nodes), br, 0.f, tmax, NoHit{}, ctr);
  EXPECT_EQ(ctr.c.node_visits, 1u);
  EXPECT_EQ(ctr.c.box_tests, 1u);
  EXPECT_EQ(ctr.c.parent_steps, 0u);
}

// --- Sponza: the same hits as raycode-geo and stack-dist, and Embree's hit/miss ------------------

TEST(RayCodeSibTraversal, AgreesOnSponza) {
  const auto path = test::shared_scene("dabrovic_sponza.obj.gz");
  if (path.empty()) GTEST_SKIP() << "../shared/scenes/dabrovic_sponza.obj.gz is absent: skipped";
  const Scene scene = load_scene(path.string());
#if RAYCODE_HAVE_EMBREE
  const peer::EmbreeScene embree(scene);
#endif
  for (Builder b : {Builder::Sah, Builder::Sbvh}) {
    const Accel accel = build_accel(scene, b);
    RayGenOptions o;
    o.camera = test::sponza_camera();
    o.width = 320;
    o.height = 240;
    o.seed = 3;
    for (RayKind kind : {RayKind::Primary, RayKind::Diffuse, RayKind::Inside, RayKind::Shadow}) {
      o.kind = kind;
      const std::vector<Ray> rays = generate_rays(scene, accel, o);
      const HitMode mode = kind == RayKind::Shadow ? HitMode::Any : HitMode::Closest;
      const std::string ctx = std::string(builder_id(b)) + "/" + std::string(ray_kind_id(kind));
      std::vector<Hit> sib(rays.size()), geo(rays.size()), dist(rays.size());
      std::vector<RayCounters> cs, cg;
      trace(accel, rays, sib, {.method = Method::RaycodeSib, .mode = mode, .threads = 0}, &cs);
      trace(accel, rays, geo, {.method = Method::RaycodeGeo, .mode = mode, .threads = 0}, &cg);
      trace(accel, rays, dist, {.method = Method::StackDist, .mode = mode, .threads = 0});
      size_t differ_geo = 0, differ_dist = 0;
      uint64_t fetches = 0, boxes = 0;
      for (size_t i = 0; i < rays.size(); ++i) {
        // Same boxes in the same order: the very same hit record as raycode-geo.
        differ_geo += sib[i].t != geo[i].t || sib[i].prim != geo[i].prim ||
                      cs[i].box_tests != cg[i].box_tests;
        // Closest: the same t as stack-dist (tests/test_embree.cpp holds that to Embree);
        // any: the same occlusion.
        differ_dist += mode == HitMode::Closest ? sib[i].t != dist[i].t
                                                : sib[i].is_hit() != dist[i].is_hit();
        fetches += cs[i].node_visits;
        boxes += cs[i].box_tests;
      }
      EXPECT_EQ(differ_geo, 0u) << ctx;
      EXPECT_EQ(differ_dist, 0u) << ctx;
      // The target for the node: fetches <= 1.3 × box tests.
      EXPECT_LE(double(fetches), 1.3 * double(boxes)) << ctx;
#if RAYCODE_HAVE_EMBREE
      if (kind == RayKind::Primary || kind == RayKind::Diffuse) {  // as tests/test_embree.cpp
        std::vector<Hit> theirs(rays.size());
        embree.trace(rays, theirs, false, 0);
        size_t hit_miss = 0;
        for (size_t i = 0; i < rays.size(); ++i) hit_miss += sib[i].is_hit() != theirs[i].is_hit();
        EXPECT_EQ(hit_miss, 0u) << ctx;
      }
#endif
    }
  }
}
