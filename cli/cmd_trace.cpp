// raycode trace --scene S --rays R.npy [--method ID|all|LIST] ... --out H.npy --stats STATS.json
// With several methods, hits go to one file per method: H.<method>.npy (the --out name with the
// method id inserted before the extension), and the stats file holds a JSON array of objects
// (one per method) instead of one object.
#include <fmt/format.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "common.hpp"
#include "raycode/core/error.hpp"
#include "raycode/gpu.hpp"
#include "raycode/npy.hpp"
#include "raycode/stats.hpp"
#include "raycode/trace.hpp"

namespace raycode::cli {
namespace {

struct TraceArgs {
  std::string scene = kDefaultScene;
  std::string rays, out, stats;
  std::string builder = "sah", method = "auto", mode = "closest", device = "cpu";
  std::string isa = "auto";
  std::string threads = "0";  // parse_thread_count: one message for every count out of range
  uint32_t repeat = 3;
  uint64_t seed = 1;
  bool count = false, epo = false;
};

std::string method_out_path(const std::string& out, Method m) {
  std::filesystem::path p(out);
  const std::string ext = p.has_extension() ? p.extension().string() : ".npy";
  p.replace_extension();
  return p.string() + "." + std::string(method_id(m)) + ext;
}

int run_trace(const TraceArgs& a) {
  if (a.device != "cpu" && a.device != "gpu")
    throw Error(fmt::format("unknown device '{}' (valid: cpu, gpu)", a.device));
  const bool on_gpu = a.device == "gpu";
  const Device dev = on_gpu ? Device::Gpu : Device::Cpu;
  const WideIsa isa = parse_cli_wide_isa(a.isa);
  std::vector<bool> from_auto;
  const std::vector<Method> methods = parse_cli_methods(a.method, dev, isa, &from_auto);
  for (Method m : methods) check_runs_on(m, dev);  // before anything is read
  const Builder builder = parse_builder(a.builder);
  const HitMode mode = parse_hit_mode(a.mode);
  const uint32_t threads_opt = parse_thread_count(a.threads, "--threads");
  if (std::string why; on_gpu && !gpu_available(&why)) throw Error("--device gpu: " + why);
  // The outputs are checked before any work: folders that take them, and no output that is an
  // input or another output.
  std::vector<NamedFile> outputs, inputs = scene_inputs(a.scene, "--scene");
  inputs.push_back({"--rays", a.rays});
  if (!a.out.empty())
    for (Method m : methods)
      outputs.push_back({"--out", methods.size() == 1 ? a.out : method_out_path(a.out, m)});
  if (!a.stats.empty()) outputs.push_back({"--stats", a.stats});
  check_outputs(outputs, inputs);
  const std::vector<Ray> rays = read_rays_npy(a.rays);
  check_rays(rays);
  const Scene scene = load_scene_cli(a.scene);
  // The layouts of the methods run, and the standard one for the oracle of --count.
  std::vector<Method> layouts_for = methods;
  if (a.count && mode == HitMode::Closest) layouts_for.push_back(Method::StackDist);
  const Accel accel = build_accel_cli(scene, builder, layouts_for, a.epo);
  for (Method m : methods) check_method(accel, m, dev);  // an unavailable method before any tracing
  const uint32_t threads = resolve_threads(threads_opt);
  const std::string device = on_gpu ? "gpu: " + gpu_name() : cpu_device_name();
  nlohmann::json all = nlohmann::json::array();
  // Every file is written under a temporary name first and renamed only when all are complete,
  // so a failure leaves the previous outputs, never a mix of old and new.
  std::vector<PendingFile> pending;
  std::vector<Hit> hits(rays.size());
  for (size_t mi = 0; mi < methods.size(); ++mi) {
    const Method m = methods[mi];
    TraceOptions to{.method = m, .mode = mode, .threads = threads_opt, .seed = a.seed, .wide_isa = isa};
    RunStats s = accel_run_stats(accel, m, a.epo);
    mark_auto(s, from_auto[mi]);
    if (!s.isa.empty() && isa != WideIsa::Auto) s.isa = std::string(wide_isa_id(isa));
    s.scene = scene.name;
    s.mode = std::string(hit_mode_id(mode));
    s.device = device;
    s.threads = on_gpu ? 0 : threads;
    s.rays = rays.size();
    s.repeats = a.repeat;
    if (on_gpu)  // kernel time, best of the repeats (uploads and downloads not counted)
      s.seconds = gpu_trace(accel, rays, hits, to, int(a.repeat)).kernel_ms * 1e-3;
    else
      s.seconds = best_seconds(a.repeat, [&] { trace(accel, rays, hits, to); },
                               fmt::format("tracing {}", method_id(m)));
    if (a.count) {
      // The counting build runs separately, so the timed runs carry no counters; on the GPU
      // it is the counting kernel.
      std::vector<RayCounters> ctr;
      std::vector<Hit> chits(rays.size());
      if (on_gpu)
        gpu_trace(accel, rays, chits, to, 1, &ctr);
      else
        trace(accel, rays, chits, to, &ctr);
      std::vector<uint32_t> oracle;
      if (mode == HitMode::Closest) oracle = oracle_counts(accel, rays, chits, threads_opt);
      s.counters = summarize_counters(ctr, oracle);
    }
    uint64_t hit_count = 0;
    for (const Hit& h : hits) hit_count += h.is_hit();
    std::string counters;
    if (s.counters)
      counters = fmt::format("  box {:.1f}  nodes {:.1f}  tri {:.1f}{}", s.counters->box_tests,
                             s.counters->node_visits, s.counters->tri_tests,
                             s.counters->box_tests_per_oracle
                                 ? fmt::format("  box/oracle {:.3f}", *s.counters->box_tests_per_oracle)
                                 : "");
    const std::string name = std::string(method_id(m)) + (from_auto[mi] ? " (auto)" : "");
    fmt::print("{:<13} {} rays  {} hits  {:.4f} s  {:.3f} Mrays/s ({} threads){}\n", name,
               rays.size(), hit_count, s.seconds, s.rays_per_s() * 1e-6, threads, counters);
    if (!a.out.empty()) pending.push_back(prepare_hits_npy(outputs[pending.size()].path, hits));
    all.push_back(to_json(s));
  }
  if (!a.stats.empty()) pending.push_back(prepare_json_file(a.stats, (methods.size() == 1 ? all[0] : all).dump(2)));
  for (PendingFile& f : pending) f.commit();
  return 0;
}

}  // namespace

Command add_trace_command(CLI::App& app) {
  auto a = std::make_shared<TraceArgs>();
  CLI::App* sub = app.add_subcommand("trace", "Trace a rays file, write hits and stats");
  add_file_option(sub, "--scene", a->scene, "Scene: proc:NAME[:SIZE] or a file (default proc:atrium)");
  add_file_option(sub, "--rays", a->rays, "Rays file (.npy float32 (N, 8))")->required();
  sub->add_option("--builder", a->builder, "sah, median or sbvh (default sah)");
  sub->add_option("--method", a->method,
                  "Method id, auto (the default: the fastest for this CPU, docs/methods.md), a "
                  "comma-separated list, or all (= every method of the device but brute); "
                  "several methods write H.<method>.npy each and a JSON array of stats");
  sub->add_option("--mode", a->mode, "closest or any (default closest)");
  sub->add_option("--threads", a->threads, "Threads (0 = all cores, the default)");
  sub->add_option("--device", a->device,
                  "cpu or gpu (CUDA; the same traversal headers; with gpu, --count runs the "
                  "counting kernel; gpu-stack-aila runs on the GPU only)");
  add_count_option(sub, "--repeat", a->repeat,
                   "Timed repeats after one warm-up; the best counts (default 3)", 1, kMaxRepeats);
  add_count_option(sub, "--seed", a->seed, "stack-random's per-ray order seed (default 1)");
  add_wide_isa_option(sub, a->isa);
  sub->add_flag("--count", a->count, "Also run the counting build: per-ray counters and the oracle");
  sub->add_flag("--epo", a->epo, "Compute the tree's EPO for the stats");
  add_file_option(sub, "--out", a->out, "Hits file (.npy)");
  add_file_option(sub, "--stats", a->stats, "Stats JSON file");
  return {sub, [a] { return run_trace(*a); }};
}

}  // namespace raycode::cli
