// The point and all-hits queries (raycode/query.hpp, docs/queries.md) against brute force, on
// the adversarial scenes, every builder: closest points (every method; stack and trail the same
// answer), hit lists and hit counts over every all-hits method; the geometry of the closest
// point itself; bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "raycode/core/error.hpp"
#include "raycode/core/rng.hpp"
#include "raycode/geom/watertight.hpp"
#include "raycode/query.hpp"
#include "support.hpp"

namespace raycode {
namespace {

constexpr ClosestMethod kClosestMethods[] = {ClosestMethod::Stack, ClosestMethod::Trail,
                                             ClosestMethod::Wide4, ClosestMethod::Wide8};
constexpr Method kHitsMethods[] = {Method::StackDist, Method::Wide4Stack, Method::Wide8Stack};

// Query points: random in the scene's box grown by half its size, the vertices, the centroids
// and points just off them.
std::vector<Vec3f> test_points(const Scene& s, uint32_t count) {
  Box3f b = s.bounds();
  if (b.is_empty()) b = {{-1, -1, -1}, {1, 1, 1}};
  const Vec3f lo = b.lo - b.extent() * 0.5f, ext = b.extent() * 2.f;
  SplitMix64 rng(11);
  auto u = [&] { return float(rng.uniform()); };
  std::vector<Vec3f> pts;
  for (uint32_t i = 0; i < count; ++i) pts.push_back(lo + ext * Vec3f{u(), u(), u()});
  for (size_t i = 0; i < s.triangles.size() && pts.size() < 2 * count; i += 7) {
    const Triangle& t = s.triangles[i];
    pts.push_back(t.v0);
    pts.push_back(t.centroid());
    pts.push_back(t.centroid() + b.extent() * 1e-3f);
  }
  return pts;
}

// Every triangle, the same tie rule as the traversals (the smaller prim at equal distances).
ClosestPoint brute_closest(const Scene& s, Vec3f p) {
  ClosestPoint best;
  for (uint32_t i = 0; i < s.triangles.size(); ++i) {
    const TrianglePoint tp = closest_point_on_triangle(p, s.triangles[i]);
    const float d2 = distance_sq(tp.point, p);
    if (d2 < best.d2) best = {tp.point, i, tp.u, tp.v, d2};
  }
  return best;
}

std::vector<Hit> brute_all_hits(const Scene& s, const Ray& r) {
  std::vector<Hit> hits;
  if (ray_problem(r)) return hits;
  const WatertightRay wr = make_watertight_ray(r);
  for (uint32_t i = 0; i < s.triangles.size(); ++i) {
    const TriangleHit h = intersect_triangle(s.triangles[i], wr, r.tmin, r.tmax);
    if (h.hit) hits.push_back({h.t, i, h.u, h.v});
  }
  std::sort(hits.begin(), hits.end(), [](const Hit& a, const Hit& b) {
    return a.t < b.t || (a.t == b.t && a.prim < b.prim);
  });
  return hits;
}

struct Case {
  test::NamedScene named;
  Builder builder;
  Accel accel;
};

std::vector<Case> cases() {
  std::vector<Case> out;
  for (test::NamedScene& s : test::adversarial_scenes())
    for (Builder b : {Builder::Sah, Builder::Median, Builder::Sbvh}) {
      Accel a = build_accel(s.scene, b);
      out.push_back({s, b, std::move(a)});
    }
  return out;
}

TEST(Query, ClosestPointsAgreeWithBruteForEveryMethod) {
  for (const Case& c : cases()) {
    const Scene& s = c.named.scene;
    const std::vector<Vec3f> pts = test_points(s, 300);
    std::vector<ClosestPoint> want(pts.size());
    for (size_t i = 0; i < pts.size(); ++i) want[i] = brute_closest(s, pts[i]);
    std::vector<ClosestPoint> first;
    for (ClosestMethod m : kClosestMethods) {
      const std::string ctx =
          c.named.name + "/" + std::string(builder_id(c.builder)) + "/" + closest_method_id(m);
      std::vector<ClosestPoint> got(pts.size());
      std::vector<RayCounters> ctr;
      closest_points(c.accel, pts, got, {.method = m, .threads = 2}, &ctr);
      size_t bad = 0;
      for (size_t i = 0; i < pts.size() && bad < 5; ++i) {
        const ClosestPoint &g = got[i], &w = want[i];
        if (s.triangles.empty()) {
          bad += g.is_hit();
          EXPECT_FALSE(g.is_hit()) << ctx;
          continue;
        }
        // SAH boxes hold whole triangles: the answer is brute's bit for bit. An SBVH's clipped
        // boxes may cull a triangle within rounding of the best: the same distance then.
        const bool same = c.builder == Builder::Sbvh
                              ? std::abs(g.d2 - w.d2) <= 1e-5f * std::max(w.d2, 1e-30f)
                              : g.d2 == w.d2 && g.prim == w.prim && g.point == w.point;
        if (!same) {
          ++bad;
          ADD_FAILURE() << ctx << ": point " << i << " d2 " << g.d2 << " prim " << g.prim
                        << ", brute d2 " << w.d2 << " prim " << w.prim;
        }
        EXPECT_GT(ctr[i].node_visits, 0u) << ctx;
        // Each reference at most once (the wide leaves may share a block: not bounded so).
        if (m == ClosestMethod::Stack || m == ClosestMethod::Trail) {
          EXPECT_LE(ctr[i].tri_tests, c.accel.ref_tris.size()) << ctx;
        }
      }
      // closest-trail walks closest-stack's order: the same answer, whatever the ties.
      if (m == ClosestMethod::Stack) {
        first = got;
      } else if (m == ClosestMethod::Trail) {
        for (size_t i = 0; i < pts.size(); ++i) {
          ASSERT_EQ(got[i].prim, first[i].prim) << ctx << ": point " << i;
          ASSERT_EQ(got[i].d2, first[i].d2) << ctx << ": point " << i;
        }
      }
    }
  }
}

// A batch large enough to be answered in Morton order gives each point the answer it gets alone
// (and NaN points in it stay misses).
TEST(Query, LargeBatchesAnswerEachPointAsAlone) {
  const Scene s = make_procedural_scene("spheres", 2000);
  const Accel a = build_accel(s, Builder::Sah);
  std::vector<Vec3f> pts = test_points(s, 6000);
  pts[17] = Vec3f{NAN, 0.f, 0.f};
  for (ClosestMethod m : kClosestMethods) {
    std::vector<ClosestPoint> batch(pts.size());
    closest_points(a, pts, batch, {.method = m, .threads = 2});
    for (size_t i = 0; i < pts.size(); i += 13) {
      ClosestPoint alone;
      closest_points(a, {&pts[i], 1}, {&alone, 1}, {.method = m, .threads = 1});
      ASSERT_EQ(batch[i].prim, alone.prim) << i;
      ASSERT_EQ(batch[i].d2, alone.d2) << i;
    }
    EXPECT_FALSE(batch[17].is_hit());
    EXPECT_EQ(brute_closest(s, pts[5000]).d2, batch[5000].d2);
  }
}

TEST(Query, ClosestPointLiesOnTheTriangleAndBeatsSamples) {
  SplitMix64 rng(5);
  auto u = [&] { return float(rng.uniform()) * 2.f - 1.f; };
  for (int k = 0; k < 2000; ++k) {
    Triangle t{{u(), u(), u()}, {u(), u(), u()}, {u(), u(), u()}};
    if (k % 10 == 0) t.v2 = t.v0 + (t.v1 - t.v0) * 0.5f;  // degenerate: a segment
    if (k % 25 == 0) t.v1 = t.v2 = t.v0;                  // degenerate: a point
    const Vec3f p{2.f * u(), 2.f * u(), 2.f * u()};
    const TrianglePoint tp = closest_point_on_triangle(p, t);
    EXPECT_GE(tp.u, 0.f);
    EXPECT_GE(tp.v, 0.f);
    EXPECT_LE(tp.u + tp.v, 1.f + 1e-6f);
    const Vec3f rebuilt = t.v0 + (t.v1 - t.v0) * tp.u + (t.v2 - t.v0) * tp.v;
    EXPECT_LT(length(rebuilt - tp.point), 1e-5f) << k;
    const float d = length(tp.point - p);
    for (int i = 0; i <= 20; ++i)
      for (int j = 0; i + j <= 20; ++j) {
        const Vec3f q = t.v0 + (t.v1 - t.v0) * (i / 20.f) + (t.v2 - t.v0) * (j / 20.f);
        ASSERT_LE(d, length(q - p) + 1e-5f) << k;
      }
  }
}

TEST(Query, HitListsAndCountsAgreeWithBruteForEveryMethod) {
  for (const Case& c : cases()) {
    const Scene& s = c.named.scene;
    const std::vector<Ray> rays = test::test_rays(s, 200);
    for (Method m : kHitsMethods) {
      const std::string ctx =
          c.named.name + "/" + std::string(builder_id(c.builder)) + "/" + std::string(method_id(m));
      const HitList got = list_hits(c.accel, rays, {.method = m, .threads = 2});
      std::vector<uint32_t> counts(rays.size());
      count_hits(c.accel, rays, counts, {.method = m, .threads = 2});
      ASSERT_EQ(got.counts.size(), rays.size()) << ctx;
      size_t at = 0, bad = 0;
      for (size_t i = 0; i < rays.size() && bad < 5; ++i) {
        const std::vector<Hit> want = brute_all_hits(s, rays[i]);
        EXPECT_EQ(counts[i], want.size()) << ctx << ": ray " << i;
        if (got.counts[i] != want.size()) {
          ++bad;
          ADD_FAILURE() << ctx << ": ray " << i << " " << got.counts[i] << " hits, brute "
                        << want.size();
          break;
        }
        for (const Hit& w : want) {
          const Hit& g = got.hits[at++];
          if (g.prim != w.prim || g.t != w.t || g.u != w.u || g.v != w.v) {
            ++bad;
            ADD_FAILURE() << ctx << ": ray " << i << " hit prim " << g.prim << " t " << g.t
                          << ", brute prim " << w.prim << " t " << w.t;
          }
        }
      }
      if (bad == 0) {
        EXPECT_EQ(at, got.hits.size()) << ctx;
      }
    }
  }
}

// The table of docs/queries.md: ids, layouts and the state bytes the headers derive.
TEST(Query, ClosestMethodTableAsDocumented) {
  struct Row {
    ClosestMethod m;
    const char* id;
    Layout layout;
    uint32_t bytes;
  };
  const Row rows[] = {{ClosestMethod::Stack, "closest-stack", Layout::Bvh32, 516},
                      {ClosestMethod::Trail, "closest-trail", Layout::RaycodeGeo, 20},
                      {ClosestMethod::Wide4, "closest-wide4", Layout::Wide4, 1540},
                      {ClosestMethod::Wide8, "closest-wide8", Layout::Wide8, 3588}};
  ASSERT_EQ(std::size(rows), kClosestMethodCount);
  for (const Row& r : rows) {
    EXPECT_EQ(std::string(closest_method_id(r.m)), r.id);
    EXPECT_EQ(parse_closest_method(r.id), r.m);
    EXPECT_EQ(closest_layout(r.m), r.layout) << r.id;
    EXPECT_EQ(closest_state_bytes(r.m), r.bytes) << r.id;
  }
}

TEST(Query, BadPointsAreNamedAndMissed) {
  const std::vector<Vec3f> pts{{0, 0, 0}, {NAN, 0, 0}, {0, INFINITY, 0}, {0, 0, 1e30f}};
  try {
    check_points(pts);
    FAIL() << "NaN point accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("point 1: is NaN or infinite"), std::string::npos);
  }
  Scene one{"one", {{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}}, {}, {}};
  const Accel a = build_accel(one, Builder::Sah);
  std::vector<ClosestPoint> out(pts.size());
  closest_points(a, pts, out, {});
  EXPECT_TRUE(out[0].is_hit());
  EXPECT_EQ(out[0].d2, 0.f);
  for (size_t i = 1; i < pts.size(); ++i) EXPECT_FALSE(out[i].is_hit()) << i;
}

TEST(Query, MissingLayoutsAndUnknownMethodsAreErrors) {
  Scene one{"one", {{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}}, {}, {}};
  const Accel wide_only = build_accel(one, Builder::Sah, {.methods = {Method::Wide8Stack}});
  std::vector<Vec3f> pts{{0, 0, 1}};
  std::vector<ClosestPoint> out(1);
  EXPECT_THROW(closest_points(wide_only, pts, out, {.method = ClosestMethod::Trail}), Error);
  EXPECT_EQ(choose_hits_method(wide_only), Method::Wide8Stack);
  const std::vector<Ray> rays{{{0.2f, 0.2f, 1}, 0, {0, 0, -1}, INFINITY}};
  std::vector<uint32_t> counts(1);
  count_hits(wide_only, rays, counts, {.method = Method::Wide8Stack});
  EXPECT_EQ(counts[0], 1u);
  EXPECT_THROW(count_hits(wide_only, rays, counts, {.method = Method::StackDist}), Error);
  EXPECT_THROW(list_hits(wide_only, rays, {.method = Method::DistTrail}), Error);
  EXPECT_THROW(parse_closest_method("closest-nope"), Error);
  EXPECT_EQ(parse_closest_method("closest-trail"), ClosestMethod::Trail);
  const Accel trail_only = build_accel(one, Builder::Sah, {.methods = {Method::DistTrail}});
  EXPECT_EQ(choose_closest_method(trail_only), ClosestMethod::Trail);
}

}  // namespace
}  // namespace raycode
