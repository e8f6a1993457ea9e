// The shaded image (render.hpp): geometric-normal colour × headlight × ambient occlusion.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "raycode/core/error.hpp"
#include "raycode/raygen.hpp"
#include "raycode/render.hpp"
#include "raycode/trace.hpp"
#include "rays/sampling.hpp"

namespace raycode {
namespace {

// The misses: a dark blue-grey, set apart from the normal colours.
constexpr uint8_t kBackground[3] = {32, 36, 44};

// Salt of the ambient-occlusion streams, so that they differ from those of a ray set with the
// same seed (raygen.cpp's ao rays).
constexpr uint64_t kAoSalt = 0x5EEDA0A0C0FFEEull;

// The AO rays of at most this many go to trace() at once, so memory stays bounded at any size.
constexpr size_t kAoRaysPerBatch = size_t(1) << 20;

float srgb_to_linear(float c) {
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

uint8_t linear_to_srgb8(float c) {
  c = std::clamp(c, 0.f, 1.f);
  const float s = c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.f / 2.4f) - 0.055f;
  return uint8_t(std::lround(s * 255.f));
}

}  // namespace

Image render_shaded(const Scene& scene, const Accel& accel, const Camera& cam, uint32_t width,
                    uint32_t height, const ShadeOptions& o) {
  if (accel.triangle_count != scene.triangles.size())
    throw Error("render: the accel was not built from this scene");
  check_ray_grid(width, height, std::max(1u, o.ao_samples));
  const float ao_distance =
      o.ao_distance == 0.f ? default_ao_distance(scene.bounds()) : o.ao_distance;
  if (!(std::isfinite(ao_distance) && ao_distance > 0.f))
    throw Error(
        fmt::format("render: the ao distance must be finite and positive, not {}", ao_distance));
  const std::vector<Ray> prim = primary_rays(cam, width, height);
  std::vector<Hit> hits(prim.size());
  trace(accel, prim, hits,
        {.method = o.method, .mode = HitMode::Closest, .threads = o.threads, .seed = o.seed});

  // The facing normal of each hit; a degenerate triangle (hit on its edge) faces the viewer.
  std::vector<Vec3f> normals(prim.size());
  std::vector<uint8_t> has_normal(prim.size(), 0);
  for (size_t i = 0; i < prim.size(); ++i) {
    if (!hits[i].is_hit()) continue;
    has_normal[i] = detail::facing_normal(scene.triangles[hits[i].prim], prim[i].dir, normals[i]);
    if (!has_normal[i]) normals[i] = -prim[i].dir;
  }

  // Ambient visibility: the fraction of the AO rays from a hit that reach ao_distance unblocked,
  // drawn as generate_rays draws its ao rays.
  std::vector<uint32_t> escaped(prim.size(), o.ao_samples);
  if (o.ao_samples > 0) {
    const size_t pixels_per_batch = std::max<size_t>(1, kAoRaysPerBatch / o.ao_samples);
    std::vector<Ray> rays;
    std::vector<uint32_t> owner;
    std::vector<Hit> ao_hits;
    for (size_t start = 0; start < prim.size(); start += pixels_per_batch) {
      const size_t end = std::min(prim.size(), start + pixels_per_batch);
      rays.clear();
      owner.clear();
      for (size_t i = start; i < end; ++i) {
        if (!has_normal[i]) continue;
        const Ray& r = prim[i];
        const Vec3f p = r.org + r.dir * hits[i].t;
        for (uint32_t s = 0; s < o.ao_samples; ++s) {
          Pcg32 rng = detail::ray_rng(o.seed ^ kAoSalt, uint64_t(i) * o.ao_samples + s);
          const Vec3f d = detail::cosine_hemisphere(normals[i], rng);
          rays.push_back({p, secondary_tmin(p, r.org, d), d, ao_distance});
          owner.push_back(uint32_t(i));
        }
      }
      ao_hits.assign(rays.size(), Hit{});
      trace(accel, rays, ao_hits,
            {.method = o.method, .mode = HitMode::Any, .threads = o.threads, .seed = o.seed});
      for (size_t k = 0; k < rays.size(); ++k) escaped[owner[k]] -= ao_hits[k].is_hit();
    }
  }

  Image img;
  img.width = width;
  img.height = height;
  img.rgb.resize(prim.size() * 3);
  for (size_t i = 0; i < prim.size(); ++i) {
    uint8_t* px = &img.rgb[i * 3];
    if (!hits[i].is_hit()) {
      px[0] = kBackground[0], px[1] = kBackground[1], px[2] = kBackground[2];
      continue;
    }
    const Vec3f n = normals[i];
    // 0.5 + 0.5·n is the usual normal colour as displayed (sRGB); the light scales it linearly.
    const float light = std::fabs(dot(n, prim[i].dir)) *
                        (o.ao_samples > 0 ? float(escaped[i]) / float(o.ao_samples) : 1.f);
    const float base[3] = {0.5f + 0.5f * n.x, 0.5f + 0.5f * n.y, 0.5f + 0.5f * n.z};
    for (int c = 0; c < 3; ++c) px[c] = linear_to_srgb8(srgb_to_linear(base[c]) * light);
  }
  return img;
}

}  // namespace raycode
