#include "support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "raycode/geom/watertight.hpp"
#include "raycode/trace.hpp"

namespace raycode::test {
namespace {

Scene scaled(Scene s, float k, const std::string& name) {
  for (Triangle& t : s.triangles) {
    t.v0 = t.v0 * k;
    t.v1 = t.v1 * k;
    t.v2 = t.v2 * k;
  }
  s.name = name;
  return s;
}

}  // namespace

std::vector<NamedScene> adversarial_scenes() {
  std::vector<NamedScene> v;
  v.push_back({"empty", Scene{"empty", {}, {}, {}}});
  v.push_back({"one-triangle", Scene{"one", {{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}}, {}, {}}});
  {
    // Two coplanar sheets of a 16×16 grid of quads at z = 0 and z = 1 (shared edges).
    Scene s{"coplanar", {}, {}, {}};
    for (int z = 0; z < 2; ++z)
      for (int i = 0; i < 16; ++i)
        for (int j = 0; j < 16; ++j) {
          Vec3f a{float(i), float(j), float(z)}, b{float(i + 1), float(j), float(z)},
              c{float(i + 1), float(j + 1), float(z)}, d{float(i), float(j + 1), float(z)};
          s.triangles.push_back({a, b, c});
          s.triangles.push_back({a, c, d});
        }
    v.push_back({"coplanar", s});
  }
  {
    // Every triangle of a small soup present three times.
    Scene base = make_procedural_scene("soup", 200);
    Scene s{"duplicated", {}, {}, {}};
    for (int k = 0; k < 3; ++k)
      s.triangles.insert(s.triangles.end(), base.triangles.begin(), base.triangles.end());
    v.push_back({"duplicated", s});
  }
  {
    // Many triangles sharing one point and one plane (a fan): centroids nearly coincide.
    Scene s{"fan", {}, {}, {}};
    for (int i = 0; i < 300; ++i) {
      const float a0 = 6.2831853f * i / 300.f, a1 = 6.2831853f * (i + 1) / 300.f;
      s.triangles.push_back({{0, 0, 0}, {std::cos(a0), std::sin(a0), 0}, {std::cos(a1), std::sin(a1), 0}});
    }
    v.push_back({"fan", s});
  }
  {
    Scene s = make_procedural_scene("soup", 2000);
    v.push_back({"soup-1e-4", scaled(s, 1e-4f, "soup-1e-4")});
    v.push_back({"soup-1e4", scaled(s, 1e4f, "soup-1e4")});
    v.push_back({"soup", s});
  }
  for (const std::string& name : procedural_scene_names())
    if (name != "soup") v.push_back({"proc-" + name, make_procedural_scene(name, 3000)});
  return v;
}

std::vector<Ray> test_rays(const Scene& scene, uint32_t count, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u01(0.f, 1.f);
  Box3f b = scene.bounds();
  if (b.is_empty()) b = {{-1, -1, -1}, {1, 1, 1}};
  const Vec3f ext = b.extent();
  const float diag = std::max(length(ext), 1e-30f);
  auto in_box = [&] { return b.lo + ext * Vec3f{u01(rng), u01(rng), u01(rng)}; };
  auto on_sphere = [&] {
    const float z = 2.f * u01(rng) - 1.f, phi = 6.2831853f * u01(rng);
    const float r = std::sqrt(std::max(0.f, 1.f - z * z));
    return Vec3f{r * std::cos(phi), r * std::sin(phi), z};
  };
  auto scene_point = [&] {
    if (scene.triangles.empty()) return in_box();
    const Triangle& t = scene.triangles[rng() % scene.triangles.size()];
    switch (rng() % 4) {
      case 0: return t.v0;                    // a vertex
      case 1: return (t.v0 + t.v1) * 0.5f;    // an edge midpoint
      default: {
        float a = u01(rng), c = u01(rng);
        if (a + c > 1.f) a = 1.f - a, c = 1.f - c;
        return t.v0 + (t.v1 - t.v0) * a + (t.v2 - t.v0) * c;
      }
    }
  };
  std::vector<Ray> rays;
  rays.reserve(count);
  for (uint32_t i = 0; i < count; ++i) {
    Ray r;
    switch (i % 6) {
      case 0: {  // from outside towards a point on the geometry
        r.org = b.center() + on_sphere() * diag * 1.5f;
        r.dir = scene_point() - r.org;
        break;
      }
      case 1: {  // from inside, random direction
        r.org = in_box();
        r.dir = on_sphere();
        break;
      }
      case 2: {  // starting on the geometry (vertex / edge / face), random direction
        r.org = scene_point();
        r.dir = on_sphere();
        break;
      }
      case 3: {  // axis-parallel with ±0 in the other components
        r.org = in_box();
        const int axis = int(rng() % 3);
        const float s = (rng() & 1) ? 1.f : -1.f;
        r.dir = {(rng() & 1) ? 0.f : -0.f, (rng() & 1) ? 0.f : -0.f, (rng() & 1) ? 0.f : -0.f};
        r.dir[axis] = s;
        // sometimes exactly on a box plane of the scene
        if (rng() % 3 == 0) r.org[(axis + 1) % 3] = (rng() & 1) ? b.lo[(axis + 1) % 3] : b.hi[(axis + 1) % 3];
        break;
      }
      case 4: {  // bounded segment between two scene points
        r.org = scene_point();
        r.dir = scene_point() - r.org;
        if (r.dir.x == 0.f && r.dir.y == 0.f && r.dir.z == 0.f) r.dir = {0, 0, 1};
        r.tmin = 0.f;
        r.tmax = 1.f;
        break;
      }
      default: {  // from outside, unnormalised direction, tmin > 0
        r.org = b.center() + on_sphere() * diag * 2.f;
        r.dir = (in_box() - r.org) * (0.25f + 4.f * u01(rng));
        r.tmin = 0.1f;
        break;
      }
    }
    if (r.dir.x == 0.f && r.dir.y == 0.f && r.dir.z == 0.f) r.dir = {1, 0, 0};
    rays.push_back(r);
  }
  return rays;
}

std::vector<Hit> brute_hits(const Accel& accel, const std::vector<Ray>& rays) {
  std::vector<Hit> ref(rays.size());
  trace(accel, rays, ref, {.method = Method::Brute, .mode = HitMode::Closest, .threads = 0});
  return ref;
}

size_t compare_with_brute(const Accel& accel, const std::vector<Ray>& rays, Method method,
                          HitMode mode, const std::string& context) {
  return compare_with_brute(accel, rays, brute_hits(accel, rays), method, mode, context);
}

size_t compare_with_brute(const Accel& accel, const std::vector<Ray>& rays,
                          const std::vector<Hit>& ref, Method method, HitMode mode,
                          const std::string& context) {
  std::vector<Hit> got(rays.size());
  trace(accel, rays, got, {.method = method, .mode = mode, .threads = 1});
  size_t bad = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    const Ray& r = rays[i];
    const Hit& a = ref[i];
    const Hit& g = got[i];
    bool ok = a.is_hit() == g.is_hit();
    if (ok && g.is_hit()) {
      ok = g.prim < accel.triangle_count;
      if (ok) {
        // The reported triangle must be hit at the reported t.
        const TriangleHit th = intersect_triangle(accel.triangles[g.prim], make_watertight_ray(r),
                                                  r.tmin, r.tmax);
        ok = th.hit && th.t == g.t;
      }
      if (ok && mode == HitMode::Closest) ok = g.t == a.t;
    }
    if (!ok) {
      if (++bad <= 5)
        ADD_FAILURE() << context << " " << method_id(method) << " " << hit_mode_id(mode) << " ray "
                      << i << " org (" << r.org.x << "," << r.org.y << "," << r.org.z << ") dir ("
                      << r.dir.x << "," << r.dir.y << "," << r.dir.z << ") [" << r.tmin << ","
                      << r.tmax << "]: brute t=" << a.t << " prim=" << a.prim << ", got t=" << g.t
                      << " prim=" << g.prim;
    }
  }
  return bad;
}

std::filesystem::path shared_scene(const std::string& file) {
  std::filesystem::path p = std::filesystem::path(RAYCODE_SHARED_SCENES) / file;
  return std::filesystem::exists(p) ? p : std::filesystem::path{};
}

std::filesystem::path temp_dir(const std::string& name) {
  std::filesystem::path p = std::filesystem::temp_directory_path() /
                            ("raycode-test-" + name + "-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

ExactPlaneT exact_plane_t(const Triangle& tri, const Ray& r) {
  const Vec3d v0(tri.v0), e1 = Vec3d(tri.v1) - v0, e2 = Vec3d(tri.v2) - v0;
  const Vec3d n = cross(e1, e2), d(r.dir);
  const double nd = dot(n, d);
  return {dot(n, v0 - Vec3d(r.org)) / nd, std::fabs(nd) / (length(n) * length(d))};
}

Camera sponza_camera() { return {{-14.f, 3.f, 0.f}, {0.f, 4.5f, 0.f}, {0.f, 1.f, 0.f}, 65.f}; }

}  // namespace raycode::test
