// raycode report [--scene S]... [--builder sah,sbvh] [--methods LIST|all] [--out DIR] [--quick]
// Runs the study of docs/report.md — direction dependence, BVH vs SBVH, outside vs inside, the
// naive orders, speed and cost, pictures — and writes DIR/results.json (every number), the
// images under DIR/img/, then has python/report/raycode_report.py draw the plots, write the
// findings into results.json and the page DIR/index.html.
#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <tuple>

#include "common.hpp"
#include "progress.hpp"
#include "raycode/core/error.hpp"
#include "raycode/gpu.hpp"
#include "raycode/image.hpp"
#include "raycode/raygen.hpp"
#include "raycode/render.hpp"
#include "raycode/stats.hpp"
#include "raycode/trace.hpp"

extern char** environ;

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

// The sizes of a run; --quick keeps the whole default study under five minutes on two cores.
struct Sizes {
  uint32_t dir_side, outside_width, outside_height, inside_rays, speed_width, speed_height;
  uint32_t picture_width, picture_height, ao_samples, repeats;
};
constexpr Sizes kQuick{32, 160, 120, 8192, 160, 120, 240, 180, 8, 2};
constexpr Sizes kFull{64, 320, 240, 32768, 320, 240, 480, 360, 16, 3};
constexpr uint32_t kSphereDirs = 64;  // plus the 8 octant diagonals

json vec_json(Vec3f v) {
  return json::array({v.x, v.y, v.z});
}
json camera_json(const Camera& c) {
  return {
      {"eye", vec_json(c.eye)}, {"at", vec_json(c.at)}, {"up", vec_json(c.up)}, {"fov", c.fov_deg}};
}

// A name usable in a file name: letters, digits, '-' and '_' kept, anything else '_'.
std::string file_stem(const std::string& name) {
  std::string s = name;
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
  return s;
}

// A camera outside the scene: on the line from the centre along (1, 0.7, 0.8), far enough that
// the bounding sphere fills the vertical field of view.
Camera outside_camera(const Box3f& b) {
  Camera c;
  c.fov_deg = 50.f;
  c.at = b.center();
  const float radius = std::max(0.5f * length(b.extent()), 1e-30f);
  const float dist =
      1.05f * radius / std::sin(0.5f * c.fov_deg * std::numbers::pi_v<float> / 180.f);
  c.eye = c.at + normalize(Vec3f{1.f, 0.7f, 0.8f}) * dist;
  return c;
}

// The picture's camera when none is given: of the default view, two views from the centre along
// the longest horizontal axis and the outside view, the one that sees the most distinct
// triangles from their front (a view from inside a closed object sees only back faces, one
// against a wall few triangles).
std::pair<Camera, std::string> choose_picture_camera(const Scene& scene, const Accel& accel) {
  const Box3f b = scene.bounds();
  const int axis = b.extent().x >= b.extent().z ? 0 : 2;
  Vec3f reach{0.f, 0.f, 0.f};
  (axis == 0 ? reach.x : reach.z) = 0.5f * (axis == 0 ? b.extent().x : b.extent().z);
  std::vector<std::pair<Camera, std::string>> candidates = {{default_camera(b), "default view"}};
  for (float sign : {1.f, -1.f}) {
    Camera c;
    c.eye = b.center();
    c.at = b.center() + reach * sign;
    candidates.push_back({c, sign > 0 ? "from the centre, forward" : "from the centre, backward"});
  }
  candidates.push_back({outside_camera(b), "outside view"});
  size_t best = 0, best_score = 0;
  for (size_t k = 0; k < candidates.size(); ++k) {
    const std::vector<Ray> rays = primary_rays(candidates[k].first, 64, 48);
    std::vector<Hit> hits(rays.size());
    trace(accel, rays, hits, {.method = Method::StackDist, .mode = HitMode::Closest});
    std::vector<uint32_t> seen;
    for (size_t i = 0; i < rays.size(); ++i) {
      if (!hits[i].is_hit()) continue;
      const Triangle& t = scene.triangles[hits[i].prim];
      if (dot(cross(t.v1 - t.v0, t.v2 - t.v0), rays[i].dir) < 0.f) seen.push_back(hits[i].prim);
    }
    std::sort(seen.begin(), seen.end());
    const size_t score = size_t(std::unique(seen.begin(), seen.end()) - seen.begin());
    if (score > best_score) best = k, best_score = score;
  }
  return candidates[best];
}

// The counters of one ray set, as results.json stores them.
json set_json(const CounterSummary& c, uint64_t rays) {
  const double total = c.box_tests > 0 ? c.box_tests : 1.0;
  auto opt = [](const std::optional<double>& v) { return v ? json(*v) : json(); };
  return {{"rays", rays},
          {"box_tests", c.box_tests},
          {"oracle", opt(c.oracle)},
          {"box_tests_per_oracle", opt(c.box_tests_per_oracle)},
          {"node_visits", c.node_visits},
          {"tri_tests", c.tri_tests},
          {"parent_steps", c.parent_steps},
          {"shares",
           {{"entered", c.box_entered / total},
            {"beside", c.box_beside / total},
            {"behind", c.box_behind / total},
            {"beyond", c.box_beyond / total}}}};
}

// Counting run of `m` over rays with the given oracle counts.
CounterSummary count(const Accel& accel, std::span<const Ray> rays, Method m,
                     std::span<const uint32_t> oracle, std::vector<RayCounters>* keep = nullptr) {
  std::vector<Hit> hits(rays.size());
  std::vector<RayCounters> ctr;
  trace(accel, rays, hits, {.method = m, .mode = HitMode::Closest}, &ctr);
  CounterSummary s = summarize_counters(ctr, oracle);
  if (keep) *keep = std::move(ctr);
  return s;
}

// The oracle of a ray set (closest hits by stack-dist).
std::vector<uint32_t> oracle_of(const Accel& accel, std::span<const Ray> rays) {
  std::vector<Hit> hits(rays.size());
  trace(accel, rays, hits, {.method = Method::StackDist, .mode = HitMode::Closest});
  return oracle_counts(accel, rays, hits);
}

// The interpreter that draws the page: $RAYCODE_REPORT_PYTHON, else the checkout's .venv, else
// python3.
std::string report_python() {
  if (const char* p = std::getenv("RAYCODE_REPORT_PYTHON"); p && *p) return p;
  const fs::path venv = fs::path(RAYCODE_SOURCE_DIR) / ".venv" / "bin" / "python";
  std::error_code ec;
  if (fs::exists(venv, ec)) return venv.string();
  return "python3";
}

// The page script: $RAYCODE_REPORT_SCRIPT, else the checkout's, else the installed one.
std::string report_script() {
  if (const char* p = std::getenv("RAYCODE_REPORT_SCRIPT"); p && *p) return p;
  std::error_code ec;
  const fs::path src = fs::path(RAYCODE_SOURCE_DIR) / "python" / "report" / "raycode_report.py";
  if (fs::exists(src, ec)) return src.string();
  const fs::path installed = RAYCODE_REPORT_SCRIPT_INSTALLED;
  if (fs::exists(installed, ec)) return installed.string();
  throw Error(
      fmt::format("report: the page script is missing (looked for {} and {}; set "
                  "RAYCODE_REPORT_SCRIPT)",
                  src.string(), installed.string()));
}

// Runs argv (argv[0] looked up in PATH); its exit status, or -1 when it could not start.
int run_program(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid;
  if (posix_spawnp(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0) return -1;
  int status = 0;
  if (waitpid(pid, &status, 0) < 0) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status)
                           : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

struct SceneInput {
  std::string spec;
  Scene scene;
  std::vector<std::pair<std::string, Vec3f>> inside;  // label, origin
  std::optional<Camera> picture;  // chosen with the first builder's accel when not given
  std::string picture_choice = "given";
};

// One scene × builder: every experiment, as its results.json object.
json run_scene_builder(SceneInput& in, Builder builder, const std::vector<Method>& methods,
                       const Sizes& z, const std::string& out_dir, uint64_t seed,
                       const std::string& gpu_why, bool warp) {
  const Scene& scene = in.scene;
  const std::string tag = fmt::format("{} {}", scene.name, builder_id(builder));
  std::vector<Method> layouts_for = methods;
  layouts_for.push_back(Method::StackDist);  // the oracle and the secondary rays
  const Accel accel = build_accel_cli(scene, builder, layouts_for);
  for (Method m : methods) check_method(accel, m);
  if (!in.picture) std::tie(in.picture, in.picture_choice) = choose_picture_camera(scene, accel);
  const Camera& picture = *in.picture;

  json b = {{"builder", builder_id(builder)},   {"build_ms", accel.stats.build_ms},
            {"nodes", accel.stats.nodes},       {"leaves", accel.stats.leaves},
            {"depth", accel.stats.depth},       {"refs", accel.stats.refs},
            {"sah_cost", accel.stats.sah_cost}, {"peak_build_bytes", accel.stats.peak_bytes}};
  json layout_bytes = json::object();
  for (Method m : methods)
    layout_bytes[std::string(layout_id(layout_of(m)))] = accel.layout_bytes(m);
  b["layout_bytes"] = layout_bytes;
  json per_method = json::object();
  for (Method m : methods)
    per_method[std::string(method_id(m))] = {{"layout", layout_id(layout_of(m))},
                                             {"layout_bytes", accel.layout_bytes(m)}};

  // 1. Direction dependence: parallel rays from 64 Fibonacci directions and the 8 diagonals.
  std::vector<Vec3f> dirs = fibonacci_directions(kSphereDirs);
  for (Vec3f d : octant_diagonals()) dirs.push_back(d);
  {
    std::map<Method, std::vector<double>> ratio, box, behind;
    Progress p(fmt::format("{}: {} directions", tag, dirs.size()), dirs.size() * methods.size());
    for (Vec3f d : dirs) {
      RayGenOptions o;
      o.kind = RayKind::Dir;
      o.dir = d;
      o.width = o.height = z.dir_side;
      o.seed = seed;
      const std::vector<Ray> rays = generate_rays(scene, accel, o);
      const std::vector<uint32_t> oracle = oracle_of(accel, rays);
      for (Method m : methods) {
        const CounterSummary c = count(accel, rays, m, oracle);
        ratio[m].push_back(c.box_tests_per_oracle.value_or(NAN));
        box[m].push_back(c.box_tests);
        behind[m].push_back(c.box_tests > 0 ? c.box_behind / c.box_tests : 0.0);
        p.advance();
      }
    }
    json dirs_json = json::array();
    for (Vec3f d : dirs) dirs_json.push_back(vec_json(d));
    for (Method m : methods) {
      // Summaries over the directions whose rays met something (the oracle is not 0).
      std::vector<std::pair<double, size_t>> v;
      for (size_t k = 0; k < dirs.size(); ++k)
        if (std::isfinite(ratio[m][k])) v.push_back({ratio[m][k], k});
      std::sort(v.begin(), v.end());
      json dj = {{"dirs", dirs_json}, {"box_tests", box[m]}, {"behind_share", behind[m]}};
      json r = json::array();
      for (double x : ratio[m]) r.push_back(std::isfinite(x) ? json(x) : json());
      dj["box_tests_per_oracle"] = r;
      if (v.empty()) {
        for (const char* k : {"best", "median", "worst", "spread", "best_dir", "worst_dir"})
          dj[k] = nullptr;
      } else {
        dj["best"] = v.front().first;
        dj["worst"] = v.back().first;
        const size_t h = v.size() / 2;
        dj["median"] = v.size() % 2 ? v[h].first : 0.5 * (v[h - 1].first + v[h].first);
        dj["spread"] = v.back().first / v.front().first;
        dj["best_dir"] = vec_json(dirs[v.front().second]);
        dj["worst_dir"] = vec_json(dirs[v.back().second]);
      }
      per_method[std::string(method_id(m))]["direction"] = dj;
    }
  }

  // 3. Outside vs inside: primary rays from a camera outside the scene, and rays in every
  // direction from the centre and the points given.
  {
    const Camera cam = outside_camera(scene.bounds());
    const std::vector<Ray> rays = primary_rays(cam, z.outside_width, z.outside_height);
    const std::vector<uint32_t> oracle = oracle_of(accel, rays);
    Progress p(fmt::format("{}: outside rays", tag), methods.size());
    for (Method m : methods) {
      per_method[std::string(method_id(m))]["outside"] =
          set_json(count(accel, rays, m, oracle), rays.size());
      p.advance();
    }
  }
  {
    std::vector<Ray> rays;
    for (const auto& [label, origin] : in.inside) {
      RayGenOptions o;
      o.kind = RayKind::Inside;
      o.origin = origin;
      o.width = z.inside_rays;
      o.height = 1;
      o.seed = seed;
      const std::vector<Ray> r = generate_rays(scene, accel, o);
      rays.insert(rays.end(), r.begin(), r.end());
    }
    const std::vector<uint32_t> oracle = oracle_of(accel, rays);
    Progress p(fmt::format("{}: inside rays", tag), methods.size());
    for (Method m : methods) {
      std::vector<RayCounters> ctr;
      json j = set_json(count(accel, rays, m, oracle, &ctr), rays.size());
      json points = json::array();
      for (size_t k = 0; k < in.inside.size(); ++k) {
        const size_t n = z.inside_rays, at = k * n;
        json pj = set_json(
            summarize_counters(std::span(ctr).subspan(at, n), std::span(oracle).subspan(at, n)), n);
        pj["label"] = in.inside[k].first;
        pj["origin"] = vec_json(in.inside[k].second);
        points.push_back(pj);
      }
      j["points"] = points;
      per_method[std::string(method_id(m))]["inside"] = j;
      p.advance();
    }
  }

  // 5. Speed: rays/s of coherent (primary) and incoherent (diffuse) rays of the picture camera,
  // one thread and all, and on the GPU when there is one.
  {
    const uint32_t all = resolve_threads(0);
    const bool gpu = gpu_why.empty();
    std::map<std::string, std::vector<Ray>> sets;
    for (RayKind kind : {RayKind::Primary, RayKind::Diffuse}) {
      RayGenOptions o;
      o.kind = kind;
      o.camera = picture;
      o.width = z.speed_width;
      o.height = z.speed_height;
      o.seed = seed;
      sets[std::string(ray_kind_id(kind))] = generate_rays(scene, accel, o);
    }
    Progress p(fmt::format("{}: timing", tag), methods.size());
    for (Method m : methods) {
      json speed = json::object();
      json gpu_json = gpu ? json::object() : json();
      for (const auto& set : sets) {
        // Named references, not a structured binding: clang before 16 cannot capture a binding.
        const std::string& kind = set.first;
        const std::vector<Ray>& rays = set.second;
        std::vector<Hit> hits(rays.size());
        json k = json::object();
        auto rate = [&](uint32_t t) {
          const double s = best_seconds(
              z.repeats,
              [&] {
                trace(accel, rays, hits, {.method = m, .mode = HitMode::Closest, .threads = t});
              },
              fmt::format("{} {} {} {}T", tag, kind, method_id(m), t));
          return s > 0 ? double(rays.size()) / s : 0.0;
        };
        k["1"] = rate(1);
        k["all"] = all == 1 ? k["1"].get<double>() : rate(all);
        speed[kind] = k;
        if (gpu) {
          const GpuTiming g = gpu_trace(accel, rays, hits, {.method = m}, int(z.repeats) + 1);
          gpu_json[kind] = g.kernel_ms > 0 ? rays.size() / (g.kernel_ms * 1e-3) : 0.0;
        }
      }
      speed["gpu"] = gpu_json;
      per_method[std::string(method_id(m))]["rays_per_s"] = speed;
      if (warp) {  // the warp model of the same sets: primary as 8x4 pixel tiles
        json wj = json::object();
        for (const auto& [kind, rays] : sets) {
          WarpOrder order;
          if (kind == ray_kind_id(RayKind::Primary)) {
            order.width = z.speed_width;
            order.height = z.speed_height;
          }
          wj[kind] = warp_model_json(warp_model(accel, m, rays, HitMode::Closest, order), order);
        }
        per_method[std::string(method_id(m))]["warp_model"] = wj;
      }
      p.advance();
    }
  }

  // 6. Pictures: the shaded image, and per method the box tests per pixel on one scale.
  {
    const std::string stem = fmt::format("img/{}-{}", file_stem(scene.name), builder_id(builder));
    Progress p(fmt::format("{}: pictures", tag), methods.size() + 1);
    ShadeOptions so;
    so.ao_samples = z.ao_samples;
    so.seed = seed;
    const Image shaded =
        render_shaded(scene, accel, picture, z.picture_width, z.picture_height, so);
    write_png((fs::path(out_dir) / (stem + "-shaded.png")).string(), shaded);
    b["shaded_image"] = stem + "-shaded.png";
    p.advance();
    const std::vector<Ray> rays = primary_rays(picture, z.picture_width, z.picture_height);
    std::map<Method, std::vector<uint32_t>> values;
    float scale = 1.f;
    for (Method m : methods) {
      std::vector<RayCounters> ctr;
      count(accel, rays, m, {}, &ctr);
      std::vector<uint32_t>& v = values[m];
      for (const RayCounters& c : ctr) v.push_back(heat_value(c, HeatQuantity::BoxTests));
      scale = std::max(scale, heat_scale_max(v));
    }
    json images = json::object();
    for (Method m : methods) {
      const std::string file = fmt::format("{}-heat-{}.png", stem, method_id(m));
      write_png((fs::path(out_dir) / file).string(),
                render_heat_map(values[m], z.picture_width, z.picture_height, scale,
                                fmt::format("box tests / ray ({})", method_id(m))));
      images[std::string(method_id(m))] = file;
      p.advance();
    }
    b["heat"] = {{"quantity", heat_quantity_id(HeatQuantity::BoxTests)},
                 {"scale_max", scale},
                 {"images", images}};
  }
  b["methods"] = per_method;
  return b;
}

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
  const Sizes z = a.quick ? kQuick : kFull;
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
  std::error_code ec;
  fs::create_directories(fs::path(a.out) / "img", ec);
  if (ec) throw Error(fmt::format("--out {}: cannot create the folder: {}", a.out, ec.message()));
  check_output_path(fs::path(a.out) / "results.json");
  check_output_path(fs::path(a.out) / "img" / "probe.png");
  const std::string python = report_python(), script = report_script();
  if (run_program({python, "-c", "import matplotlib, numpy"}) != 0)
    throw Error(
        fmt::format("report: the plots need Python 3 with matplotlib and numpy, and '{}' "
                    "cannot import them (run `make venv`, or set RAYCODE_REPORT_PYTHON)",
                    python));
  std::vector<SceneInput> inputs;
  for (const std::string& spec : specs) {
    SceneInput in{spec, load_scene_cli(spec), {}, {}};
    // A file scene goes by its file name without the extensions ("dabrovic_sponza").
    if (spec.rfind("proc:", 0) != 0) {
      std::string stem = fs::path(spec).filename().string();
      in.scene.name = stem.substr(0, stem.find('.'));
    }
    // Two scenes of one name would share image files: number the later ones.
    const std::string base = in.scene.name;
    for (int k = 2; std::any_of(inputs.begin(), inputs.end(),
                                [&](const SceneInput& o) { return o.scene.name == in.scene.name; });
         ++k)
      in.scene.name = fmt::format("{}-{}", base, k);
    if (in.scene.triangles.empty()) throw Error(fmt::format("scene {} has no triangles", spec));
    const Box3f bounds = in.scene.bounds();
    in.inside.push_back({"centre", bounds.center()});
    for (const auto& p : points) in.inside.push_back(p);
    if (a.camera.given()) in.picture = a.camera.camera(bounds);
    inputs.push_back(std::move(in));
  }
  std::string gpu_why;
  const bool gpu = gpu_available(&gpu_why);
  if (gpu) gpu_why.clear();

  json methods_json = json::array(), info = json::object();
  for (Method m : methods) {
    methods_json.push_back(method_id(m));
    info[std::string(method_id(m))] = method_info_json(m);
  }
  json scenes = json::array();
  for (SceneInput& in : inputs) {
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
    json bs = json::array();
    for (Builder b : builders) {
      fmt::print("{} ({} triangles), {}\n", in.scene.name, in.scene.triangles.size(),
                 builder_id(b));
      std::fflush(stdout);
      bs.push_back(out_of_memory_is_error(
          fmt::format("the report on {} ({})", in.scene.name, builder_id(b)),
          [&] { return run_scene_builder(in, b, methods, z, a.out, a.seed, gpu_why, a.warp_model); }));
    }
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
                          {"repeats", z.repeats},
                          {"heat_quantity", heat_quantity_id(HeatQuantity::BoxTests)},
                          {"seed", a.seed}}},
                        {"methods", methods_json},
                        {"method_info", info},
                        {"scenes", scenes}};
  const std::string results_path = (fs::path(a.out) / "results.json").string();
  write_json_file(results_path, results.dump(1));
  const double measured =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  fmt::print("measurements done in {:.0f} s: {}\n", measured, results_path);
  std::fflush(stdout);
  const int rc = run_program({python, script, a.out});
  if (rc != 0)
    throw Error(fmt::format("report: the page script failed (exit {}): {} {} {}", rc, python,
                            script, a.out));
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
  sub->add_option("--out", a->out, "Output folder (default out/report)");
  sub->add_flag("--quick", a->quick,
                "Fewer and smaller ray sets (the default study in under 5 minutes on 2 cores)");
  sub->add_option(
      "--inside", a->inside,
      "A further origin x,y,z for the inside rays (repeatable; the centre is always one)");
  a->camera.add_to(sub, "Picture camera");
  sub->add_option("--seed", a->seed, "Seed of the ray sets (default 1)");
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
