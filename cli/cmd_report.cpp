// raycode report [--scene S]... [--builder sah,sbvh] [--methods LIST|all] [--out DIR] [--quick]
// Runs the study of docs/report.md — direction dependence, BVH vs SBVH, outside vs inside, the
// naive orders, speed and cost, pictures — writes DIR/results.json (every number, in the schema
// of python/raycode/report/results.schema.json) and the images under DIR/img/, then has
// Python's raycode.report draw the plots and write DIR/index.html and DIR/findings.json. All of
// it goes into a staging folder that replaces DIR whole at the end (ReportFolder, report.hpp).
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <filesystem>

#include "common.hpp"
#include "raycode/core/error.hpp"
#include "raycode/gpu.hpp"
#include "raycode/render.hpp"
#include "raycode/stats.hpp"
#include "report.hpp"

namespace raycode::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct ReportArgs {
  std::vector<std::string> scenes;
  std::string builders = "sah,sbvh", methods = "all", out = "out/report";
  std::vector<std::string> inside;
  CameraOptions camera;
  bool quick = false, warp_model = false;
  uint64_t seed = 1;
};

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

int run_report(const ReportArgs& a, const std::string& command_line) {
  const auto t0 = std::chrono::steady_clock::now();
  const ReportSizes& z = a.quick ? kQuickSizes : kFullSizes;
  // Everything that can be wrong is checked before the long work: builders, methods, points,
  // the output folder, the page's Python, then every scene is loaded.
  std::vector<Builder> builders;
  for (const std::string& b : split_commas(a.builders)) builders.push_back(parse_builder(b));
  if (builders.empty()) throw Error("--builder is empty");
  std::vector<Method> methods = parse_cli_methods(a.methods);
  if (methods.empty()) throw Error("--methods is empty");
  std::vector<std::pair<std::string, Vec3f>> points;
  for (size_t k = 0; k < a.inside.size(); ++k)
    points.push_back({fmt::format("point {}", k + 1), parse_vec3(a.inside[k], "--inside")});
  for (const auto& [label, p] : points)
    if (!is_finite(p)) throw Error("--inside points must be finite");
  std::vector<std::string> specs = a.scenes;
  if (specs.empty()) specs = {"proc:atrium", "proc:spheres", "proc:terrain", "proc:soup"};
  for (const std::string& spec : specs)
    if (spec.rfind("proc:", 0) != 0) check_input_file(spec);
  (void)a.camera.camera(Box3f::empty());  // malformed camera options
  ReportFolder folder(a.out);
  for (const std::string& spec : specs)
    if (spec.rfind("proc:", 0) != 0) folder.check_input(spec);
  const std::string python = report_python();
  check_report_python(python);
  std::vector<ReportScene> inputs;
  for (const std::string& spec : specs) {
    ReportScene in{spec, load_scene_cli(spec), {}, {}};
    // A file scene goes by its file name without the extensions ("dabrovic_sponza").
    if (spec.rfind("proc:", 0) != 0) {
      std::string stem = fs::path(spec).filename().string();
      in.scene.name = stem.substr(0, stem.find('.'));
    }
    // Two scenes of one file stem ("a b", "a_b") would share image files: number the later ones.
    const std::string base = in.scene.name;
    const auto taken = [&](const ReportScene& o) {
      return file_stem(o.scene.name) == file_stem(in.scene.name);
    };
    for (int k = 2; std::any_of(inputs.begin(), inputs.end(), taken); ++k)
      in.scene.name = fmt::format("{}-{}", base, k);
    if (in.scene.triangles.empty()) throw Error(fmt::format("scene {} has no triangles", spec));
    const Box3f bounds = in.scene.bounds();
    in.inside.push_back({"centre", bounds.center()});
    for (const auto& p : points) in.inside.push_back(p);
    if (a.camera.given()) in.picture = a.camera.camera(bounds);
    inputs.push_back(std::move(in));
  }
  // Everything is written into the staging folder, which commit() swaps for a.out at the end.
  folder.start();
  const std::string out_dir = folder.staging().string();
  std::string gpu_why, embree_why;
  const bool gpu = gpu_available(&gpu_why);
  const bool embree = report_has_embree(&embree_why);
  json embree_json;  // null without Embree
  if (embree) embree_json = {{"id", "embree-rtcIntersect1"}, {"config", "default"}};
  if (gpu) gpu_why.clear();

  json methods_json = json::array(), info = json::object();
  for (Method m : methods) {
    methods_json.push_back(method_id(m));
    info[std::string(method_id(m))] = method_info_json(m);
  }
  json scenes = json::array();
  // The layouts of the methods, and the standard one for the oracle and the secondary rays.
  std::vector<Method> layouts_for = methods;
  layouts_for.push_back(Method::StackDist);
  for (ReportScene& in : inputs) {
    const Box3f bounds = in.scene.bounds();
    json s = {{"name", in.scene.name},
              {"source", in.spec},
              {"triangles", in.scene.triangles.size()},
              {"bounds", json::array({vec_json(bounds.lo), vec_json(bounds.hi)})},
              {"outside_camera", camera_json(outside_camera(bounds))}};
    json pts = json::array();
    for (const auto& [label, o] : in.inside)
      pts.push_back({{"label", label}, {"origin", vec_json(o)}});
    s["inside_points"] = pts;
    // Every builder's accel stays until the speed section has timed them all side by side.
    std::vector<Accel> accels;
    accels.reserve(builders.size());
    json bs = json::array();
    for (Builder b : builders) {
      fmt::print("{} ({} triangles), {}\n", in.scene.name, in.scene.triangles.size(),
                 builder_id(b));
      std::fflush(stdout);
      const std::string what = fmt::format("the report on {} ({})", in.scene.name, builder_id(b));
      accels.push_back(build_accel_cli(in.scene, b, layouts_for));
      for (Method m : methods) check_method(accels.back(), m);
      bs.push_back(out_of_memory_is_error(what, [&] {
        return run_scene_builder(in, accels.back(), methods, z, out_dir, a.seed, a.warp_model);
      }));
    }
    std::vector<std::pair<Builder, const Accel*>> timed;
    std::vector<json*> timed_json;
    for (size_t k = 0; k < builders.size(); ++k) {
      timed.push_back({builders[k], &accels[k]});
      timed_json.push_back(&bs[k]);
    }
    s["speed"] = measure_speed(in, timed, methods, z, a.seed, gpu_why, timed_json);
    s["builders"] = bs;
    s["picture_camera"] = camera_json(*in.picture);
    s["picture_camera_choice"] = in.picture_choice;
    scenes.push_back(s);
  }
  const json results = {{"format", "raycode-report-1"},
                        {"generated", utc_now()},
                        {"command", command_line},
                        {"device", cpu_device_name()},
                        {"threads_all", resolve_threads(0)},
                        {"gpu", gpu ? json(gpu_name()) : json()},
                        {"gpu_unavailable", gpu ? json() : json(gpu_why)},
                        {"quick", a.quick},
                        {"settings",
                         {{"outside_width", z.outside_width},
                          {"outside_height", z.outside_height},
                          {"dir_count", kSphereDirs + 8},
                          {"dir_sphere", kSphereDirs},
                          {"dir_rays", z.dir_side * z.dir_side},
                          {"inside_rays", z.inside_rays},
                          {"speed_width", z.speed_width},
                          {"speed_height", z.speed_height},
                          {"picture_width", z.picture_width},
                          {"picture_height", z.picture_height},
                          {"ao_samples", z.ao_samples},
                          {"repeats", z.rounds},
                          {"heat_quantity", heat_quantity_id(HeatQuantity::BoxTests)},
                          {"seed", a.seed}}},
                        {"embree", embree_json},
                        {"embree_unavailable", embree ? json() : json(embree_why)},
                        {"methods", methods_json},
                        {"method_info", info},
                        {"scenes", scenes}};
  write_json_file((fs::path(out_dir) / "results.json").string(), results.dump(1));
  const double measured =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  fmt::print("measurements done in {:.0f} s\n", measured);
  std::fflush(stdout);
  run_report_page(python, out_dir);
  folder.commit();
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  fmt::print("report written in {:.0f} s: {}\n", total, (fs::path(a.out) / "index.html").string());
  return 0;
}

}  // namespace

Command add_report_command(CLI::App& app) {
  auto a = std::make_shared<ReportArgs>();
  CLI::App* sub = app.add_subcommand(
      "report",
      "The study: direction, BVH vs SBVH, outside vs inside, naive orders, speed, pictures; "
      "writes DIR/index.html and DIR/results.json");
  sub->add_option(
      "--scene", a->scenes,
      "A scene (repeatable): proc:NAME[:SIZE] or a file (default: the procedural scenes)");
  sub->add_option("--builder", a->builders, "Builders, comma-separated (default sah,sbvh)");
  sub->add_option("--methods", a->methods,
                  "Method ids, comma-separated, or all (= every method but brute)");
  add_file_option(sub, "--out", a->out, "Output folder (default out/report)");
  sub->add_flag("--quick", a->quick,
                "Fewer and smaller ray sets (the default study in under 5 minutes on 2 cores)");
  sub->add_option(
      "--inside", a->inside,
      "A further origin x,y,z for the inside rays (repeatable; the centre is always one)");
  a->camera.add_to(sub, "Picture camera");
  add_count_option(sub, "--seed", a->seed, "Seed of the ray sets (default 1)");
  sub->add_flag("--warp-model", a->warp_model,
                "Also the warp model of the speed rays per method (docs/warp-model.md)");
  return {sub, [a] {
            std::string cmd = "raycode report";
            for (const std::string& s : a->scenes) cmd += " --scene " + s;
            cmd += fmt::format(" --builder {} --methods {} --out {}{}", a->builders, a->methods,
                               a->out, a->quick ? " --quick" : "");
            if (a->warp_model) cmd += " --warp-model";
            for (const std::string& p : a->inside) cmd += " --inside " + p;
            return run_report(*a, cmd);
          }};
}

}  // namespace raycode::cli
