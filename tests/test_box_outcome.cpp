// The split of box tests by outcome (BoxOutcome, docs/metrics.md): the classifier on hand-made
// cases, and for every method that the counters it keeps are the outcomes of the boxes it tested.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "raycode/accel.hpp"
#include "raycode/method.hpp"
#include "raycode/raygen.hpp"
#include "raycode/scene.hpp"
#include "raycode/stats.hpp"
#include "raycode/trace.hpp"
#include "raycode/traverse/recording.hpp"
#include "raycode/traverse/trace_ray.hpp"
#include "support.hpp"

namespace raycode {
namespace {

const Box3f kUnit{{0, 0, 0}, {1, 1, 1}};

BoxOutcome outcome(Vec3f org, Vec3f dir, float tmin, float tmax, const Box3f& box = kUnit) {
  return box_outcome(box, make_box_ray(Ray{org, tmin, dir, tmax}), tmin, tmax);
}

TEST(BoxOutcome, EachCaseOnTheUnitBox) {
  // Along +x through the middle: the box spans t ∈ [1, 2].
  const Vec3f o{-1.f, 0.5f, 0.5f}, x{1.f, 0.f, 0.f};
  EXPECT_EQ(outcome(o, x, 0.f, INFINITY), BoxOutcome::Entered);
  EXPECT_EQ(outcome(o, x, 1.5f, 1.6f), BoxOutcome::Entered);
  EXPECT_EQ(outcome(o, x, 0.f, 0.5f), BoxOutcome::Beyond);      // ends before the box
  EXPECT_EQ(outcome(o, x, 3.f, INFINITY), BoxOutcome::Behind);  // starts past it
  // The box behind the origin.
  EXPECT_EQ(outcome({2.f, 0.5f, 0.5f}, x, 0.f, INFINITY), BoxOutcome::Behind);
  // The line passes beside the box, in front of and behind the origin alike.
  EXPECT_EQ(outcome({-1.f, 5.f, 0.5f}, x, 0.f, INFINITY), BoxOutcome::Beside);
  EXPECT_EQ(outcome({2.f, 5.f, 0.5f}, x, 0.f, INFINITY), BoxOutcome::Beside);
  EXPECT_EQ(outcome({-1.f, -1.f, 0.5f}, {1.f, -1.f, 0.f}, 0.f, INFINITY), BoxOutcome::Beside);
  // An origin inside: entered whatever the direction.
  for (Vec3f d : {Vec3f{1, 0, 0}, Vec3f{-1, -1, 0}, Vec3f{0.3f, -0.2f, 0.9f}})
    EXPECT_EQ(outcome({0.5f, 0.5f, 0.5f}, d, 0.f, INFINITY), BoxOutcome::Entered);
  // A direction parallel to a slab: beside when outside that slab, else by t.
  EXPECT_EQ(outcome({-1.f, 2.f, 0.5f}, x, 0.f, INFINITY), BoxOutcome::Beside);
  EXPECT_EQ(outcome({-1.f, 1.f, 0.5f}, x, 0.f, INFINITY), BoxOutcome::Entered);  // on its face
  // Agrees with intersect_box on whether the segment meets the box, at any scale.
  for (float s : {1e-20f, 1e-3f, 1.f, 1e6f, 1e20f}) {
    const Box3f b{{0, 0, 0}, {s, s, s}};
    EXPECT_EQ(outcome({-s, 0.5f * s, 0.5f * s}, x, 0.f, INFINITY, b), BoxOutcome::Entered) << s;
    EXPECT_EQ(outcome({-s, 0.5f * s, 0.5f * s}, x, 0.f, 0.5f * s, b), BoxOutcome::Beyond) << s;
    EXPECT_EQ(outcome({2.f * s, 0.5f * s, 0.5f * s}, x, 0.f, INFINITY, b), BoxOutcome::Behind) << s;
  }
}

// The box of node k of the layout method M traverses.
template <Method M>
Box3f layout_box(const Accel& a, uint32_t k) {
  constexpr Layout l = layout_of(M);
  if constexpr (wide_width(M) != 0)
    return a.nodes<l>().at(k / 8).box(k % 8);  // the wide methods record node × 8 + slot
  else if constexpr (l != Layout::None && l != Layout::Aila64)
    return a.nodes<l>().at(k).box;
  else
    return Box3f{};  // brute has no nodes; gpu-stack-aila's hold two boxes (neither is asked)
}

struct Tally {
  uint64_t checked = 0, beside = 0, behind = 0, beyond = 0;
};

// For rays that miss every triangle (so tmax stays the ray's own throughout the traversal),
// recomputes the outcome of every box the method recorded and compares with its counters.
template <Method M>
void check_outcomes(const Accel& accel, const std::vector<Ray>& rays, const std::string& ctx,
                    Tally& tally) {
  const TraceViews v = make_trace_views(accel);
  std::vector<uint32_t> tested(8 * accel.nodes<Layout::Bvh32>().size() + 16);
  for (size_t i = 0; i < rays.size(); ++i) {
    Counters<Recording> ctr;
    ctr.tested = tested.data();
    ctr.capacity = static_cast<uint32_t>(tested.size());
    Hit hit;
    trace_ray<M, ClosestHit, Recording>(v, rays[i], i, hit, ctr);
    if (hit.is_hit()) continue;
    ASSERT_LE(ctr.size, ctr.capacity) << ctx;
    ASSERT_EQ(ctr.size, ctr.c.box_tests) << ctx << " ray " << i;
    const BoxRay br = make_box_ray(rays[i]);
    uint32_t n[4] = {0, 0, 0, 0};
    for (uint32_t j = 0; j < ctr.size; ++j)
      ++n[uint32_t(box_outcome(layout_box<M>(accel, tested[j]), br, rays[i].tmin, rays[i].tmax))];
    EXPECT_EQ(ctr.c.box_beside, n[uint32_t(BoxOutcome::Beside)]) << ctx << " ray " << i;
    EXPECT_EQ(ctr.c.box_behind, n[uint32_t(BoxOutcome::Behind)]) << ctx << " ray " << i;
    EXPECT_EQ(ctr.c.box_beyond, n[uint32_t(BoxOutcome::Beyond)]) << ctx << " ray " << i;
    EXPECT_EQ(ctr.c.box_entered(), n[uint32_t(BoxOutcome::Entered)]) << ctx << " ray " << i;
    ++tally.checked;
    tally.beside += ctr.c.box_beside;
    tally.behind += ctr.c.box_behind;
    tally.beyond += ctr.c.box_beyond;
  }
}

TEST(BoxOutcome, EveryMethodCountsTheOutcomesOfTheBoxesItTests) {
  const Scene scene = load_scene("proc:atrium:4000");
  const Accel accel = build_accel(scene, Builder::Sah);
  // Short rays from inside in every direction: many miss every triangle, and their tests end
  // in all four ways (behind the origin, beside, beyond the ray's end).
  RayGenOptions o;
  o.kind = RayKind::Inside;
  o.width = 400;
  o.height = 1;
  std::vector<Ray> rays = generate_rays(scene, accel, o);
  const float reach = 0.08f * length(scene.bounds().extent());
  for (Ray& r : rays) r.tmax = reach;
  for (Method m : methods_on(Device::Cpu)) {
    if (m == Method::Brute) continue;
    Tally t;
    dispatch_method(m, [&](auto tag) {
      check_outcomes<decltype(tag)::value>(accel, rays, std::string(method_id(m)), t);
    });
    EXPECT_GT(t.checked, 50u) << method_id(m);
    EXPECT_GT(t.beside, 0u) << method_id(m);
    EXPECT_GT(t.behind, 0u) << method_id(m);
    EXPECT_GT(t.beyond, 0u) << method_id(m);
  }
}

TEST(BoxOutcome, NothingIsBehindParallelRaysFromOutsideAndTheSplitSumsToTheTests) {
  // dir rays start on a plane outside the bounds, facing the scene: no box lies behind them.
  const Scene scene = load_scene("proc:spheres:3000");
  const Accel accel = build_accel(scene, Builder::Sah);
  RayGenOptions o;
  o.kind = RayKind::Dir;
  o.width = 40;
  o.height = 40;
  o.dir = {0.3f, -0.8f, 0.5f};
  const std::vector<Ray> rays = generate_rays(scene, accel, o);
  std::vector<Hit> hits(rays.size());
  for (Method m : methods_on(Device::Cpu)) {
    if (m == Method::Brute) continue;
    std::vector<RayCounters> c;
    trace(accel, rays, hits, {.method = m}, &c);
    uint64_t entered = 0;
    for (const RayCounters& r : c) {
      EXPECT_EQ(r.box_behind, 0u) << method_id(m);
      EXPECT_LE(uint64_t(r.box_beside) + r.box_behind + r.box_beyond, r.box_tests) << method_id(m);
      entered += r.box_entered();
    }
    EXPECT_GT(entered, 0u) << method_id(m);
    const CounterSummary s = summarize_counters(c);
    EXPECT_NEAR(s.box_entered + s.box_beside + s.box_behind + s.box_beyond, s.box_tests,
                1e-9 * s.box_tests)
        << method_id(m);
  }
}

}  // namespace
}  // namespace raycode
