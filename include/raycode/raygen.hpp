#pragma once
// Deterministic ray sets (docs/formats.md): primary, ao, diffuse, shadow, dir, inside. Host only.
// Randomness comes from raycode's own PCG32 seeded per ray from (seed, ray index), so a set is
// the same for the same options on every machine and thread count.
#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include "raycode/accel.hpp"
#include "raycode/core/box.hpp"
#include "raycode/geom/ray.hpp"
#include "raycode/scene.hpp"

namespace raycode {

enum class RayKind { Primary, Ao, Diffuse, Shadow, Dir, Inside };
std::string_view ray_kind_id(RayKind k);  // "primary", "ao", "diffuse", "shadow", "dir", "inside"
RayKind parse_ray_kind(std::string_view id);  // throws Error naming the valid ids
// Whether the kind is spawned from the hits of primary rays (ao, diffuse, shadow).
bool is_secondary(RayKind k);

// A pinhole camera; fov_deg is the vertical field of view in degrees.
struct Camera {
  Vec3f eye, at, up{0.f, 1.f, 0.f};
  float fov_deg = 65.f;
};

// The default view of a scene (y up): the eye inside the bounds, 10% in from the low end of the
// longest horizontal axis (x or z), centred on the other one, at 1/4 of the height, looking at
// the centre (for proc:atrium and Sponza: along the nave).
Camera default_camera(const Box3f& bounds);
// Default point light: above the centre at 90% of the height (inside the bounds, so that
// closed scenes do not occlude it by their roof).
Vec3f default_light(const Box3f& bounds);
// Default ao ray length: 0.1 × the bounds' diagonal.
float default_ao_distance(const Box3f& bounds);

struct RayGenOptions {
  RayKind kind = RayKind::Primary;
  std::optional<Camera> camera;   // primary and the secondary kinds; default_camera otherwise
  uint32_t width = 640, height = 480;
  uint32_t spp = 1;               // primary: samples per pixel, jittered when > 1
  uint64_t seed = 1;
  Vec3f dir{0.f, -1.f, 0.f};      // dir: the common direction
  std::optional<Vec3f> origin;    // inside: default the bounds' centre
  std::optional<Vec3f> light;     // shadow: default default_light
  std::optional<float> ao_distance;  // ao: default default_ao_distance
};

// The limits of every ray set and image: throws Error unless width, height and spp are positive
// and width·height·spp <= 2^31 rays.
void check_ray_grid(uint32_t width, uint32_t height, uint32_t spp = 1);

// n unit directions spread evenly over the sphere: the Fibonacci lattice (equal steps in z, the
// golden angle in longitude, so each point stands for an equal area; Á. González, "Measurement
// of areas on a sphere using Fibonacci and latitude–longitude lattices", Math. Geosci. 2010).
std::vector<Vec3f> fibonacci_directions(uint32_t n);
// The 8 octant diagonals (±1, ±1, ±1)/√3, in ray-code order (bit k set: axis k negative).
std::vector<Vec3f> octant_diagonals();

// Primary rays: row-major from the top-left pixel, spp consecutive samples per pixel; unit
// directions, tmin 0, tmax inf. Pixel centres when spp == 1.
std::vector<Ray> primary_rays(const Camera& cam, uint32_t width, uint32_t height, uint32_t spp = 1,
                              uint64_t seed = 1);

// Relative start offset of a ray leaving surface point p along dir (p computed as o + t·d from a
// ray with origin o): tmin = 2^-16 · (max|p_i| + max|o_i|) / |dir|, a multiple of the rounding
// error of p (~2^-23 of those magnitudes), so independent of the scene's scale; no absolute
// epsilon (the triangle test has none either).
float secondary_tmin(Vec3f p, Vec3f origin, Vec3f dir);

// Any kind. Secondary kinds trace primary rays with stack-dist (closest hit) through accel and
// spawn one ray per primary hit (misses spawn nothing, so there may be fewer rays than pixels),
// in primary order: ao / diffuse a cosine-weighted direction about the geometric normal turned
// to face the incoming ray (ao: tmax = ao distance, unit direction; diffuse: tmax = inf);
// shadow dir = light − p, tmax = 1 (t ∈ [tmin, 1], closed like every test). accel must be
// built from scene.
std::vector<Ray> generate_rays(const Scene& scene, const Accel& accel, const RayGenOptions& options);

}  // namespace raycode
