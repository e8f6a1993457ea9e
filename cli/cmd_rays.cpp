// raycode rays SCENE --kind KIND --out R.npy [camera / kind options]
#include <fmt/format.h>

#include <limits>

#include "common.hpp"
#include "progress.hpp"
#include "raycode/core/error.hpp"
#include "raycode/npy.hpp"
#include "raycode/raygen.hpp"
#include "raycode/trace.hpp"

namespace raycode::cli {
namespace {

struct RaysArgs {
  std::string scene = kDefaultScene;
  std::string kind = "primary";
  std::string out;
  CameraOptions camera;
  std::string dir, origin, light;
  uint32_t width = 640, height = 480, spp = 1;
  uint64_t seed = 1;
  float ao_distance = 0.f;  // 0 = default
};

int run_rays(const RaysArgs& a) {
  // Every option and the output are checked before the scene is loaded.
  RayGenOptions o;
  o.kind = parse_ray_kind(a.kind);
  o.width = a.width;
  o.height = a.height;
  o.spp = a.spp;
  o.seed = a.seed;
  if (!a.dir.empty()) o.dir = parse_vec3(a.dir, "--dir");
  if (!a.origin.empty()) o.origin = parse_vec3(a.origin, "--origin");
  if (!a.light.empty()) o.light = parse_vec3(a.light, "--light");
  if (a.ao_distance != 0.f) o.ao_distance = a.ao_distance;
  check_ray_grid(o.width, o.height, o.spp);
  (void)a.camera.camera(Box3f::empty());  // malformed camera options
  check_outputs({{"--out", a.out}}, scene_inputs(a.scene, "scene"));
  const Scene scene = load_scene_cli(a.scene);
  const Camera cam = a.camera.camera(scene.bounds());
  o.camera = cam;
  // The secondary kinds trace primary rays through the SAH tree (stack-dist).
  Accel accel;
  if (is_secondary(o.kind)) accel = build_accel_cli(scene, Builder::Sah, {Method::StackDist});
  std::vector<Ray> rays;
  {
    Progress p(fmt::format("generating {} rays", a.kind));
    rays = generate_rays(scene, accel, o);
  }
  // What trace would refuse is refused here, not written (an --ao-distance so short that tmin
  // passes tmax, origins past the traceable range).
  try {
    check_rays(rays);
  } catch (const Error& e) {
    throw Error(fmt::format("the {} rays would not trace: {}", a.kind, e.what()));
  }
  write_rays_npy(a.out, rays);
  fmt::print("{} {} rays written to {}", rays.size(), a.kind, a.out);
  if (is_secondary(o.kind))
    fmt::print(" (from {} primary rays; misses spawn none)", uint64_t(o.width) * o.height * o.spp);
  fmt::print("\n");
  if (o.kind == RayKind::Primary || is_secondary(o.kind))
    fmt::print("camera eye {:g},{:g},{:g} at {:g},{:g},{:g} up {:g},{:g},{:g} fov {:g}\n",
               cam.eye.x, cam.eye.y, cam.eye.z, cam.at.x, cam.at.y, cam.at.z, cam.up.x, cam.up.y,
               cam.up.z, cam.fov_deg);
  return 0;
}

}  // namespace

Command add_rays_command(CLI::App& app) {
  auto a = std::make_shared<RaysArgs>();
  CLI::App* sub = app.add_subcommand("rays", "Generate a ray set (.npy float32 (N, 8))");
  add_file_option(sub, "scene", a->scene,
                  "Scene: proc:NAME[:SIZE] or a file (default proc:atrium)");
  sub->add_option("--kind", a->kind,
                  "primary, ao, diffuse, shadow, dir or inside (default primary)");
  add_file_option(sub, "--out", a->out, "Output rays file (.npy)")->required();
  a->camera.add_to(sub);
  add_count_option(sub, "--width", a->width, "Image / grid width (default 640)", 1);
  add_count_option(sub, "--height", a->height, "Image / grid height (default 480)", 1);
  add_count_option(sub, "--spp", a->spp,
                   "primary: samples per pixel, jittered when > 1 (default 1)", 1);
  add_count_option(sub, "--seed", a->seed, "Seed of every random choice (default 1)");
  sub->add_option("--dir", a->dir, "dir: the common direction x,y,z (default 0,-1,0)");
  sub->add_option("--origin", a->origin, "inside: the origin x,y,z (default the bounds' centre)");
  sub->add_option("--light", a->light,
                  "shadow: point light x,y,z (default above the centre at 90% height)");
  add_real_option(sub, "--ao-distance", a->ao_distance,
                  "ao: ray length (default 0.1 x the scene diagonal)", 0.f,
                  std::numeric_limits<float>::infinity());
  return {sub, [a] { return run_rays(*a); }};
}

}  // namespace raycode::cli
