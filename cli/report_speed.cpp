// The speed section of `raycode report` (docs/report.md, section 5): every builder × method of a
// scene, and Embree, timed on the same rays in interleaved rounds. Round r times each series
// once, in an order rotated by r, so that a slow phase of a shared machine falls on every
// series alike and sample r of any two series forms a pair (raycode.report turns the pairs into
// a ratio with its interval).
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <memory>

#include "common.hpp"
#include "progress.hpp"
#include "raycode/gpu.hpp"
#include "raycode/stats.hpp"
#include "report.hpp"
#if RAYCODE_HAVE_EMBREE
#include "peer/embree_peer.hpp"
#endif

namespace raycode::cli {

using nlohmann::json;

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t h = v.size() / 2;
  return v.empty() ? 0.0 : v.size() % 2 ? v[h] : 0.5 * (v[h - 1] + v[h]);
}

// One timed thing: a builder's accel with one method, or Embree (accel == nullptr).
struct Series {
  std::string builder;  // "sah", ...; "embree" for Embree
  Method method = Method::StackDist;
  const Accel* accel = nullptr;
};

}  // namespace

bool report_has_embree(std::string* why) {
#if RAYCODE_HAVE_EMBREE
  (void)why;
  return true;
#else
  if (why) *why = "raycode was built without Embree 3 (RAYCODE_EMBREE)";
  return false;
#endif
}

json measure_speed(const ReportScene& in, const std::vector<std::pair<Builder, const Accel*>>& accels,
                   const std::vector<Method>& methods, const ReportSizes& z, uint64_t seed,
                   const std::string& gpu_why, std::vector<json*> builder_json) {
  const Scene& scene = in.scene;
  const uint32_t all = resolve_threads(0);
  // The same rays for every series: those of the first builder's accel (the diffuse rays start
  // at its primary hits, which every exact traversal finds alike).
  std::vector<std::pair<std::string, std::vector<Ray>>> sets;
  for (RayKind kind : {RayKind::Primary, RayKind::Diffuse}) {
    RayGenOptions o;
    o.kind = kind;
    o.camera = *in.picture;
    o.width = z.speed_width;
    o.height = z.speed_height;
    o.seed = seed;
    sets.push_back({std::string(ray_kind_id(kind)), generate_rays(scene, *accels.front().second, o)});
  }
  std::vector<Series> series;
  for (const auto& [builder, accel] : accels)
    for (Method m : methods) series.push_back({std::string(builder_id(builder)), m, accel});
#if RAYCODE_HAVE_EMBREE
  std::unique_ptr<peer::EmbreeScene> embree;
  {
    Progress p(fmt::format("{}: building the Embree scene", scene.name));
    embree = std::make_unique<peer::EmbreeScene>(scene, peer::EmbreeBuild::Default);
  }
  series.push_back({"embree", Method::StackDist, nullptr});
#endif
  std::vector<std::pair<std::string, uint32_t>> thread_counts = {{"1", 1}};
  if (all > 1) thread_counts.push_back({"all", all});

  // seconds[set][threads][series][round]; round 0 warms caches and is not kept.
  std::vector<std::vector<std::vector<std::vector<double>>>> seconds(
      sets.size(), std::vector<std::vector<std::vector<double>>>(
                       thread_counts.size(), std::vector<std::vector<double>>(series.size())));
  const size_t n_series = series.size();
  Progress p(fmt::format("{}: timing, {} rounds", scene.name, z.rounds),
             uint64_t(z.rounds + 1) * sets.size() * thread_counts.size() * n_series);
  out_of_memory_is_error(fmt::format("timing {}", scene.name), [&] {
    for (uint32_t round = 0; round <= z.rounds; ++round)
      for (size_t si = 0; si < sets.size(); ++si) {
        const std::vector<Ray>& rays = sets[si].second;
        std::vector<Hit> hits(rays.size());
        for (size_t ti = 0; ti < thread_counts.size(); ++ti)
          for (size_t k = 0; k < n_series; ++k) {
            const size_t at = (k + round) % n_series;
            const Series& s = series[at];
            const uint32_t threads = thread_counts[ti].second;
            const auto t0 = std::chrono::steady_clock::now();
            if (s.accel) {
              trace(*s.accel, rays, hits, {.method = s.method, .mode = HitMode::Closest, .threads = threads});
            } else {
#if RAYCODE_HAVE_EMBREE
              embree->trace(rays, hits, false, threads);
#endif
            }
            const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            if (round > 0) seconds[si][ti][at].push_back(std::max(dt, 1e-9));
            p.advance();
          }
      }
  });

  json sets_json = json::object();
  for (size_t si = 0; si < sets.size(); ++si) {
    json by = json::object();
    for (size_t k = 0; k < n_series; ++k) {
      json per_threads = json::object();
      for (size_t ti = 0; ti < thread_counts.size(); ++ti)
        per_threads[thread_counts[ti].first] = seconds[si][ti][k];
      // One core: "all" is the one-thread series (the same runs, not a second measurement).
      if (all == 1) per_threads["all"] = per_threads["1"];
      if (series[k].accel)
        by[series[k].builder][std::string(method_id(series[k].method))] = per_threads;
      else
        by["embree"] = per_threads;
    }
    sets_json[sets[si].first] = {{"rays", sets[si].second.size()}, {"seconds", by}};
  }

  // rays_per_s of each builder's methods: the rays over the median time (and the GPU's rate).
  const bool gpu = gpu_why.empty();
  for (size_t bi = 0; bi < accels.size(); ++bi) {
    const std::string builder(builder_id(accels[bi].first));
    for (Method m : methods) {
      const std::string id(method_id(m));
      json speed = json::object();
      json gpu_json = gpu ? json::object() : json();
      for (const auto& [kind, rays] : sets) {
        const json& per_threads = sets_json[kind]["seconds"][builder][id];
        json k = json::object();
        for (const char* t : {"1", "all"})
          k[t] = double(rays.size()) / median(per_threads[t].get<std::vector<double>>());
        speed[kind] = k;
        if (gpu) {
          std::vector<Hit> hits(rays.size());
          const GpuTiming g = gpu_trace(*accels[bi].second, rays, hits, {.method = m}, int(z.rounds) + 1);
          gpu_json[kind] = g.kernel_ms > 0 ? rays.size() / (g.kernel_ms * 1e-3) : 0.0;
        }
      }
      speed["gpu"] = gpu_json;
      (*builder_json[bi])["methods"][id]["rays_per_s"] = speed;
    }
  }
  return {{"rounds", z.rounds},
          {"threads", {{"1", 1}, {"all", all}}},
          {"sets", sets_json}};
}

}  // namespace raycode::cli
