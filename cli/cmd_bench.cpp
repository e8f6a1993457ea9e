// raycode bench [SCENE] [--builder B] [--methods auto] [--kinds primary,diffuse,inside]
//               [--width W --height H] [--threads-list 1,all] [--repeat K] [--json FILE]
// A table of rays/s (per thread count), ns per ray and per box test, and per-ray counters for
// each method × ray kind, plus Embree 3 (rtcIntersect1, or rtcOccluded1 for shadow rays, per
// ray) on the same rays when raycode is built with it (RAYCODE_EMBREE), in each of its builds
// (peer::kEmbreeBuilds: rows "embree-default", "embree-high", "embree-robust"). The JSON file
// holds an object with the run's settings, "embree" (the ids of the Embree rows, or null when
// there are none) and "results": one stats object (as `trace` writes) per kind × method ×
// thread count, each with an added "kind", "ns_per_ray" and "ns_per_box_test".
// --warp-model adds the warp model (raycode/warp_model.hpp, docs/warp-model.md) of every method
// listed, GPU-only ones included (they get no CPU rows): a table per ray set, and in the JSON
// "warp_model": one object per kind × method (warp_model_json, with "kind" and "method").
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
  std::string builder = "sah", methods = "auto", kinds = "primary,diffuse,inside";
  uint32_t width = 256, height = 256, repeat = 3;
  std::string threads_list = "1,all";
  std::string json;
  CameraOptions camera;
  uint64_t seed = 1;
  bool no_embree = false, octant_dirs = false, warp_model = false;
  std::string warp_tile = "8x4";
  std::string isa = "auto";
};

// "WxH" with W·H = 32 lanes, the pixel tile of a primary ray warp.
WarpOrder parse_warp_tile(const std::string& text) {
  WarpOrder o;
  const size_t x = text.find('x');
  auto number = [&](const std::string& p) -> uint32_t {
    if (p.empty() || p.size() > 2 || p.find_first_not_of("0123456789") != std::string::npos)
      throw Error(fmt::format("--warp-tile: '{}' is not WxH with W·H = {}", text, kWarpLanes));
    return uint32_t(std::stoul(p));
  };
  if (x == std::string::npos)
    throw Error(fmt::format("--warp-tile: '{}' is not WxH with W·H = {}", text, kWarpLanes));
  o.tile_w = number(text.substr(0, x));
  o.tile_h = number(text.substr(x + 1));
  if (o.tile_w * o.tile_h != kWarpLanes)
    throw Error(fmt::format("--warp-tile: '{}' is not WxH with W·H = {}", text, kWarpLanes));
  return o;
}

// Wall nanoseconds per ray at that thread count, and per box test (the counting run's mean;
// null without counters or box tests): the two sides of docs/wide.md's cost model.
void add_costs(nlohmann::json& j, const RunStats& s) {
  const double ns = s.rays ? s.seconds * 1e9 / double(s.rays) : 0.0;
  j["ns_per_ray"] = ns;
  j["ns_per_box_test"] = s.counters && s.counters->box_tests > 0
                             ? nlohmann::json(ns / s.counters->box_tests)
                             : nlohmann::json();
}

#if RAYCODE_HAVE_EMBREE
// "embree-default", "embree-high", "embree-robust": the row id of an Embree build.
std::string embree_id(peer::EmbreeBuild b) { return std::string("embree-") + peer::embree_build_id(b); }
#endif

int run_bench(const BenchArgs& a) {
  const Builder builder = parse_builder(a.builder);
  // The warp model speaks of the GPU, so with it "all" and the list take GPU-only methods too;
  // the CPU rows are of the methods the CPU runs.
  const WideIsa isa = parse_cli_wide_isa(a.isa);
  std::vector<bool> listed_auto;
  const std::vector<Method> listed =
      parse_cli_methods(a.methods, a.warp_model ? Device::Gpu : Device::Cpu, isa, &listed_auto);
  std::vector<Method> methods;
  std::vector<bool> from_auto;
  for (size_t i = 0; i < listed.size(); ++i) {
    if (!a.warp_model) check_runs_on(listed[i], Device::Cpu);
    if (runs_on(listed[i], Device::Cpu)) {
      methods.push_back(listed[i]);
      from_auto.push_back(listed_auto[i]);
    }
  }
  const WarpOrder tile = parse_warp_tile(a.warp_tile);
  std::vector<RayKind> kinds;
  if (!a.kinds.empty())  // "" with --octant-dirs: the diagonals only
    for (const std::string& k : split_commas(a.kinds)) kinds.push_back(parse_ray_kind(k));
  if (kinds.empty() && !a.octant_dirs) throw Error("--kinds is empty and no --octant-dirs");
  std::vector<uint32_t> threads;
  for (uint32_t t : parse_threads_list(a.threads_list)) threads.push_back(resolve_threads(t));
  check_ray_grid(a.width, a.height);
  (void)a.camera.camera(Box3f::empty());  // malformed camera options
  if (!a.json.empty()) check_outputs({{"--json", a.json}}, scene_inputs(a.scene, "scene"));
  const Scene scene = load_scene_cli(a.scene);
  // The layouts of the methods run, and the standard one for the oracle and the secondary rays.
  std::vector<Method> layouts_for = listed;
  layouts_for.push_back(Method::StackDist);
  const Accel accel = build_accel_cli(scene, builder, layouts_for);
  for (Method m : listed)  // an unavailable method before any tracing
    check_method(accel, m, runs_on(m, Device::Cpu) ? Device::Cpu : Device::Gpu);
#if RAYCODE_HAVE_EMBREE
  std::vector<std::pair<std::string, std::unique_ptr<peer::EmbreeScene>>> embree;
  if (!a.no_embree)
    for (peer::EmbreeBuild b : peer::kEmbreeBuilds) {
      Progress p(fmt::format("building the Embree scene ({})", peer::embree_build_id(b)));
      embree.emplace_back(embree_id(b), std::make_unique<peer::EmbreeScene>(scene, b));
    }
#else
  if (!a.no_embree) fmt::print("no Embree rows: raycode was built without Embree 3 (RAYCODE_EMBREE)\n");
#endif
  const std::string device = cpu_device_name();
  const Camera cam = a.camera.camera(scene.bounds());

  nlohmann::json results = nlohmann::json::array(), warp_results = nlohmann::json::array();
  std::string rate_heads;
  for (uint32_t t : threads) rate_heads += fmt::format(" {:>10}", fmt::format("Mray/s {}T", t));
  fmt::print("scene {} ({} triangles), builder {}, {}x{} rays per kind, {}\n", scene.name,
             scene.triangles.size(), builder_id(builder), a.width, a.height, device);
  const std::string head = fmt::format(
      "{:<8} {:<21} {:>8}{} {:>7} {:>7} {:>8} {:>8} {:>7} {:>7} {:>8} {:>6} {:>9}", "kind",
      "method", "rays", rate_heads, "ns/ray", "ns/box", "box", "nodes", "parent", "tri", "box/orc",
      "B/node", "layout KB");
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
        add_costs(j, s);
        j["kind"] = label;
        if (kind == RayKind::Dir) j["dir"] = {set.options.dir.x, set.options.dir.y, set.options.dir.z};
        results.push_back(j);
      }
    };
    // ns per ray and per box test at the first thread count listed, for the table.
    auto costs = [&](double secs, const CounterSummary* c) {
      const double ns = rays.empty() ? 0.0 : secs * 1e9 / double(rays.size());
      return fmt::format(" {:>7.1f} {:>7}", ns,
                         c && c->box_tests > 0 ? fmt::format("{:.2f}", ns / c->box_tests) : "-");
    };
    for (size_t mi = 0; mi < methods.size(); ++mi) {
      const Method m = methods[mi];
      RunStats s = accel_run_stats(accel, m, false);
      mark_auto(s, from_auto[mi]);
      if (!s.isa.empty() && isa != WideIsa::Auto) s.isa = std::string(wide_isa_id(isa));
      s.scene = scene.name;
      s.mode = std::string(hit_mode_id(mode));
      s.device = device;
      s.rays = rays.size();
      s.repeats = a.repeat;
      std::vector<double> secs;
      std::string rates;
      for (uint32_t t : threads) {
        const TraceOptions to{.method = m, .mode = mode, .threads = t, .wide_isa = isa};
        secs.push_back(best_seconds(a.repeat, [&] { trace(accel, rays, hits, to); },
                                    fmt::format("{} {} {}T", label, method_id(m), t)));
        rates += fmt::format(" {:>10.3f}", secs.back() > 0 ? rays.size() / secs.back() * 1e-6 : 0.0);
      }
      std::vector<RayCounters> ctr;
      trace(accel, rays, hits, {.method = m, .mode = mode, .wide_isa = isa}, &ctr);
      std::vector<uint32_t> oracle;
      if (mode == HitMode::Closest) oracle = oracle_counts(accel, rays, hits);
      s.counters = summarize_counters(ctr, oracle);
      const CounterSummary& c = *s.counters;
      const std::string shown = from_auto[mi] ? fmt::format("{} (auto)", method_id(m)) : std::string(method_id(m));
      fmt::print("{:<8} {:<21} {:>8}{}{} {:>8.1f} {:>8.1f} {:>7.1f} {:>7.1f} {:>8} {:>6} {:>9.1f}\n",
                 label, shown, rays.size(), rates, costs(secs.front(), &c), c.box_tests, c.node_visits,
                 c.parent_steps, c.tri_tests,
                 c.box_tests_per_oracle ? fmt::format("{:.3f}", *c.box_tests_per_oracle) : "-",
                 s.nodes ? fmt::format("{}", s.bytes / s.nodes) : "-", s.bytes / 1024.0);
      emit(s, secs);
    }
#if RAYCODE_HAVE_EMBREE
    for (const auto& [id, peer] : embree) {
      RunStats s;
      s.scene = scene.name;
      s.triangles = scene.triangles.size();
      s.builder = "embree";
      s.method = id;
      s.mode = std::string(hit_mode_id(mode));
      s.device = device;
      s.rays = rays.size();
      s.repeats = a.repeat;
      s.build_ms = peer->build_ms();
      s.bytes = peer->bvh_bytes();  // its nodes and leaf triangles together
      std::vector<double> secs;
      std::string rates;
      for (uint32_t t : threads) {
        secs.push_back(best_seconds(a.repeat, [&] { peer->trace(rays, hits, mode == HitMode::Any, t); },
                                    fmt::format("{} {} {}T", label, id, t)));
        rates += fmt::format(" {:>10.3f}", secs.back() > 0 ? rays.size() / secs.back() * 1e-6 : 0.0);
      }
      fmt::print("{:<8} {:<21} {:>8}{}{} {:>8} {:>8} {:>7} {:>7} {:>8} {:>6} {:>9}\n", label, id,
                 rays.size(), rates, costs(secs.front(), nullptr), "-", "-", "-", "-", "-", "-",
                 fmt::format("{:.1f}", s.bytes / 1024.0));
      emit(s, secs);
    }
#endif
    if (a.warp_model) {
      // Primary rays are an image: warps are pixel tiles. Every other set goes in launch order.
      WarpOrder order;
      if (kind == RayKind::Primary) {
        order = tile;
        order.width = a.width;
        order.height = a.height;
      }
      const std::string whead =
          fmt::format("{:<8} {:<21} {:>9} {:>8} {:>9} {:>9} {:>7} {:>7} {:>6} {:>9}", "warp",
                      "method", "order", "SIMD eff", "sect/step", "sect/lane", "push/r",
                      "pop/r", "peak", "local B");
      fmt::print("{}\n", whead);
      for (Method m : listed) {
        const WarpModelStats w = out_of_memory_is_error(
            fmt::format("warp model {} {}", label, method_id(m)), [&] {
              Progress p(fmt::format("warp model {} {}", label, method_id(m)));
              return warp_model(accel, m, rays, mode, order);
            });
        const bool st = w.stack_entry_bytes != 0;
        fmt::print("{:<8} {:<21} {:>9} {:>8.3f} {:>9.2f} {:>9.3f} {:>7} {:>7} {:>6} {:>9}\n", label,
                   method_id(m),
                   order.width ? fmt::format("{}x{}", order.tile_w, order.tile_h) : "launch",
                   w.simd_efficiency(), w.sectors_per_step(), w.sectors_per_lane_step(),
                   st ? fmt::format("{:.1f}", w.pushes_per_ray()) : "-",
                   st ? fmt::format("{:.1f}", w.pops_per_ray()) : "-",
                   st ? fmt::format("{}", w.tally.peak_depth_max) : "-",
                   st ? fmt::format("{}", w.stack_bytes_used()) : "-");
        nlohmann::json j = warp_model_json(w, order);
        j["kind"] = label;
        j["method"] = method_id(m);
        warp_results.push_back(j);
      }
    }
  }
  if (!a.json.empty()) {
    nlohmann::json j = {{"scene", scene.name}, {"triangles", scene.triangles.size()},
                        {"builder", builder_id(builder)}, {"device", device},
                        {"width", a.width}, {"height", a.height}, {"repeats", a.repeat},
                        {"threads", threads}, {"embree", nullptr}, {"results", results}};
    if (a.warp_model) j["warp_model"] = warp_results;
#if RAYCODE_HAVE_EMBREE
    if (!embree.empty()) {
      j["embree"] = nlohmann::json::array();
      for (const auto& e : embree) j["embree"].push_back(e.first);
    }
#endif
    write_json_file(a.json, j.dump(2));
  }
  return 0;
}

}  // namespace

Command add_bench_command(CLI::App& app) {
  auto a = std::make_shared<BenchArgs>();
  CLI::App* sub = app.add_subcommand("bench", "Rays/s and counters per method and ray kind, with Embree 3 when built in");
  add_file_option(sub, "scene", a->scene, "Scene: proc:NAME[:SIZE] or a file (default proc:atrium)");
  sub->add_option("--builder", a->builder, "sah, median or sbvh (default sah)");
  sub->add_option("--methods", a->methods, "Method ids, comma-separated, auto (the default: the fastest here, docs/methods.md) or "
                  "all (= every method but brute)");
  sub->add_option("--kinds", a->kinds, "Ray kinds, comma-separated (default primary,diffuse,inside; \"\" for none)");
  sub->add_flag("--octant-dirs", a->octant_dirs,
                "Also dir rays along the 8 octant diagonals (±1,±1,±1), width x height each");
  add_count_option(sub, "--width", a->width, "Rays per kind: width x height (default 256)", 1);
  add_count_option(sub, "--height", a->height, "(default 256)", 1);
  sub->add_option("--threads-list", a->threads_list, "Thread counts to time, e.g. 1,all (default)");
  add_count_option(sub, "--repeat", a->repeat,
                   "Timed repeats after one warm-up; the best counts (default 3)", 1, kMaxRepeats);
  add_file_option(sub, "--json", a->json, "Write all results as JSON to this file");
  a->camera.add_to(sub, "Camera of primary and secondary rays,");
  add_count_option(sub, "--seed", a->seed, "Seed of the ray sets (default 1)");
  add_wide_isa_option(sub, a->isa);
  sub->add_flag("--no-embree", a->no_embree, "Leave out the Embree rows (default, high and robust builds)");
  sub->add_flag("--warp-model", a->warp_model,
                "Also the warp model of every method listed, GPU-only ones too (docs/warp-model.md)");
  sub->add_option("--warp-tile", a->warp_tile,
                  "Pixel tile of a primary ray warp, WxH with W*H = 32 (default 8x4; 32x1 = the "
                  "kernels' launch order)");
  return {sub, [a] { return run_bench(*a); }};
}

}  // namespace raycode::cli
