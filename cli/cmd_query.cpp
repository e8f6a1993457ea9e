// raycode query closest --scene S (--points P.npy | --random N) [--method auto|ID|LIST|all]
//                       [--count] [--repeat R] --out C.npy --stats S.json
// raycode query hits    --scene S --rays R.npy [--method auto|stack-dist|wide4-stack|wide8-stack]
//                       --out H.npy --counts N.npy
// The point and all-hits queries of raycode/query.hpp (docs/queries.md). With several closest-
// point methods the timed runs are interleaved rounds (one run of each method per round), so
// that their ratio is measured under the same load; --count adds the counting build's means
// (box tests, node visits, triangles) per method: the study's table.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <nlohmann/json.hpp>

#include "common.hpp"
#include "raycode/core/error.hpp"
#include "raycode/core/rng.hpp"
#include "raycode/npy.hpp"
#include "raycode/query.hpp"

namespace raycode::cli {
namespace {

// The closest-points file: one row per point, struct ClosestPoint.
constexpr std::string_view kClosestDescr =
    "[('x', '<f4'), ('y', '<f4'), ('z', '<f4'), ('prim', '<u4'), ('u', '<f4'), ('v', '<f4'), "
    "('d2', '<f4')]";
static_assert(sizeof(ClosestPoint) == 28);

template <class T>
PendingFile prepare_npy(const std::string& path, std::string_view descr, const std::vector<T>& v) {
  const std::string head = npy_header_v1(descr, false, {v.size()});
  return PendingFile(path, {head, {reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T)}});
}

struct QueryArgs {
  std::string scene = kDefaultScene;
  std::string points, rays, out, counts, stats;
  std::string builder = "sah", method = "auto", threads = "0";
  uint64_t random = 0, seed = 1;
  uint32_t repeat = 3;
  bool count = false;
};

// N points uniform in the scene's box grown by a tenth of its size on each side.
std::vector<Vec3f> random_points(const Box3f& b, uint64_t n, uint64_t seed) {
  if (b.is_empty()) throw Error("--random: the scene is empty (no box to draw points in)");
  const Vec3f lo = b.lo - b.extent() * 0.1f, ext = b.extent() * 1.2f;
  SplitMix64 rng(seed);
  std::vector<Vec3f> pts(n);
  for (Vec3f& p : pts) {
    const float x = float(rng.uniform()), y = float(rng.uniform()), z = float(rng.uniform());
    p = lo + ext * Vec3f{x, y, z};
  }
  return pts;
}

std::vector<ClosestMethod> closest_methods(const std::string& list) {
  std::vector<ClosestMethod> out;
  if (list == "all") {
    for (uint32_t i = 0; i < kClosestMethodCount; ++i) out.push_back(ClosestMethod(i));
    return out;
  }
  for (const std::string& id : split_commas(list))
    out.push_back(id == kAutoMethodId ? ClosestMethod(~0u) : parse_closest_method(id));
  return out;
}

double seconds_of(const std::function<void()>& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

int run_closest(const QueryArgs& a) {
  std::vector<ClosestMethod> methods = closest_methods(a.method);
  const Builder builder = parse_builder(a.builder);
  const uint32_t threads_opt = parse_thread_count(a.threads, "--threads");
  if (a.points.empty() == (a.random == 0)) throw Error("query closest: give --points or --random");
  std::vector<NamedFile> outputs, inputs = scene_inputs(a.scene, "--scene");
  if (!a.points.empty()) inputs.push_back({"--points", a.points});
  if (!a.out.empty()) outputs.push_back({"--out", a.out});
  if (!a.stats.empty()) outputs.push_back({"--stats", a.stats});
  check_outputs(outputs, inputs);
  std::vector<Vec3f> pts;
  if (!a.points.empty()) {
    pts = read_points_npy(a.points);
    check_points(pts);
  }
  const Scene scene = load_scene_cli(a.scene);
  if (a.random) pts = random_points(scene.bounds(), a.random, a.seed);
  // Both layouts: auto's choice and every named method can run.
  const Accel accel = build_accel_cli(scene, builder, {Method::StackDist, Method::DistTrail});
  for (ClosestMethod& m : methods)
    if (uint32_t(m) == ~0u) m = choose_closest_method(accel);
  const uint32_t threads = resolve_threads(threads_opt);
  std::vector<std::vector<ClosestPoint>> out(methods.size(), std::vector<ClosestPoint>(pts.size()));
  std::vector<double> best(methods.size(), INFINITY);
  // Interleaved rounds: a warm-up, then each round runs every method once.
  for (uint32_t round = 0; round <= a.repeat; ++round)
    for (size_t mi = 0; mi < methods.size(); ++mi) {
      const double s = out_of_memory_is_error("closest points", [&] {
        return seconds_of([&] {
          closest_points(accel, pts, out[mi], {.method = methods[mi], .threads = threads_opt});
        });
      });
      if (round > 0) best[mi] = std::min(best[mi], s);
    }
  nlohmann::json all = nlohmann::json::array();
  for (size_t mi = 0; mi < methods.size(); ++mi) {
    const ClosestMethod m = methods[mi];
    nlohmann::json j = {{"method", closest_method_id(m)},
                        {"scene", scene.name},
                        {"builder", builder_id(builder)},
                        {"points", pts.size()},
                        {"threads", threads},
                        {"repeats", a.repeat},
                        {"seconds", best[mi]},
                        {"points_per_s", double(pts.size()) / best[mi]},
                        {"state_bytes", closest_state_bytes(m)},
                        {"device", cpu_device_name()}};
    std::string counters;
    if (a.count) {
      std::vector<ClosestPoint> tmp(pts.size());
      std::vector<RayCounters> ctr;
      closest_points(accel, pts, tmp, {.method = m, .threads = threads_opt}, &ctr);
      double box = 0, nodes = 0, tri = 0, steps = 0, beyond = 0;
      for (const RayCounters& c : ctr) {
        box += c.box_tests, nodes += c.node_visits, tri += c.tri_tests;
        steps += c.parent_steps, beyond += c.box_beyond;
      }
      const double n = std::max<double>(1, double(ctr.size()));
      j["counters"] = {{"box_tests", box / n},
                       {"node_visits", nodes / n},
                       {"tri_tests", tri / n},
                       {"parent_steps", steps / n},
                       {"box_beyond", beyond / n}};
      counters = fmt::format("  box {:.1f}  nodes {:.1f}  tri {:.1f}", box / n, nodes / n, tri / n);
    }
    if (mi > 0) j["seconds_ratio_to_first"] = best[mi] / best[0];
    fmt::print(
        "{:<14} {} points  {:.4f} s  {:.3f} Mpoints/s ({} threads){}{}\n", closest_method_id(m),
        pts.size(), best[mi], double(pts.size()) / best[mi] * 1e-6, threads, counters,
        mi > 0 ? fmt::format("  time/{} {:.3f}", closest_method_id(methods[0]), best[mi] / best[0])
               : "");
    all.push_back(j);
  }
  std::vector<PendingFile> pending;
  if (!a.out.empty()) pending.push_back(prepare_npy(a.out, kClosestDescr, out[0]));
  if (!a.stats.empty())
    pending.push_back(prepare_json_file(a.stats, (methods.size() == 1 ? all[0] : all).dump(2)));
  for (PendingFile& f : pending) f.commit();
  return 0;
}

int run_hits(const QueryArgs& a) {
  const Builder builder = parse_builder(a.builder);
  const uint32_t threads_opt = parse_thread_count(a.threads, "--threads");
  std::vector<Method> wanted;
  if (a.method != kAutoMethodId) {
    wanted.push_back(parse_method(a.method));
    if (!all_hits_method(wanted[0]))
      throw Error(
          fmt::format("method '{}' has no all-hits query (valid: auto, stack-dist, "
                      "wide4-stack, wide8-stack)",
                      a.method));
  }
  std::vector<NamedFile> outputs, inputs = scene_inputs(a.scene, "--scene");
  inputs.push_back({"--rays", a.rays});
  if (!a.out.empty()) outputs.push_back({"--out", a.out});
  if (!a.counts.empty()) outputs.push_back({"--counts", a.counts});
  check_outputs(outputs, inputs);
  const std::vector<Ray> rays = read_rays_npy(a.rays);
  check_rays(rays);
  const Scene scene = load_scene_cli(a.scene);
  const Accel accel =
      build_accel_cli(scene, builder, wanted.empty() ? std::vector{Method::Wide8Stack} : wanted);
  const HitsOptions o{.method = wanted.empty() ? choose_hits_method(accel) : wanted[0],
                      .threads = threads_opt};
  HitList list;
  const double s = best_seconds(
      a.repeat, [&] { list = list_hits(accel, rays, o); }, "listing hits");
  fmt::print("{:<13} {} rays  {} hits  {:.4f} s  {:.3f} Mrays/s ({} threads)\n",
             method_id(o.method), rays.size(), list.hits.size(), s, double(rays.size()) / s * 1e-6,
             resolve_threads(threads_opt));
  std::vector<PendingFile> pending;
  if (!a.out.empty()) pending.push_back(prepare_hits_npy(a.out, list.hits));
  if (!a.counts.empty()) pending.push_back(prepare_npy(a.counts, "'<u4'", list.counts));
  for (PendingFile& f : pending) f.commit();
  return 0;
}

}  // namespace

Command add_query_command(CLI::App& app) {
  auto a = std::make_shared<QueryArgs>();
  CLI::App* sub = app.add_subcommand("query", "Closest points and all hits (docs/queries.md)");
  sub->require_subcommand(1);
  CLI::App* closest = sub->add_subcommand("closest", "The closest point of the mesh to each point");
  CLI::App* hits = sub->add_subcommand("hits", "Every hit along each ray, and the counts");
  for (CLI::App* s : {closest, hits}) {
    add_file_option(s, "--scene", a->scene,
                    "Scene: proc:NAME[:SIZE] or a file (default proc:atrium)");
    s->add_option("--builder", a->builder, "sah, median or sbvh (default sah)");
    s->add_option("--threads", a->threads, "Threads (0 = all cores, the default)");
    add_count_option(s, "--repeat", a->repeat,
                     "Timed repeats (rounds) after one warm-up; the best counts (default 3)", 1,
                     kMaxRepeats);
  }
  add_file_option(closest, "--points", a->points, "Query points (.npy float32 (N, 3))");
  add_count_option(closest, "--random", a->random,
                   "Instead of --points: N points uniform in the scene's box grown by 10%", 1,
                   uint64_t(1) << 32);
  add_count_option(closest, "--seed", a->seed, "Seed of --random (default 1)");
  closest->add_option("--method", a->method,
                      "auto (the default), closest-stack, closest-trail, a comma-separated list or "
                      "all (interleaved rounds; --out holds the first method's answers)");
  closest->add_flag("--count", a->count, "Also run the counting build: box tests, node visits");
  add_file_option(
      closest, "--out", a->out,
      "Closest points file (.npy, rows x y z prim u v d2; prim 0xFFFFFFFF: empty scene)");
  add_file_option(closest, "--stats", a->stats, "Stats JSON file");
  add_file_option(hits, "--rays", a->rays, "Rays file (.npy float32 (N, 8))")->required();
  hits->add_option("--method", a->method,
                   "auto (the default: the wide8 layout), stack-dist, wide4-stack or wide8-stack");
  add_file_option(hits, "--out", a->out,
                  "Hits file (.npy, the hits dtype): every hit, ray by ray, sorted by t then prim");
  add_file_option(hits, "--counts", a->counts, "Hits per ray (.npy uint32 (N,))");
  return {sub, [a, closest] { return closest->parsed() ? run_closest(*a) : run_hits(*a); }};
}

}  // namespace raycode::cli
