// Hit distances against the exact distance (double-precision ray–plane distance to the hit
// triangle) and against Embree 3, on the scenes of ../shared/scenes and procedural scenes, for
// the primary, diffuse, inside and shadow sets (shadow rays traced for their closest hit):
// - every non-grazing hit is within one float rounding of the exact distance;
// - the share of hits off the exact distance by > 1e-6 relative is at most Embree's;
// - where a ray's t differs from Embree's by > 1e-4 relative outside grazing hits (|cos| < 1e-3),
//   the error is Embree's.
// Each set's figures are printed as one "precision:" line (scripts and the issue notes read them).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "raycode/core/error.hpp"
#include "raycode/core/rng.hpp"
#include "raycode/method.hpp"
#include "raycode/raygen.hpp"
#include "raycode/trace.hpp"
#include "support.hpp"
#if RAYCODE_HAVE_EMBREE
#include "peer/embree_peer.hpp"
#endif

using namespace raycode;

namespace {

// Full 640×480 sets in optimised builds; the sanitizer build (no NDEBUG) traces a quarter of
// the rays per axis, and fewer aimed rays, so that the suite stays within CI's time.
#ifdef NDEBUG
constexpr uint32_t kWidth = 640, kHeight = 480, kWatertightRays = 5000, kScaleRays = 1500;
#else
constexpr uint32_t kWidth = 160, kHeight = 120, kWatertightRays = 1000, kScaleRays = 300;
#endif

constexpr double kGrazingCos = 1e-3;
constexpr double kOffRelative = 1e-6;
constexpr double kEmbreeRelative = 1e-4;

struct Accuracy {
  size_t hits = 0, off = 0;  // hits, and hits off the exact distance by > kOffRelative
  double worst = 0.0;        // worst relative error over non-grazing hits
  size_t worst_index = 0;
};

double relative_error(const Scene& scene, const Ray& r, const Hit& h, bool* grazing) {
  const test::ExactPlaneT e = test::exact_plane_t(scene.triangles[h.prim], r);
  *grazing = !(e.cos_theta >= kGrazingCos);
  return std::fabs(double(h.t) - e.t) / std::fabs(e.t);
}

Accuracy accuracy(const Scene& scene, const std::vector<Ray>& rays, const std::vector<Hit>& hits) {
  Accuracy a;
  for (size_t i = 0; i < rays.size(); ++i) {
    if (!hits[i].is_hit()) continue;
    ++a.hits;
    bool grazing = false;
    const double err = relative_error(scene, rays[i], hits[i], &grazing);
    a.off += !(err <= kOffRelative);
    if (!grazing && !(err <= a.worst)) a.worst = err, a.worst_index = i;
  }
  return a;
}

struct PrecisionCase {
  const char* file;  // under ../shared/scenes, or a procedural spec
  bool sponza_camera;
};

class Precision : public ::testing::TestWithParam<PrecisionCase> {};

TEST_P(Precision, HitDistancesAreExact) {
  const PrecisionCase& c = GetParam();
  const bool procedural = std::string(c.file).starts_with("proc:");
  const std::string path = procedural ? std::string(c.file) : test::shared_scene(c.file).string();
  if (path.empty()) GTEST_SKIP() << "../shared/scenes/" << c.file << " is absent: skipped";
  const Scene scene = load_scene(path);
  const Accel accel = build_accel(scene, Builder::Sah);
#if RAYCODE_HAVE_EMBREE
  const peer::EmbreeScene embree(scene);
#endif
  RayGenOptions o;
  if (c.sponza_camera) o.camera = test::sponza_camera();
  o.width = kWidth;
  o.height = kHeight;
  o.seed = 5;
  for (RayKind kind : {RayKind::Primary, RayKind::Diffuse, RayKind::Inside, RayKind::Shadow}) {
    o.kind = kind;
    const std::string set = std::string(c.file) + " " + std::string(ray_kind_id(kind));
    const std::vector<Ray> rays = generate_rays(scene, accel, o);
    std::vector<Hit> ours(rays.size());
    trace(accel, rays, ours, {.method = Method::StackDist, .mode = HitMode::Closest});
    const Accuracy a = accuracy(scene, rays, ours);
    ASSERT_GT(a.hits, rays.size() / 100) << set;

    // One float rounding of the exact distance is 2^-24 relative; allow two.
    EXPECT_LE(a.worst, 0x1p-23) << set << ": ray " << a.worst_index << " t "
                                << ours[a.worst_index].t << " prim " << ours[a.worst_index].prim;
#if RAYCODE_HAVE_EMBREE
    std::vector<Hit> theirs(rays.size());
    embree.trace(rays, theirs, false, 0);
    const Accuracy e = accuracy(scene, rays, theirs);
    // Rays whose t differs from Embree's by > 1e-4 relative, outside grazing hits: each must be
    // Embree's rounding (raycode's t within one rounding of the exact distance to its triangle,
    // and that triangle no farther than Embree's); none may be raycode's.
    size_t differ = 0, differ_grazing = 0, embree_off = 0;
    for (size_t i = 0; i < rays.size(); ++i) {
      const Hit &h = ours[i], &g = theirs[i];
      if (!h.is_hit() || !g.is_hit()) continue;
      if (std::fabs(h.t - g.t) <= kEmbreeRelative * std::max(std::fabs(h.t), std::fabs(g.t)))
        continue;
      bool grazing_ours = false, grazing_theirs = false;
      const double err_ours = relative_error(scene, rays[i], h, &grazing_ours);
      relative_error(scene, rays[i], g, &grazing_theirs);
      if (grazing_ours || grazing_theirs) {
        ++differ_grazing;
        continue;
      }
      ++differ;
      const double exact_ours = test::exact_plane_t(scene.triangles[h.prim], rays[i]).t;
      const double exact_theirs = test::exact_plane_t(scene.triangles[g.prim], rays[i]).t;
      if (err_ours <= 0x1p-23 && exact_ours <= exact_theirs * (1 + 1e-6)) {
        ++embree_off;
        continue;
      }
      ADD_FAILURE() << set << " ray " << i << ": t " << h.t << " (prim " << h.prim << ", exact "
                    << exact_ours << ") vs Embree " << g.t << " (prim " << g.prim << ", exact "
                    << exact_theirs << ")";
    }
    std::printf(
        "precision: %s rays %zu | raycode hits %zu off>1e-6 %zu (%.5f%%) worst %.3g | "
        "embree hits %zu off>1e-6 %zu (%.5f%%) worst %.3g | differ>1e-4 %zu (Embree off %zu; "
        "grazing %zu)\n",
        set.c_str(), rays.size(), a.hits, a.off, 100.0 * a.off / a.hits, a.worst, e.hits, e.off,
        100.0 * e.off / std::max<size_t>(e.hits, 1), e.worst, differ, embree_off, differ_grazing);
    EXPECT_LE(a.off, e.off) << set << ": more hits off the exact distance than Embree";
#else
    std::printf(
        "precision: %s rays %zu | raycode hits %zu off>1e-6 %zu (%.5f%%) worst %.3g | "
        "embree absent\n",
        set.c_str(), rays.size(), a.hits, a.off, 100.0 * a.off / a.hits, a.worst);
#endif
  }
}

INSTANTIATE_TEST_SUITE_P(Scenes, Precision,
                         ::testing::Values(PrecisionCase{"dabrovic_sponza.obj.gz", true},
                                           PrecisionCase{"conference.obj.gz", false},
                                           PrecisionCase{"stanford_dragon_vrip.ply.gz", false},
                                           PrecisionCase{"stanford_bunny_bun_zipper.ply.gz", false},
                                           PrecisionCase{"proc:atrium", false},
                                           PrecisionCase{"proc:terrain", false}),
                         [](const auto& info) {
                           std::string n = info.param.file;
                           n = n.substr(0, n.find('.'));
                           std::replace(n.begin(), n.end(), ':', '_');
                           return n;
                         });

Scene scaled_scene(const Scene& base, float s) {
  Scene out = base;
  for (Triangle& t : out.triangles) t = {t.v0 * s, t.v1 * s, t.v2 * s};
  return out;
}

std::vector<Ray> scaled_rays(const std::vector<Ray>& rays, float s) {
  std::vector<Ray> out = rays;
  for (Ray& r : out) r.org = r.org * s, r.tmin *= s, r.tmax *= s;
  return out;
}

// Rays from random points around the scene towards the centroids of random triangles: each hits
// its triangle or a nearer one, far from any edge, so the same triangle at every scale.
std::vector<Ray> centroid_rays(const Scene& scene, uint32_t count) {
  const Box3f b = scene.bounds();
  const Vec3f c = b.center(), e = b.extent();
  Pcg32 rng(11, 3);
  std::vector<Ray> rays(count);
  for (Ray& r : rays) {
    const Triangle& t = scene.triangles[rng.next() % scene.triangles.size()];
    const Vec3f o =
        c + Vec3f{rng.uniform() - 0.5f, rng.uniform() - 0.5f, rng.uniform() - 0.5f} * e * 2.f;
    r.org = o;
    r.dir = t.centroid() - o;
  }
  return rays;
}

// Scenes from 1e-15 to 1e15: power-of-two scales are exact in float, so every method's hits
// are the unscaled hits, t times the scale, bit for bit; decimal scales round the vertices, so
// there the hits are those of brute with t within one rounding of the exact distance, on the
// same triangles as unscaled.
TEST(Precision, HitsAreRightAtEveryScale) {
  const Scene base = make_procedural_scene("spheres", 4000);
  const Accel base_accel = build_accel(base, Builder::Sah);
  std::vector<Ray> rays = test::test_rays(base, kScaleRays);
  const std::vector<Ray> aimed = centroid_rays(base, kScaleRays);
  rays.insert(rays.end(), aimed.begin(), aimed.end());
  const std::vector<Method> methods = methods_on(Device::Cpu);
  std::vector<std::vector<Hit>> base_hits(methods.size());
  for (size_t m = 0; m < methods.size(); ++m) {
    base_hits[m].resize(rays.size());
    trace(base_accel, rays, base_hits[m], {.method = methods[m], .mode = HitMode::Closest});
  }
  for (int k = -50; k <= 50; k += 10) {  // 2^-50 ≈ 8.9e-16, 2^50 ≈ 1.1e15
    const float s = std::ldexp(1.f, k);
    const Scene scene = scaled_scene(base, s);
    const Accel accel = build_accel(scene, Builder::Sah);
    const std::vector<Ray> r = scaled_rays(rays, s);
    for (size_t m = 0; m < methods.size(); ++m) {
      std::vector<Hit> hits(r.size());
      trace(accel, r, hits, {.method = methods[m], .mode = HitMode::Closest});
      size_t bad = 0;
      for (size_t i = 0; i < r.size(); ++i) {
        const Hit& h = hits[i];
        const Hit& b = base_hits[m][i];
        const bool same = h.prim == b.prim && h.t == b.t * s && h.u == b.u && h.v == b.v;
        if (!same && ++bad <= 3)
          ADD_FAILURE() << "scale 2^" << k << " " << method_id(methods[m]) << " ray " << i << ": t "
                        << h.t << " prim " << h.prim << ", unscaled t " << b.t << " prim "
                        << b.prim;
      }
      EXPECT_EQ(bad, 0u) << "scale 2^" << k << " " << method_id(methods[m]);
    }
  }
  for (float s : {1e-15f, 1e-10f, 1e-5f, 1e5f, 1e10f, 1e15f}) {
    const Scene scene = scaled_scene(base, s);
    const Accel accel = build_accel(scene, Builder::Sah);
    const std::vector<Ray> r = scaled_rays(aimed, s);
    const std::vector<Hit> brute = test::brute_hits(accel, r);
    const std::vector<Hit>& unscaled = base_hits[0];  // brute, the first method
    size_t moved = 0;
    for (size_t i = 0; i < r.size(); ++i) {
      const Hit& h = brute[i];
      const Hit& u = unscaled[rays.size() - aimed.size() + i];
      ASSERT_TRUE(h.is_hit()) << "scale " << s << " ray " << i << " misses";
      moved += h.prim != u.prim;
      const test::ExactPlaneT e = test::exact_plane_t(scene.triangles[h.prim], r[i]);
      if (e.cos_theta >= kGrazingCos) {
        EXPECT_LE(std::fabs(h.t - e.t), 0x1p-23 * e.t) << "scale " << s << " ray " << i;
      }
    }
    // Rounding the vertices may move a hit to a neighbour only where two triangles nearly meet
    // the ray at once: a handful of rays at most.
    EXPECT_LE(moved, aimed.size() / 200) << "scale " << s;
    for (Method m : methods) {
      if (m == Method::Brute) continue;
      EXPECT_EQ(test::compare_with_brute(accel, r, brute, m, HitMode::Closest, "scale"), 0u)
          << "scale " << s << " " << method_id(m);
    }
  }
}

TEST(Precision, CoordinatesBeyondTheLimitAreRefused) {
  Scene scene = make_procedural_scene("spheres", 100);
  scene.triangles[7].v1.y = 0x1p62f;
  try {
    check_scene(scene);
    FAIL() << "a vertex at 2^62 passed the scene check";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("triangle 7 has a coordinate beyond"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(build_accel(scene, Builder::Sah), Error);
  EXPECT_THROW(build_accel(scene, Builder::Sbvh), Error);
  const Ray far{{0.f, -0x1p62f, 0.f}, 0.f, {0.f, 1.f, 0.f}, INFINITY};
  ASSERT_NE(ray_problem(far), nullptr);
  EXPECT_NE(std::string(ray_problem(far)).find("beyond"), std::string::npos);
  const Ray limit{{0.f, -kMaxCoordinate, 0.f}, 0.f, {0.f, 1.f, 0.f}, INFINITY};
  EXPECT_EQ(ray_problem(limit), nullptr);
}

// Watertightness: a ray from either side of a surface aimed at a point of an edge shared by two
// triangles, or at a vertex all of whose edges are shared, along the mean of the adjacent faces'
// normals, crosses the surface there; it must hit at or before that point (t <= 1 with
// dir = point - origin; the tolerance covers the rounding of the aimed-at point), never pass
// through. Returns the number of rays that passed through.
size_t rays_through_shared_edges(const Scene& scene, size_t max_rays, const std::string& what) {
  using Key = std::array<float, 3>;
  auto key = [](Vec3f v) { return Key{v.x, v.y, v.z}; };
  std::map<std::pair<Key, Key>, std::vector<uint32_t>> edges;
  std::map<Key, std::vector<uint32_t>> fans;
  for (uint32_t i = 0; i < scene.triangles.size(); ++i) {
    const Triangle& t = scene.triangles[i];
    const Vec3f v[3] = {t.v0, t.v1, t.v2};
    for (int k = 0; k < 3; ++k) {
      Key a = key(v[k]), b = key(v[(k + 1) % 3]);
      if (b < a) std::swap(a, b);
      edges[{a, b}].push_back(i);
      fans[a].push_back(i);
    }
  }
  auto unit_normal = [&](uint32_t i) {
    const Triangle& t = scene.triangles[i];
    return normalize(cross(t.v1 - t.v0, t.v2 - t.v0));
  };
  // Aim points: shared edges' midpoints and quarter points, and vertices.
  struct Aim {
    Vec3f p, n;
  };
  std::vector<Aim> aims;
  std::map<Key, bool> vertex_closed;
  for (const auto& [e, tris] : edges) {
    const bool shared = tris.size() == 2;
    vertex_closed.try_emplace(e.first, true).first->second &= shared;
    vertex_closed.try_emplace(e.second, true).first->second &= shared;
    if (!shared) continue;
    const Vec3f n = unit_normal(tris[0]) + unit_normal(tris[1]);
    if (!(length(n) > 1e-3f)) continue;  // a fold back onto itself: no through direction
    const Vec3f a{e.first[0], e.first[1], e.first[2]}, b{e.second[0], e.second[1], e.second[2]};
    for (float f : {0.25f, 0.5f}) aims.push_back({a + (b - a) * f, normalize(n)});
  }
  for (const auto& [v, closed] : vertex_closed) {
    if (!closed) continue;
    Vec3f n{0.f, 0.f, 0.f};
    for (uint32_t i : fans[v]) n = n + unit_normal(i);
    if (!(length(n) > 1e-3f)) continue;
    aims.push_back({{v[0], v[1], v[2]}, normalize(n)});
  }
  EXPECT_GT(aims.size(), scene.triangles.size() / 2) << what;
  const size_t stride = std::max<size_t>(1, aims.size() / max_rays);
  const Vec3f extent = scene.bounds().extent();
  const float h = 0.01f * std::max({extent.x, extent.y, extent.z});
  std::vector<Ray> rays;
  for (size_t i = 0; i < aims.size(); i += stride)
    for (float side : {1.f, -1.f}) {
      const Vec3f o = aims[i].p + aims[i].n * (side * h);
      rays.push_back({o, 0.f, aims[i].p - o, INFINITY});
    }
  const Accel accel = build_accel(scene, Builder::Sah);
  size_t through = 0;
  size_t methods = 0;
  for (Method m : methods_on(Device::Cpu)) {
    // brute tests the same triangles with the same function; on big scenes it only costs time.
    if (m == Method::Brute && scene.triangles.size() > 30000) continue;
    ++methods;
    std::vector<Hit> hits(rays.size());
    trace(accel, rays, hits, {.method = m, .mode = HitMode::Closest});
    for (size_t i = 0; i < rays.size(); ++i) {
      if (hits[i].is_hit() && hits[i].t <= 1.f + 1e-3f) continue;
      if (++through <= 5)
        ADD_FAILURE() << what << " " << method_id(m) << ": ray " << i << " towards ("
                      << rays[i].org.x + rays[i].dir.x << "," << rays[i].org.y + rays[i].dir.y
                      << "," << rays[i].org.z + rays[i].dir.z << ") passed through (t " << hits[i].t
                      << ")";
    }
  }
  std::printf("watertight: %s: %zu rays x %zu methods, %zu passed through\n", what.c_str(),
              rays.size(), methods, through);
  return through;
}

TEST(Precision, WatertightOnClosedMeshes) {
  // The spheres are closed UV spheres on a ground grid; the Bunny is open only at its base.
  const Scene spheres = make_procedural_scene("spheres", 20000);
  EXPECT_EQ(rays_through_shared_edges(spheres, kWatertightRays, "spheres"), 0u);
  const auto bunny = test::shared_scene("stanford_bunny_bun_zipper.ply.gz");
  if (bunny.empty())
    GTEST_SKIP() << "../shared/scenes/stanford_bunny_bun_zipper.ply.gz is absent: skipped";
  EXPECT_EQ(rays_through_shared_edges(load_scene(bunny.string()), kWatertightRays, "bunny"), 0u);
}

// A closed cube of integer-grid quads, each split along a diagonal; axis rays exactly through
// its vertices, its axis-aligned edges and its diagonals (all exact in float) must hit the face
// at exactly the face's distance, at every power-of-two scale and by every method.
TEST(Precision, WatertightThroughExactEdgesAndVertices) {
  constexpr int kN = 8;
  for (int k : {-40, 0, 40}) {
    const float s = std::ldexp(1.f, k);
    Scene cube{"cube", {}, {}, {}};
    for (int axis = 0; axis < 3; ++axis)
      for (int side = 0; side <= 1; ++side)
        for (int i = 0; i < kN; ++i)
          for (int j = 0; j < kN; ++j) {
            auto p = [&](int a, int b) {
              Vec3f v;
              v[axis] = float(side * kN) * s;
              v[(axis + 1) % 3] = float(a) * s;
              v[(axis + 2) % 3] = float(b) * s;
              return v;
            };
            cube.triangles.push_back({p(i, j), p(i + 1, j), p(i + 1, j + 1)});
            cube.triangles.push_back({p(i, j), p(i + 1, j + 1), p(i, j + 1)});
          }
    const Accel accel = build_accel(cube, Builder::Sah);
    std::vector<Ray> rays;
    std::vector<float> expect;
    for (int axis = 0; axis < 3; ++axis)
      for (int dir : {1, -1})
        // Half-grid steps: (even, even) vertices, (odd, even) axis-aligned edges, (odd, odd) the
        // diagonals' midpoints.
        for (int a = 0; a <= 2 * kN; ++a)
          for (int b = 0; b <= 2 * kN; ++b) {
            Ray r;
            r.org[axis] = (dir > 0 ? -3.f : float(kN) + 3.f) * s;
            r.org[(axis + 1) % 3] = 0.5f * float(a) * s;
            r.org[(axis + 2) % 3] = 0.5f * float(b) * s;
            r.dir[axis] = float(dir);
            rays.push_back(r);
            expect.push_back(3.f * s);
          }
    for (Method m : methods_on(Device::Cpu)) {
      std::vector<Hit> hits(rays.size());
      trace(accel, rays, hits, {.method = m, .mode = HitMode::Closest});
      size_t bad = 0;
      for (size_t i = 0; i < rays.size(); ++i)
        if (!(hits[i].is_hit() && hits[i].t == expect[i]) && ++bad <= 3)
          ADD_FAILURE() << method_id(m) << " scale 2^" << k << " ray " << i << " org ("
                        << rays[i].org.x << "," << rays[i].org.y << "," << rays[i].org.z << "): t "
                        << hits[i].t;
      EXPECT_EQ(bad, 0u) << method_id(m) << " scale 2^" << k;
    }
  }
}

}  // namespace
