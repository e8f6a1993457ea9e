// The stackless layouts (skip, ray-code): the worked example of docs/raycode-method.md, the
// masks, the conversions and their limits, and validate() on corrupted layouts. (The traversals
// against each other are tests/test_stackless_traversal.cpp; every method × builder against brute
// is tests/test_traversal.cpp.)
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


// --- the node and the masks ------------------------------------------------------------------

TEST(RayCodeNode, IsThirtyTwoBytesLikeTheStandardNode) {
  EXPECT_EQ(sizeof(RayCodeNode), 32u);
  EXPECT_EQ(sizeof(RayCodeNode), sizeof(Bvh32Node));
  EXPECT_EQ(sizeof(SkipNode), 32u);
  EXPECT_EQ(offsetof(RayCodeNode, index), 24u);
  EXPECT_EQ(offsetof(RayCodeNode, link), 28u);
}

TEST(RayCodeNode, ParentIndexSplitAcrossThePairRoundTripsPast24Bits) {
  // A pair (nodes 2, 3) with masks / counts in bits 24..31 that the parent must not touch.
  NodeArray<RayCodeNode> nodes(4);
  nodes[2].link = 0xA5000000u;
  nodes[3].link = 0x3C000000u;
  for (uint32_t p : {0u, 1u, 0x00FFFFFEu, 0x00FFFFFFu, 0x01000000u, 24'100'000u, 0x12345678u,
                     kRayCodeMaxNodes - 1, kRayCodeNoParent}) {
    set_raycode_parent(nodes.data(), 3, p);
    EXPECT_EQ(raycode_parent(nodes.data(), 2), p);
    EXPECT_EQ(raycode_parent(nodes.data(), 3), p);
    // The documented bits: the even node holds bits 0..23, the odd one bits 24..31.
    EXPECT_EQ(nodes[2].parent_half(), p & 0x00FFFFFFu);
    EXPECT_EQ(nodes[3].parent_half(), p >> 24);
    EXPECT_EQ(nodes[2].mask(), 0xA5u);
    EXPECT_EQ(nodes[3].count(), 0x3Cu);
  }
  // Past 2^24 nodes fits the node now; past its 31-bit child index is a message with the excess.
  EXPECT_NO_THROW(check_raycode_limits(24'100'000, 16'000'000, kMaxLeafRefs));
  try {
    check_raycode_limits(uint64_t(kRayCodeMaxNodes) + 5, 1, 1);
    ADD_FAILURE() << "past the node limit was accepted";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(),
                 "ray-code layout: 2147483652 nodes exceed the limit of 2147483647 by 5 "
                 "(31-bit child index)");
  }
}

TEST(RayCodeMask, SeedTablesFromSplitAxis) {
  EXPECT_EQ(raycode_axis_mask(0), 0xAAu);
  EXPECT_EQ(raycode_axis_mask(1), 0xCCu);
  EXPECT_EQ(raycode_axis_mask(2), 0xF0u);
  // Bit c of the table for axis a is set exactly when octant c is negative along a.
  for (uint32_t a = 0; a < 3; ++a)
    for (uint32_t c = 0; c < 8; ++c) {
      Vec3f d{(c & 1) ? -1.f : 1.f, (c & 2) ? -1.f : 1.f, (c & 4) ? -1.f : 1.f};
      EXPECT_EQ(ray_code(d), c);
      EXPECT_EQ((raycode_axis_mask(a) >> c) & 1u, d[int(a)] < 0.f ? 1u : 0u);
    }
}

TEST(RayCodeMask, SeedExampleSplitXDirectionMinusPlusMinusSwaps) {
  // The example of docs/raycode-method.md: split along X, (d_x, d_y, d_z) = (−, +, −) → c = 5,
  // s = 0xAA & 2^5 ≠ 0.
  const uint32_t c = ray_code({-1.f, 1.f, -1.f});
  EXPECT_EQ(c, 5u);
  EXPECT_EQ(raycode_axis_mask(0) & (1u << c), 32u);
  // On a converted tree: the root split along X; the ray visits child 1 (upper x) first.
  BinaryTree t;
  t.refs = {0, 1};
  t.nodes.resize(3);
  t.nodes[0] = {{{0, 0, 0}, {2, 1, 1}}, {1, 2}, 0, 0, 0};
  t.nodes[1] = {{{0, 0, 0}, {1, 1, 1}}, {0, 0}, 0, 1, -1};
  t.nodes[2] = {{{1, 0, 0}, {2, 1, 1}}, {0, 0}, 1, 1, -1};
  const RayCodeLayout lay = raycode_layout(t, MaskPolicy::Axis);
  ASSERT_EQ(lay.nodes.size(), 4u);  // root, the padding node, the pair
  EXPECT_EQ(lay.nodes[0].mask(), 0xAAu);
  EXPECT_EQ(lay.nodes[0].first_child(c), lay.nodes[0].first() + 1);
  EXPECT_EQ(lay.tree_node[lay.nodes[0].first_child(c)], 2u);
  // The traversal agrees: root, then tree node 2, then tree node 1.
  std::vector<uint32_t> seq(8);
  Counters<Recording> ctr;
  ctr.tested = seq.data();
  ctr.capacity = 8;
  float tmax = INFINITY;
  const Ray r{{3.f, 0.25f, 0.75f}, 0.f, {-1.f, 0.25f, -0.25f}, INFINITY};
  traverse_raycode<ClosestHit>(Accel::view(lay.nodes), make_box_ray(r), 0.f, tmax, NoHit{}, ctr);
  ASSERT_EQ(ctr.size, 3u);
  EXPECT_EQ(lay.tree_node[seq[0]], 0u);
  EXPECT_EQ(lay.tree_node[seq[1]], 2u);
  EXPECT_EQ(lay.tree_node[seq[2]], 1u);
}

TEST(RayCodeMask, GeoAgreesWithAxisForWellSeparatedChildren) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  for (uint32_t a = 0; a < 3; ++a)
    for (int i = 0; i < 200; ++i) {
      // Child 1 lies on the upper side along a, offset by more than the other two components.
      Vec3f off{u(rng), u(rng), u(rng)};
      off[int(a)] = 2.1f + std::fabs(u(rng));
      const Vec3f lo{u(rng), u(rng), u(rng)};
      const Box3f b0{lo, lo + Vec3f{1.f}};
      const Box3f b1{lo + off, lo + off + Vec3f{1.f}};
      EXPECT_EQ(raycode_geo_mask(b0, b1), raycode_axis_mask(a)) << "axis " << a;
    }
  // Ties keep the stored order; the diagonal octants of a pure diagonal offset are decided.
  const Box3f unit{{0, 0, 0}, {1, 1, 1}};
  EXPECT_EQ(raycode_geo_mask(unit, unit), 0u);
  // On real trees: every inner node whose children are well separated along the split axis
  // gets the axis mask from the geo policy too.
  const Scene s = make_procedural_scene("soup", 3000);
  for (Builder b : {Builder::Sah, Builder::Median}) {
    const Accel acc = build_accel(s, b);
    const RayCodeLayout geo = raycode_layout(acc.tree, MaskPolicy::Geo);
    uint32_t separated = 0;
    for (size_t k = 0; k < geo.nodes.size(); ++k) {
      if (geo.tree_node[k] == kNoTreeNode) continue;  // the padding node
      const BinaryNode& n = acc.tree.nodes[geo.tree_node[k]];
      if (n.is_leaf()) continue;
      const Vec3f d = acc.tree.nodes[n.child[1]].box.center() - acc.tree.nodes[n.child[0]].box.center();
      const int a = n.split_axis;
      const float other = std::fabs(d[(a + 1) % 3]) + std::fabs(d[(a + 2) % 3]);
      if (d[a] > other) {
        ++separated;
        EXPECT_EQ(geo.nodes[k].mask(), raycode_axis_mask(uint32_t(a))) << "node " << k;
      }
    }
    EXPECT_GT(separated, geo.nodes.size() / 8) << builder_id(b);
  }
}

// --- conversions -----------------------------------------------------------------------------

TEST(StacklessLayouts, ConversionsKeepTheTreeOnEveryBuilder) {
  for (const auto& ns : test::adversarial_scenes()) {
    for (Builder b : {Builder::Sah, Builder::Median, Builder::Sbvh}) {
      const Accel acc = build_accel(ns.scene, b);  // converts and validates every layout
      const std::string ctx = ns.name + "/" + std::string(builder_id(b));
      const size_t n = acc.tree.nodes.size();
      const size_t padded = n > 1 ? n + 1 : n;  // the ray-code layout's padding node
      ASSERT_EQ(acc.nodes<Layout::SkipFixed>().size(), n) << ctx;
      ASSERT_EQ(acc.nodes<Layout::RaycodeGeo>().size(), padded) << ctx;
      EXPECT_EQ(acc.layout_nodes(Method::RaycodeAxis), padded) << ctx;
      EXPECT_EQ(acc.layout_nodes(Method::Hapala), padded) << ctx;
      EXPECT_EQ(acc.layout_nodes(Method::SkipRandom), n) << ctx;
      EXPECT_EQ(acc.layout_bytes(Method::RaycodeGeo), 32u * padded) << ctx;
      const SkipLayout skip = skip_layout(acc.tree, SkipOrder::Fixed);
      const RayCodeLayout rc = raycode_layout(acc.tree, MaskPolicy::Axis);
      if (n > 1) {
        EXPECT_EQ(rc.tree_node[kPaddingNode], kNoTreeNode) << ctx;
        EXPECT_EQ(raycode_parent(rc.nodes.data(), kPaddingNode), kRayCodeNoParent) << ctx;
        EXPECT_EQ(rc.nodes[kPaddingNode].count(), 0u) << ctx;
      }
      // Both mappings are permutations of the tree's nodes (besides the padding node).
      for (const auto* map : {&skip.tree_node, &rc.tree_node}) {
        std::vector<uint32_t> sorted = *map;
        std::erase(sorted, kNoTreeNode);
        std::sort(sorted.begin(), sorted.end());
        std::vector<uint32_t> iota(n);
        std::iota(iota.begin(), iota.end(), 0u);
        EXPECT_EQ(sorted, iota) << ctx;
      }
      for (uint32_t k = 0; k < padded; ++k) {
        if (k < n) {
          const BinaryNode& t = acc.tree.nodes[skip.tree_node[k]];
          if (t.is_leaf()) {
            EXPECT_EQ(skip.nodes[k].index, t.first_ref);
            EXPECT_EQ(skip.nodes[k].count, t.ref_count);
          } else {
            // Fixed order: child[0], the lower side of the split, is the next node.
            EXPECT_EQ(skip.tree_node[k + 1], t.child[0]) << ctx;
          }
        }
        if (rc.tree_node[k] == kNoTreeNode) continue;
        const BinaryNode& r = acc.tree.nodes[rc.tree_node[k]];
        const RayCodeNode& node = rc.nodes[k];
        EXPECT_EQ(node.is_leaf(), r.is_leaf());
        if (node.is_leaf()) {
          EXPECT_EQ(node.first(), r.first_ref);
          EXPECT_EQ(node.count(), r.ref_count);
        } else {
          EXPECT_EQ(node.mask(), raycode_axis_mask(uint32_t(r.split_axis))) << ctx;
          EXPECT_EQ(rc.tree_node[node.first()], r.child[0]) << ctx;
          EXPECT_EQ(rc.tree_node[node.first() + 1], r.child[1]) << ctx;
        }
      }
    }
  }
}

TEST(StacklessLayouts, SkipRandomIsASeededShuffle) {
  const Accel acc = build_accel(make_procedural_scene("soup", 4000), Builder::Sah);
  const SkipLayout a = skip_layout(acc.tree, SkipOrder::Random, 42);
  const SkipLayout b = skip_layout(acc.tree, SkipOrder::Random, 42);
  const SkipLayout c = skip_layout(acc.tree, SkipOrder::Random, 43);
  EXPECT_EQ(a.tree_node, b.tree_node);
  EXPECT_NE(a.tree_node, c.tree_node);
  validate(a.nodes, uint32_t(acc.tree.refs.size()));
  uint32_t inner = 0, swapped = 0;
  for (size_t k = 0; k + 1 < a.nodes.size(); ++k) {
    if (a.nodes[k].is_leaf()) continue;
    ++inner;
    swapped += a.tree_node[k + 1] == acc.tree.nodes[a.tree_node[k]].child[1];
  }
  // About half of the nodes have child 1 first (a fair coin: 5 sigma around one half).
  EXPECT_NEAR(double(swapped), inner / 2.0, 5.0 * std::sqrt(inner / 4.0));
}

TEST(StacklessLayouts, EmptyTreeGivesEmptyLayouts) {
  const BinaryTree empty;
  EXPECT_TRUE(make_skip_layout(empty, SkipOrder::Fixed).empty());
  EXPECT_TRUE(make_raycode_layout(empty, MaskPolicy::Geo).empty());
  float tmax = INFINITY;
  Counters<Counting> ctr;
  const BoxRay br = make_box_ray({{0, 0, 0}, 0.f, {1, 0, 0}, INFINITY});
  traverse_raycode<ClosestHit>(RayCodeView{}, br, 0.f, tmax, NoHit{}, ctr);
  traverse_hapala<ClosestHit>(RayCodeView{}, br, 0.f, tmax, NoHit{}, ctr);
  traverse_skip<ClosestHit>(SkipView{}, br, 0.f, tmax, NoHit{}, ctr);
  EXPECT_EQ(ctr.c.node_visits, 0u);
}

// --- limits and validate() -----------------------------------------------------------------

TEST(StacklessLayouts, OnlyTheLayoutsOfTheMethodsAskedForAreBuilt) {
  const Scene scene = make_procedural_scene("soup", 500);
  const Accel all = build_accel(scene, Builder::Sah);
  BuildOptions o;
  o.methods = {Method::DistTrail, Method::RaycodeTrail};  // both traverse the geo layout
  const Accel geo = build_accel(scene, Builder::Sah, o);
  EXPECT_EQ(geo.nodes<Layout::RaycodeGeo>().size(), all.nodes<Layout::RaycodeGeo>().size());
  EXPECT_TRUE(geo.nodes<Layout::Bvh32>().empty() && geo.nodes<Layout::SkipFixed>().empty() &&
              geo.nodes<Layout::SkipRandom>().empty());
  EXPECT_TRUE(geo.nodes<Layout::RaycodeAxis>().empty() && geo.nodes<Layout::RaycodeSib>().empty() &&
              geo.triangles.empty());
  EXPECT_EQ(geo.stats.nodes, all.stats.nodes);
  // The methods asked for trace as on the full accel; the others are unavailable, by name.
  const std::vector<Ray> rays = primary_rays(default_camera(scene.bounds()), 24, 16);
  std::vector<Hit> a(rays.size()), b(rays.size());
  uint32_t hits = 0;
  for (Method m : o.methods) {
    trace(all, rays, a, {.method = m});
    trace(geo, rays, b, {.method = m});
    for (size_t i = 0; i < rays.size(); ++i) {
      EXPECT_EQ(a[i].prim, b[i].prim) << method_id(m);
      hits += b[i].is_hit();
    }
  }
  EXPECT_GT(hits, 0u);
  for (Method m : {Method::StackDist, Method::SkipRandom, Method::Hapala, Method::RaycodeSib}) {
    try {
      trace(geo, rays, b, {.method = m});
      ADD_FAILURE() << method_id(m) << " traced without its layout";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("is unavailable: the accel was built without it"),
                std::string::npos)
          << e.what();
    }
  }
  EXPECT_THROW(trace(geo, rays, b, {.method = Method::Brute}), Error);
  EXPECT_THROW(oracle_counts(geo, rays, b), Error);
  // Brute alone keeps the load-order triangles and makes no layout.
  o.methods = {Method::Brute};
  const Accel brute = build_accel(scene, Builder::Sah, o);
  EXPECT_EQ(brute.triangles.size(), scene.triangles.size());
  EXPECT_TRUE(brute.nodes<Layout::Bvh32>().empty() && brute.nodes<Layout::RaycodeGeo>().empty());
  EXPECT_NO_THROW(trace(brute, rays, b, {.method = Method::Brute}));
}

TEST(StacklessLayouts, LimitsAreCheckedWithAClearError) {
  EXPECT_NO_THROW(check_raycode_limits(kRayCodeMaxNodes, kRayCodeMaxRefs, kMaxLeafRefs));
  EXPECT_THROW(check_raycode_limits(uint64_t(kRayCodeMaxNodes) + 1, 1, 1), Error);
  EXPECT_THROW(check_raycode_limits(1, uint64_t(kRayCodeMaxRefs) + 1, 1), Error);
  EXPECT_THROW(check_raycode_limits(1, 1, kMaxLeafRefs + 1), Error);
  BinaryTree t;
  t.refs.assign(256, 0);
  t.nodes.resize(1);
  t.nodes[0] = {{{0, 0, 0}, {1, 1, 1}}, {0, 0}, 0, 256, -1};
  try {
    make_raycode_layout(t, MaskPolicy::Geo);
    ADD_FAILURE() << "a 256-reference leaf was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("255"), std::string::npos) << e.what();
  }
  EXPECT_THROW(make_skip_layout(t, SkipOrder::Fixed), Error);
  // The axis policy needs a split axis; geo does not.
  BinaryTree noaxis = make_shape("balanced", 4);
  noaxis.nodes[0].split_axis = -1;
  EXPECT_THROW(make_raycode_layout(noaxis, MaskPolicy::Axis), Error);
  EXPECT_NO_THROW(make_raycode_layout(noaxis, MaskPolicy::Geo));
}

TEST(StacklessLayouts, ValidateCatchesCorruption) {
  const Accel acc = build_accel(make_procedural_scene("soup", 2000), Builder::Sah);
  const uint32_t refs = uint32_t(acc.ref_tris.size());
  const NodeArray<RayCodeNode>& good = acc.nodes<Layout::RaycodeAxis>();
  ASSERT_GT(good.size(), 8u);
  EXPECT_NO_THROW(validate(good, refs, MaskPolicy::Axis));
  EXPECT_NO_THROW(validate(acc.nodes<Layout::RaycodeGeo>(), refs, MaskPolicy::Geo));
  // A parent index that names another node.
  for (uint32_t k : {2u, 3u, uint32_t(good.size() - 1)}) {  // node 1 is the padding node
    NodeArray<RayCodeNode> bad = good;
    set_raycode_parent(bad.data(), k, (raycode_parent(bad.data(), k) + 1) % uint32_t(bad.size()));
    EXPECT_THROW(validate(bad, refs), Error) << "parent of node " << k;
  }
  {
    NodeArray<RayCodeNode> bad = good;
    set_raycode_parent(bad.data(), 0, 1u);  // the root with a parent
    EXPECT_THROW(validate(bad, refs), Error);
    bad = good;
    bad[3].link |= 0x00000100u;  // a parent bit past 32 in the high half
    EXPECT_THROW(validate(bad, refs), Error);
  }
  // A mask that no policy gives (one bit flipped), and a geo mask that is not the centroids'.
  const uint32_t inner = uint32_t(std::find_if(good.begin() + 1, good.end(), [](const RayCodeNode& n) {
                                    return !n.is_leaf();
                                  }) - good.begin());
  ASSERT_LT(inner, good.size());
  for (uint32_t bit : {0u, 3u, 7u}) {
    NodeArray<RayCodeNode> bad = good;
    bad[inner].link ^= 1u << (24 + bit);
    EXPECT_THROW(validate(bad, refs, MaskPolicy::Axis), Error) << "bit " << bit;
    NodeArray<RayCodeNode> badgeo = acc.nodes<Layout::RaycodeGeo>();
    badgeo[inner].link ^= 1u << (24 + bit);
    EXPECT_THROW(validate(badgeo, refs, MaskPolicy::Geo), Error) << "bit " << bit;
  }
  // A leaf whose count (the mask bits of a leaf) is zero or runs past the references.
  const uint32_t leaf = uint32_t(std::find_if(good.begin() + kFirstPairIndex, good.end(), [](const RayCodeNode& n) {
                                   return n.is_leaf();
                                 }) - good.begin());
  {
    NodeArray<RayCodeNode> bad = good;
    bad[leaf].link &= 0x00FFFFFFu;
    EXPECT_THROW(validate(bad, refs), Error);
    bad = good;
    bad[leaf].index = 0x80000000u | (refs - 1);
    bad[leaf].link |= 0xFF000000u;
    EXPECT_THROW(validate(bad, refs), Error);
  }
  // Skip layout: a skip index one off, a leaf turned into an inner node.
  const NodeArray<SkipNode>& skip = acc.nodes<Layout::SkipFixed>();
  EXPECT_NO_THROW(validate(skip, refs));
  for (int delta : {-1, 1}) {
    NodeArray<SkipNode> bad = skip;
    bad[0].index += delta;
    EXPECT_THROW(validate(bad, refs), Error);
    bad = skip;
    const auto it = std::find_if(bad.begin() + 1, bad.end(), [](const SkipNode& n) { return !n.is_leaf(); });
    it->index += delta;
    EXPECT_THROW(validate(bad, refs), Error);
  }
  {
    NodeArray<SkipNode> bad = skip;
    const auto it = std::find_if(bad.begin(), bad.end(), [](const SkipNode& n) { return n.is_leaf(); });
    it->count = 0;
    EXPECT_THROW(validate(bad, refs), Error);
  }
}

// --- the equivalence Hapala et al. claim ---------------------------------------------------
