// Ray set generators (docs/formats.md, "Ray sets"); see raygen.hpp for the conventions.
#include "raycode/raygen.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "raycode/core/error.hpp"
#include "raycode/core/rng.hpp"
#include "raycode/trace.hpp"
#include "rays/sampling.hpp"

namespace raycode {
namespace {

using detail::cosine_hemisphere;
using detail::facing_normal;
using detail::kPi;
using detail::onb;
using detail::ray_rng;

constexpr std::array<std::pair<RayKind, std::string_view>, 6> kKinds = {{
    {RayKind::Primary, "primary"},
    {RayKind::Ao, "ao"},
    {RayKind::Diffuse, "diffuse"},
    {RayKind::Shadow, "shadow"},
    {RayKind::Dir, "dir"},
    {RayKind::Inside, "inside"},
}};

float max_abs(Vec3f v) { return std::max({std::fabs(v.x), std::fabs(v.y), std::fabs(v.z)}); }

Vec3f uniform_sphere(Pcg32& rng) {
  const float z = 1.f - 2.f * rng.uniform();
  const float r = std::sqrt(std::max(0.f, 1.f - z * z));
  const float phi = 2.f * kPi * rng.uniform();
  return {r * std::cos(phi), r * std::sin(phi), z};
}

Vec3f checked_unit(Vec3f d, const char* what) {
  const float m = is_finite(d) ? max_abs(d) : 0.f;
  if (!(m > 0.f)) throw Error(fmt::format("rays: {} must be a finite non-zero vector", what));
  // The squared length of a finite non-zero vector can overflow (1e20) or underflow (1e-30) in
  // float; such a vector is scaled to a largest component of 1 first. Others take the plain
  // division, so that the ray sets of ordinary cameras do not change by a rounding.
  const float sq = dot(d, d);
  if (sq >= std::numeric_limits<float>::min() && std::isfinite(sq)) return d / std::sqrt(sq);
  const Vec3f s = d / m;
  return s / length(s);
}

std::vector<Ray> dir_rays(const Box3f& b, Vec3f dir, uint32_t w, uint32_t h) {
  const Vec3f d = checked_unit(dir, "--dir");
  Vec3f u, v;
  onb(d, u, v);
  // Extent of the bounds seen along d: project the eight corners onto (u, v, d).
  float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (int c = 0; c < 8; ++c) {
    const Vec3f p{(c & 1) ? b.hi.x : b.lo.x, (c & 2) ? b.hi.y : b.lo.y, (c & 4) ? b.hi.z : b.lo.z};
    const float q[3] = {dot(p, u), dot(p, v), dot(p, d)};
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], q[k]), hi[k] = std::max(hi[k], q[k]);
  }
  // Start outside: 1% of the diagonal before the nearest corner (relative, never absolute).
  const float start = lo[2] - 0.01f * length(b.extent());
  std::vector<Ray> rays;
  rays.reserve(size_t(w) * h);
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) {
      const float su = lo[0] + (hi[0] - lo[0]) * ((x + 0.5f) / w);
      const float sv = hi[1] - (hi[1] - lo[1]) * ((y + 0.5f) / h);
      rays.push_back({u * su + v * sv + d * start, 0.f, d, INFINITY});
    }
  return rays;
}

std::vector<Ray> inside_rays(Vec3f origin, uint32_t count, uint64_t seed) {
  if (!is_finite(origin)) throw Error("rays: --origin must be finite");
  std::vector<Ray> rays(count);
  for (uint32_t i = 0; i < count; ++i) {
    Pcg32 rng = ray_rng(seed, i);
    rays[i] = {origin, 0.f, uniform_sphere(rng), INFINITY};
  }
  return rays;
}

}  // namespace

std::string_view ray_kind_id(RayKind k) {
  for (const auto& [kk, id] : kKinds)
    if (kk == k) return id;
  return "?";
}

RayKind parse_ray_kind(std::string_view id) {
  for (const auto& [k, kid] : kKinds)
    if (kid == id) return k;
  throw Error(fmt::format("unknown ray kind '{}' (valid: primary, ao, diffuse, shadow, dir, inside)", id));
}

bool is_secondary(RayKind k) { return k == RayKind::Ao || k == RayKind::Diffuse || k == RayKind::Shadow; }

void check_ray_grid(uint32_t width, uint32_t height, uint32_t spp) {
  if (width == 0 || height == 0) throw Error("rays: width and height must be positive");
  if (spp == 0) throw Error("rays: spp must be positive");
  if (uint64_t(width) * height * spp > (uint64_t(1) << 31))
    throw Error(fmt::format("rays: {}x{}x{} rays are too many (limit 2^31)", width, height, spp));
}

Camera default_camera(const Box3f& b) {
  if (b.is_empty()) return {{0.f, 0.f, -1.f}, {0.f, 0.f, 0.f}, {0.f, 1.f, 0.f}, 65.f};
  const Vec3f e = b.extent(), c = b.center();
  const int axis = e.x >= e.z ? 0 : 2;
  Camera cam;
  cam.at = c;
  cam.eye = c;
  cam.eye[axis] = b.lo[axis] + 0.1f * e[axis];
  cam.eye.y = b.lo.y + 0.25f * e.y;
  // A flat or point-like scene: step back along the axis so that eye != at.
  if (cam.eye == cam.at) cam.eye[axis] = b.lo[axis] - std::max(1.f, max_abs(c));
  return cam;
}

Vec3f default_light(const Box3f& b) {
  if (b.is_empty()) return {0.f, 1.f, 0.f};
  Vec3f p = b.center();
  p.y = b.lo.y + 0.9f * b.extent().y;
  return p;
}

float default_ao_distance(const Box3f& b) { return b.is_empty() ? 1.f : 0.1f * length(b.extent()); }

std::vector<Vec3f> fibonacci_directions(uint32_t n) {
  std::vector<Vec3f> d(n);
  const double golden = kPi * (3.0 - std::sqrt(5.0));
  for (uint32_t i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / n;  // cell centres: no point on a pole
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = golden * i;
    d[i] = {float(r * std::cos(phi)), float(r * std::sin(phi)), float(z)};
  }
  return d;
}

std::vector<Vec3f> octant_diagonals() {
  std::vector<Vec3f> d;
  const float s = 1.f / std::sqrt(3.f);
  for (uint32_t c = 0; c < 8; ++c) d.push_back({c & 1 ? -s : s, c & 2 ? -s : s, c & 4 ? -s : s});
  return d;
}

std::vector<Ray> primary_rays(const Camera& cam, uint32_t width, uint32_t height, uint32_t spp,
                              uint64_t seed) {
  check_ray_grid(width, height, spp);
  if (!is_finite(cam.eye) || !is_finite(cam.at)) throw Error("rays: camera eye and at must be finite");
  const Vec3f fwd = checked_unit(cam.at - cam.eye, "at - eye");
  const Vec3f up0 = checked_unit(cam.up, "--up");
  const Vec3f right_raw = cross(fwd, up0);
  if (!(length(right_raw) > 1e-6f)) throw Error("rays: --up must not be parallel to the view direction");
  const Vec3f right = normalize(right_raw);
  const Vec3f up = cross(right, fwd);
  if (!(cam.fov_deg > 0.f && cam.fov_deg < 180.f)) throw Error("rays: --fov must be in (0, 180) degrees");
  const float th = std::tan(0.5f * cam.fov_deg * kPi / 180.f);
  const float tw = th * float(width) / float(height);
  std::vector<Ray> rays(size_t(width) * height * spp);
  for (uint32_t y = 0; y < height; ++y)
    for (uint32_t x = 0; x < width; ++x)
      for (uint32_t s = 0; s < spp; ++s) {
        const size_t i = (size_t(y) * width + x) * spp + s;
        float jx = 0.5f, jy = 0.5f;
        if (spp > 1) {
          Pcg32 rng = ray_rng(seed, i);
          jx = rng.uniform();
          jy = rng.uniform();
        }
        const float px = (2.f * (x + jx) / width - 1.f) * tw;
        const float py = (1.f - 2.f * (y + jy) / height) * th;
        rays[i] = {cam.eye, 0.f, normalize(fwd + right * px + up * py), INFINITY};
      }
  return rays;
}

float secondary_tmin(Vec3f p, Vec3f origin, Vec3f dir) {
  return 0x1p-16f * (max_abs(p) + max_abs(origin)) / length(dir);
}

std::vector<Ray> generate_rays(const Scene& scene, const Accel& accel, const RayGenOptions& o) {
  const Box3f b = scene.bounds();
  switch (o.kind) {
    case RayKind::Primary:
      return primary_rays(o.camera.value_or(default_camera(b)), o.width, o.height, o.spp, o.seed);
    case RayKind::Dir:
      check_ray_grid(o.width, o.height, 1);
      if (b.is_empty()) throw Error("rays: dir rays need a non-empty scene");
      return dir_rays(b, o.dir, o.width, o.height);
    case RayKind::Inside:
      check_ray_grid(o.width, o.height, 1);
      return inside_rays(o.origin.value_or(b.center()), o.width * o.height, o.seed);
    default: break;
  }
  // Secondary kinds: from the closest hits of the primary rays.
  if (accel.triangle_count != scene.triangles.size())
    throw Error("rays: the accel was not built from this scene");
  const std::vector<Ray> prim =
      primary_rays(o.camera.value_or(default_camera(b)), o.width, o.height, o.spp, o.seed);
  std::vector<Hit> hits(prim.size());
  trace(accel, prim, hits, {.method = Method::StackDist, .mode = HitMode::Closest});
  const Vec3f light = o.light.value_or(default_light(b));
  if (!is_finite(light)) throw Error("rays: --light must be finite");
  const float ao = o.ao_distance.value_or(default_ao_distance(b));
  if (!(ao > 0.f)) throw Error("rays: --ao-distance must be positive");
  std::vector<Ray> rays;
  rays.reserve(prim.size());
  for (size_t i = 0; i < prim.size(); ++i) {
    if (!hits[i].is_hit()) continue;
    const Ray& r = prim[i];
    const Vec3f p = r.org + r.dir * hits[i].t;
    if (o.kind == RayKind::Shadow) {
      const Vec3f d = light - p;
      if (d.x == 0.f && d.y == 0.f && d.z == 0.f) continue;  // the light lies on the surface
      rays.push_back({p, secondary_tmin(p, r.org, d), d, 1.f});
      continue;
    }
    Vec3f n;
    if (!facing_normal(scene.triangles[hits[i].prim], r.dir, n)) continue;
    Pcg32 rng = ray_rng(o.seed ^ 0xA0A0A0A0ull, i);
    const Vec3f d = cosine_hemisphere(n, rng);
    rays.push_back({p, secondary_tmin(p, r.org, d), d, o.kind == RayKind::Ao ? ao : INFINITY});
  }
  return rays;
}

}  // namespace raycode
