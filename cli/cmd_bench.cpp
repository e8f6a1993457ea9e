// raycode bench [SCENE] [--builder B] [--methods all] [--kinds primary,diffuse,inside]
//               [--width W --height H] [--threads-list 1,all] [--repeat K] [--json FILE]
// A table of rays/s (per thread count) and per-ray counters for each method × ray kind, plus
// Embree 3 (rtcIntersect1 / rtcOccluded1 per ray) on the same rays when raycode is built with it
// (RAYCODE_EMBREE). The JSON file holds an object with the run's settings, "embree" (the id of
// the Embree rows, or null when there are none) and "results": one stats object (as `trace`
// writes) per kind × method × thread count, each with an added "kind".
#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "common.hpp"
#include "progress.hpp"
#include "raycode/core/error.hpp"
#include "raycode/raygen.hpp"
#include "raycode/stats.hpp"
#include "raycode/trace.hpp"
#if RAYCODE_HAVE_EMBREE
#include "peer/embree_peer.hpp"
#endif

namespace raycode::cli {
namespace {

struct BenchArgs {
  std::string scene = kDefaultScene;
  std::string builder = "sah", methods = "all", kinds = "primary,diffuse,inside";
  uint32_t width = 256, height = 256, repeat = 3;
  std::string threads_list = "1,all";
  std::string json;
  std::string eye, at, up;
  float fov = 65.f;
  uint64_t seed = 1;
  bool no_embree = false, octant_dirs = false;
};

#if RAYCODE_HAVE_EMBREE
constexpr const char* kEmbreeId = "embree-rtcIntersect1";
#endif

int run_bench(const BenchArgs& a) {
  const Builder builder = parse_builder(a.builder);
  const std::vector<Method> methods = parse_cli_methods(a.methods);
  std::vector<RayKind> kinds;
  if (!a.kinds.empty())  // "" with --octant-dirs: the diagonals only
    for (const std::string& k : split_commas(a.kinds)) kinds.push_back(parse_ray_kind(k));
  if (kinds.empty() && !a.octant_dirs) throw Error("--kinds is empty and no --octant-dirs");
  std::vector<uint32_t> threads;
  for (uint32_t t : parse_threads_list(a.threads_list)) threads.push_back(resolve_threads(t));
  if (a.repeat == 0) throw Error("--repeat must be at least 1");
  const Scene scene = load_scene_cli(a.scene);
  // The layouts of the methods run, and the standard one for the oracle and the secondary rays.
  std::vector<Method> layouts_for = methods;
  layouts_for.push_back(Method::StackDist);
  const Accel accel = build_accel_cli(scene, builder, layouts_for);
  for (Method m : methods) check_method(accel, m);  // an unavailable method before any tracing
#if RAYCODE_HAVE_EMBREE
  std::unique_ptr<peer::EmbreeScene> embree;
  if (!a.no_embree) {
    Progress p("building the Embree scene");
    embree = std::make_unique<peer::EmbreeScene>(scene);
  }
#else
  if (!a.no_embree) fmt::print("no Embree rows: raycode was built without Embree 3 (RAYCODE_EMBREE)\n");
#endif
  const std::string device = cpu_device_name();
  Camera cam = default_camera(scene.bounds());
  if (!a.eye.empty()) cam.eye = parse_vec3(a.eye, "--eye");
  if (!a.at.empty()) cam.at = parse_vec3(a.at, "--at");
  if (!a.up.empty()) cam.up = parse_vec3(a.up, "--up");
  cam.fov_deg = a.fov;

  nlohmann::json results = nlohmann::json::array();
  std::string rate_heads;
  for (uint32_t t : threads) rate_heads += fmt::format(" {:>10}", fmt::format("Mray/s {}T", t));
  fmt::print("scene {} ({} triangles), builder {}, {}x{} rays per kind, {}\n", scene.name,
             scene.triangles.size(), builder_id(builder), a.width, a.height, device);
  const std::string head = fmt::format("{:<8} {:<21} {:>8}{} {:>8} {:>8} {:>7} {:>7} {:>8} {:>6} {:>9}", "kind",
                                       "method", "rays", rate_heads, "box", "nodes", "parent", "tri",
                                       "box/orc", "B/node", "layout KB");
  fmt::print("{}\n{}\n", head, std::string(head.size(), '-'));
  // The ray sets: each kind, then with --octant-dirs the dir rays along the 8 diagonals (±1,±1,±1).
  struct RaySet {
    std::string label;
    RayGenOptions options;
  };
  std::vector<RaySet> sets;
  for (RayKind kind : kinds) {
    RayGenOptions o;
    o.kind = kind;
    o.width = a.width;
    o.height = a.height;
    o.camera = cam;
    o.seed = a.seed;
    sets.push_back({std::string(ray_kind_id(kind)), o});
  }
  if (a.octant_dirs)
    for (uint32_t c = 0; c < 8; ++c) {
      RayGenOptions o;
      o.kind = RayKind::Dir;
      o.width = a.width;
      o.height = a.height;
      o.seed = a.seed;
      o.dir = {c & 1 ? -1.f : 1.f, c & 2 ? -1.f : 1.f, c & 4 ? -1.f : 1.f};
      sets.push_back({fmt::format("dir{}{}{}", c & 1 ? '-' : '+', c & 2 ? '-' : '+', c & 4 ? '-' : '+'), o});
    }
  for (const RaySet& set : sets) {
    const RayKind kind = set.options.kind;
    const std::string& label = set.label;
    std::vector<Ray> rays;
    {
      Progress p(fmt::format("generating {} rays", label));
      rays = generate_rays(scene, accel, set.options);
    }
    const HitMode mode = kind == RayKind::Shadow ? HitMode::Any : HitMode::Closest;
    std::vector<Hit> hits(rays.size());
    auto emit = [&](const RunStats& base, const std::vector<double>& secs) {
      for (size_t k = 0; k < threads.size(); ++k) {
        RunStats s = base;
        s.threads = threads[k];
        s.seconds = secs[k];
        nlohmann::json j = to_json(s);
        j["kind"] = label;
        if (kind == RayKind::Dir) j["dir"] = {set.options.dir.x, set.options.dir.y, set.options.dir.z};
        results.push_back(j);
      }
    };
    for (Method m : methods) {
      RunStats s = accel_run_stats(accel, m, false);
      s.scene = scene.name;
      s.mode = std::string(hit_mode_id(mode));
      s.device = device;
      s.rays = rays.size();
      s.repeats = a.repeat;
      std::vector<double> secs;
      std::string rates;
      for (uint32_t t : threads) {
        const TraceOptions to{.method = m, .mode = mode, .threads = t};
        secs.push_back(best_seconds(a.repeat, [&] { trace(accel, rays, hits, to); },
                                    fmt::format("{} {} {}T", label, method_id(m), t)));
        rates += fmt::format(" {:>10.3f}", secs.back() > 0 ? rays.size() / secs.back() * 1e-6 : 0.0);
      }
      std::vector<RayCounters> ctr;
      trace(accel, rays, hits, {.method = m, .mode = mode}, &ctr);
      std::vector<uint32_t> oracle;
      if (mode == HitMode::Closest) oracle = oracle_counts(accel, rays, hits);
      s.counters = summarize_counters(ctr, oracle);
      const CounterSummary& c = *s.counters;
      fmt::print("{:<8} {:<21} {:>8}{} {:>8.1f} {:>8.1f} {:>7.1f} {:>7.1f} {:>8} {:>6} {:>9.1f}\n",
                 label, method_id(m), rays.size(), rates, c.box_tests, c.node_visits,
                 c.parent_steps, c.tri_tests,
                 c.box_tests_per_oracle ? fmt::format("{:.3f}", *c.box_tests_per_oracle) : "-",
                 s.nodes ? fmt::format("{}", s.bytes / s.nodes) : "-", s.bytes / 1024.0);
      emit(s, secs);
    }
#if RAYCODE_HAVE_EMBREE
    if (embree) {
      RunStats s;
      s.scene = scene.name;
      s.triangles = scene.triangles.size();
      s.builder = "embree-high";
      s.method = kEmbreeId;
      s.mode = std::string(hit_mode_id(mode));
      s.device = device;
      s.rays = rays.size();
      s.repeats = a.repeat;
      s.build_ms = embree->build_ms();
      std::vector<double> secs;
      std::string rates;
      for (uint32_t t : threads) {
        secs.push_back(best_seconds(a.repeat, [&] { embree->trace(rays, hits, mode == HitMode::Any, t); },
                                    fmt::format("{} embree {}T", label, t)));
        rates += fmt::format(" {:>10.3f}", secs.back() > 0 ? rays.size() / secs.back() * 1e-6 : 0.0);
      }
      fmt::print("{:<8} {:<21} {:>8}{} {:>8} {:>8} {:>7} {:>7} {:>8} {:>6} {:>9}\n", label, kEmbreeId,
                 rays.size(), rates, "-", "-", "-", "-", "-", "-", "-");
      emit(s, secs);
    }
#endif
  }
  if (!a.json.empty()) {
    nlohmann::json j = {{"scene", scene.name}, {"triangles", scene.triangles.size()},
                        {"builder", builder_id(builder)}, {"device", device},
                        {"width", a.width}, {"height", a.height}, {"repeats", a.repeat},
                        {"threads", threads}, {"embree", nullptr}, {"results", results}};
#if RAYCODE_HAVE_EMBREE
    if (embree) j["embree"] = kEmbreeId;
#endif
    write_json_file(a.json, j.dump(2));
  }
  return 0;
}

}  // namespace

Command add_bench_command(CLI::App& app) {
  auto a = std::make_shared<BenchArgs>();
  CLI::App* sub = app.add_subcommand("bench", "Rays/s and counters per method and ray kind, with Embree 3 when built in");
  sub->add_option("scene", a->scene, "Scene: proc:NAME[:SIZE] or a file (default proc:atrium)");
  sub->add_option("--builder", a->builder, "sah, median or sbvh (default sah)");
  sub->add_option("--methods", a->methods, "Method ids, comma-separated, or all (= every method but brute)");
  sub->add_option("--kinds", a->kinds, "Ray kinds, comma-separated (default primary,diffuse,inside; \"\" for none)");
  sub->add_flag("--octant-dirs", a->octant_dirs,
                "Also dir rays along the 8 octant diagonals (±1,±1,±1), width x height each");
  sub->add_option("--width", a->width, "Rays per kind: width x height (default 256)");
  sub->add_option("--height", a->height, "(default 256)");
  sub->add_option("--threads-list", a->threads_list, "Thread counts to time, e.g. 1,all (default)");
  sub->add_option("--repeat", a->repeat, "Timed repeats after one warm-up; the best counts (default 3)");
  sub->add_option("--json", a->json, "Write all results as JSON to this file");
  sub->add_option("--eye", a->eye, "Camera of primary and secondary rays: position x,y,z (default from the bounds)");
  sub->add_option("--at", a->at, "Camera target x,y,z");
  sub->add_option("--up", a->up, "Camera up x,y,z (default 0,1,0)");
  sub->add_option("--fov", a->fov, "Vertical field of view in degrees (default 65)");
  sub->add_option("--seed", a->seed, "Seed of the ray sets (default 1)");
  sub->add_flag("--no-embree", a->no_embree, "Leave out the Embree rows");
  return {sub, [a] { return run_bench(*a); }};
}

}  // namespace raycode::cli
