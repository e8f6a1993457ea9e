// The ray sets of `raycode rays` (primary, ao, diffuse, shadow, dir, inside) as numpy arrays.
#include "raycode/raygen.hpp"

#include <nanobind/ndarray.h>
#include <nanobind/stl/array.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "raycode/trace.hpp"

namespace raycode::python {
namespace {

using Vec3 = std::optional<std::array<float, 3>>;
using RayArray = nb::ndarray<nb::numpy, float, nb::shape<-1, 8>>;

Vec3f vec(const std::array<float, 3>& v) {
  return {v[0], v[1], v[2]};
}
std::array<float, 3> arr(Vec3f v) {
  return {v.x, v.y, v.z};
}

// The vector's rays as an (N, 8) array that owns them (no copy).
RayArray to_numpy(std::vector<Ray>&& rays) {
  auto* held = new std::vector<Ray>(std::move(rays));
  nb::capsule owner(held, [](void* p) noexcept { delete static_cast<std::vector<Ray>*>(p); });
  return RayArray(reinterpret_cast<float*>(held->data()), {held->size(), 8}, owner);
}

RayArray generate(const Scene& scene, const Accel* accel, const std::string& kind, uint32_t width,
                  uint32_t height, uint32_t spp, uint64_t seed, Vec3 eye, Vec3 at, Vec3 up,
                  std::optional<float> fov, Vec3 dir, Vec3 origin, Vec3 light,
                  std::optional<float> ao_distance) {
  RayGenOptions o;
  o.kind = value_errors([&] { return parse_ray_kind(kind); });
  if (width == 0 || height == 0 || spp == 0)
    throw nb::value_error("rays: width, height and spp must be positive");
  check_ray_grid(width, height, spp);  // beyond 2^31 rays: RuntimeError
  o.width = width;
  o.height = height;
  o.spp = spp;
  o.seed = seed;
  Camera cam = default_camera(scene.bounds());
  if (eye) cam.eye = vec(*eye);
  if (at) cam.at = vec(*at);
  if (up) cam.up = vec(*up);
  if (fov) cam.fov_deg = *fov;
  o.camera = cam;
  if (dir) o.dir = vec(*dir);
  if (origin) o.origin = vec(*origin);
  if (light) o.light = vec(*light);
  o.ao_distance = ao_distance;
  if (accel && is_secondary(o.kind)) check_method(*accel, Method::StackDist);
  nb::gil_scoped_release unlocked;
  // The secondary kinds trace primary rays through the SAH tree (stack-dist), as the CLI does.
  Accel own;
  if (!accel && is_secondary(o.kind)) {
    BuildOptions b;
    b.methods = {Method::StackDist};
    own = build_accel(scene, Builder::Sah, b);
    accel = &own;
  }
  std::vector<Ray> rays =
      value_errors([&] { return generate_rays(scene, accel ? *accel : own, o); });
  return to_numpy(std::move(rays));
}

nb::dict camera(const Scene& scene) {
  const Box3f b = scene.bounds();
  const Camera c = default_camera(b);
  nb::dict d;
  d["eye"] = arr(c.eye);
  d["at"] = arr(c.at);
  d["up"] = arr(c.up);
  d["fov"] = c.fov_deg;
  d["light"] = arr(default_light(b));
  d["ao_distance"] = default_ao_distance(b);
  return d;
}

}  // namespace

void bind_raygen(nb::module_& m) {
  m.def("generate_rays", &generate, nb::arg("scene"), nb::arg("accel").none(), nb::arg("kind"),
        nb::arg("width"), nb::arg("height"), nb::arg("spp"), nb::arg("seed"), nb::arg("eye").none(),
        nb::arg("at").none(), nb::arg("up").none(), nb::arg("fov").none(), nb::arg("dir").none(),
        nb::arg("origin").none(), nb::arg("light").none(), nb::arg("ao_distance").none(),
        "The rays of `raycode rays` as (N, 8) float32. The secondary kinds (ao, diffuse, shadow) "
        "trace the primary rays through accel (stack-dist), or through a SAH build of the scene "
        "when accel is None. Releases the GIL.");
  m.def("default_view", &camera, nb::arg("scene"),
        "The defaults of a scene's ray sets: camera eye, at, up, fov; light; ao_distance.");
  m.def("ray_kinds", [] {
    std::vector<std::string> v;
    for (RayKind k : {RayKind::Primary, RayKind::Ao, RayKind::Diffuse, RayKind::Shadow,
                      RayKind::Dir, RayKind::Inside})
      v.emplace_back(ray_kind_id(k));
    return v;
  });
}

}  // namespace raycode::python
