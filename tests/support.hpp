#pragma once
// Shared test fixtures: the adversarial scene set, ray sets, and the comparison with brute.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "raycode/accel.hpp"
#include "raycode/geom/ray.hpp"
#include "raycode/method.hpp"
#include "raycode/raygen.hpp"
#include "raycode/scene.hpp"

namespace raycode::test {

struct NamedScene {
  std::string name;
  Scene scene;
};

// empty, one triangle, coplanar sheets, duplicated triangles, soup scaled by 1e-4 and 1e4,
// an axis-aligned grid (rays along faces and edges), and small procedural scenes.
std::vector<NamedScene> adversarial_scenes();

// Deterministic rays for a scene: from outside towards random points, from inside, through
// vertices and edge midpoints, along axes, with ±0 direction components, bounded segments.
std::vector<Ray> test_rays(const Scene& scene, uint32_t count, uint64_t seed = 7);

// Every ray of `rays` traced with `method` agrees with brute (closest: same t bit for bit and a
// prim that is hit at that t; any: same hit/miss and a prim hit inside [tmin, tmax]).
// Returns the number of disagreements (and reports the first few through gtest).
size_t compare_with_brute(const Accel& accel, const std::vector<Ray>& rays, Method method,
                          HitMode mode, const std::string& context);
// The same against brute's closest hits traced once by the caller (brute_hits(accel, rays)).
size_t compare_with_brute(const Accel& accel, const std::vector<Ray>& rays,
                          const std::vector<Hit>& brute, Method method, HitMode mode,
                          const std::string& context);
std::vector<Hit> brute_hits(const Accel& accel, const std::vector<Ray>& rays);

// The exact distance (double precision) along r to the plane of tri, and the cosine between r
// and the plane's normal (0 for a grazing ray; NaN for a degenerate triangle).
struct ExactPlaneT {
  double t, cos_theta;
};
ExactPlaneT exact_plane_t(const Triangle& tri, const Ray& r);

// The camera of every Sponza figure and test: eye (-14, 3, 0), at (0, 4.5, 0), fov 65.
Camera sponza_camera();

// A file of the optional benchmark scene folder beside the checkout (RAYCODE_SHARED_SCENES,
// default ../shared/scenes), or an empty path when the folder or file is absent.
std::filesystem::path shared_scene(const std::string& file);

// A fresh directory under the system temp dir for a test's files.
std::filesystem::path temp_dir(const std::string& name);

}  // namespace raycode::test
