// raycode render [SCENE] [--eye/--at/--up/--fov/--width/--height] [--method ID] [--builder B]
//                [--heat box_tests|node_visits|tri_tests] [--scale-max V] [--ao-samples N]
//                [--threads T] --out IMG.png
// The shaded image (normal colour × headlight × ambient occlusion) or, with --heat, a heat map
// of one per-ray counter of --method's counting run on the primary rays, with its colour bar
// (docs/render.md).
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>

#include "common.hpp"
#include "progress.hpp"
#include "raycode/core/error.hpp"
#include "raycode/image.hpp"
#include "raycode/raygen.hpp"
#include "raycode/render.hpp"
#include "raycode/trace.hpp"

namespace raycode::cli {
namespace {

struct RenderArgs {
  std::string scene = kDefaultScene;
  std::string out;
  CameraOptions camera;
  uint32_t width = 640, height = 480;
  std::string method = "auto", builder = "sah", heat;
  std::optional<float> scale_max;
  uint32_t ao_samples = 16;
  std::string threads = "0";  // parse_thread_count: one message for every count out of range
};

bool ends_with_png(const std::string& path) {
  if (path.size() < 4) return false;
  std::string ext = path.substr(path.size() - 4);
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".png";
}

int run_render(const RenderArgs& a) {
  // Every option is checked before the scene is loaded.
  if (!ends_with_png(a.out))
    throw Error(fmt::format("--out {}: the image must be a .png file", a.out));
  check_outputs({{"--out", a.out}}, scene_inputs(a.scene, "scene"));
  if (a.method.find(',') != std::string::npos || a.method == "all")
    throw Error(fmt::format("--method {}: render takes one method id", a.method));
  const Method method = parse_method_or_auto(a.method, WideIsa::Auto);
  const Builder builder = parse_builder(a.builder);
  std::optional<HeatQuantity> heat;
  if (!a.heat.empty()) heat = parse_heat_quantity(a.heat);
  if (a.scale_max && !heat) throw Error("--scale-max is for heat maps: give --heat too");
  const uint32_t threads = parse_thread_count(a.threads, "--threads");
  // The limits of the rays (check_ray_grid: the AO rays count too) and of the PNG file.
  check_ray_grid(a.width, a.height, heat ? 1u : std::max(1u, a.ao_samples));
  const std::string label = heat ? std::string(heat_quantity_label(*heat)) : std::string();
  const uint64_t image_width = uint64_t(a.width) + (heat ? heat_bar_width(a.height, label) : 0);
  check_png_size(image_width, a.height);
  (void)a.camera.camera(Box3f::empty());  // malformed camera options before the scene is loaded

  const Scene scene = load_scene_cli(a.scene);
  const Camera cam = a.camera.camera(scene.bounds());
  (void)primary_rays(cam, 1, 1);  // the camera's errors (primary_rays') before the build
  const Accel accel = build_accel_cli(scene, builder, {method});
  check_method(accel, method);

  Image image;
  std::string what;
  if (heat) {
    const std::vector<Ray> rays = primary_rays(cam, a.width, a.height);
    std::vector<Hit> hits(rays.size());
    std::vector<RayCounters> counters;
    {
      Progress p(fmt::format("tracing {} (counting)", method_id(method)));
      out_of_memory_is_error("tracing the primary rays", [&] {
        trace(accel, rays, hits, {.method = method, .mode = HitMode::Closest, .threads = threads},
              &counters);
      });
    }
    std::vector<uint32_t> values(counters.size());
    for (size_t i = 0; i < counters.size(); ++i) values[i] = heat_value(counters[i], *heat);
    const float scale = a.scale_max ? *a.scale_max : heat_scale_max(values);
    const double mean = std::accumulate(values.begin(), values.end(), 0.0) / double(values.size());
    image = render_heat_map(values, a.width, a.height, scale, label);
    what = fmt::format("heat map of {} ({}, {} builder): scale 0..{:g}, mean {:.2f}", label,
                       method_id(method), builder_id(builder), scale, mean);
  } else {
    ShadeOptions o;
    o.method = method;
    o.ao_samples = a.ao_samples;
    o.threads = threads;
    Progress p(fmt::format("rendering ({}, {} AO samples)", method_id(method), a.ao_samples));
    image = out_of_memory_is_error(
        "rendering", [&] { return render_shaded(scene, accel, cam, a.width, a.height, o); });
    what = fmt::format("shaded image ({}, {} builder, {} AO samples)", method_id(method),
                       builder_id(builder), a.ao_samples);
  }
  write_png(a.out, image);
  fmt::print("{}: {}x{} {}\n", a.out, image.width, image.height, what);
  return 0;
}

}  // namespace

Command add_render_command(CLI::App& app) {
  auto a = std::make_shared<RenderArgs>();
  CLI::App* sub =
      app.add_subcommand("render", "Render the shaded image or a heat map of the counters (.png)");
  add_file_option(sub, "scene", a->scene,
                  "Scene: proc:NAME[:SIZE] or a file (default proc:atrium)");
  add_file_option(sub, "--out", a->out, "Output image (.png)")->required();
  a->camera.add_to(sub);
  add_count_option(sub, "--width", a->width, "Image width (default 640)", 1);
  add_count_option(sub, "--height", a->height, "Image height (default 480)", 1);
  sub->add_option("--method", a->method, "Method id tracing the image (default auto: docs/methods.md)");
  sub->add_option("--builder", a->builder, "sah, median or sbvh (default sah)");
  sub->add_option("--heat", a->heat,
                  "box_tests, node_visits or tri_tests: a heat map of that counter per primary ray "
                  "(the counting run of --method) instead of the shaded image");
  add_checked_option(
      sub, "--scale-max",
      [a](const std::string& t) {
        a->scale_max = parse_real(t, "--scale-max", 0.f, std::numeric_limits<float>::infinity());
      },
      "Heat map: the counter value at the top of the colour scale (default the 99th "
      "percentile, at least 1; values above it saturate)");
  add_count_option(sub, "--ao-samples", a->ao_samples,
                   "Shaded image: ambient-occlusion rays per pixel (default 16; 0 = none)");
  sub->add_option("--threads", a->threads, "Threads (0 = all cores, the default)");
  return {sub, [a] { return run_render(*a); }};
}

}  // namespace raycode::cli
