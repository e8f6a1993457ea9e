// raycode info SCENE [--builder sah|median|sbvh|all] [--epo] [--json FILE]
#include <fmt/format.h>

#include <chrono>
#include <nlohmann/json.hpp>

#include "common.hpp"
#include "raycode/core/error.hpp"

namespace raycode::cli {
namespace {

struct InfoArgs {
  std::string scene = kDefaultScene;
  std::string builder = "sah";
  bool epo = false;
  std::string json;
  std::string threads_list;  // empty: no extra timing
  uint32_t repeat = 3;
};

// Best-of-`repeat` wall time of the builder alone on `threads` threads (0 = all cores).
double time_build(const Scene& scene, Builder b, uint32_t threads, uint32_t repeat) {
  double best = 1e300;
  for (uint32_t r = 0; r < std::max(1u, repeat); ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    BinaryTree t;
    switch (b) {
      case Builder::Sah: {
        SahConfig c;
        c.threads = threads;
        t = build_sah(scene.triangles, c);
        break;
      }
      case Builder::Sbvh: {
        SbvhConfig c;
        c.sah.threads = threads;
        t = build_sbvh(scene.triangles, c);
        break;
      }
      case Builder::Median: {
        MedianConfig c;
        c.threads = threads;
        t = build_median(scene.triangles, c);
        break;
      }
    }
    best = std::min(best, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  return best;
}

// Bytes of every layout of the table (layout_id.hpp) in an accel, by layout id: nodes only, the
// wide leaf blocks (wide-blocks) being the wide layouts' triangle data. A layout that was not
// made, or is past its limits, has 0.
std::vector<std::pair<std::string, uint64_t>> layout_bytes_by_id(const Accel& acc) {
  std::vector<std::pair<std::string, uint64_t>> v;
  for_each_layout([&](auto tag) {
    constexpr Layout l = decltype(tag)::value;
    v.push_back({layout_name(l), uint64_t(acc.nodes<l>().size()) * node_bytes(l)});
  });
  return v;
}

int run_info(const InfoArgs& a) {
  std::vector<Builder> builders;
  if (a.builder == "all") builders = {Builder::Sah, Builder::Median, Builder::Sbvh};
  else builders = {parse_builder(a.builder)};
  std::vector<uint32_t> threads_list;
  if (!a.threads_list.empty()) threads_list = parse_threads_list(a.threads_list);
  if (!a.json.empty()) check_outputs({{"--json", a.json}}, scene_inputs(a.scene, "scene"));
  const Scene scene = load_scene_cli(a.scene);
  const Box3f b = scene.bounds();
  fmt::print("scene      {}\n", scene.name);
  fmt::print("triangles  {}\n", scene.triangles.size());
  if (b.is_empty()) fmt::print("bounds     empty\n");
  else fmt::print("bounds     ({:g}, {:g}, {:g}) .. ({:g}, {:g}, {:g})\n", b.lo.x, b.lo.y, b.lo.z, b.hi.x, b.hi.y, b.hi.z);
  nlohmann::json j = {{"scene", scene.name}, {"triangles", scene.triangles.size()}};
  if (!b.is_empty()) j["bounds"] = {{b.lo.x, b.lo.y, b.lo.z}, {b.hi.x, b.hi.y, b.hi.z}};
  j["builders"] = nlohmann::json::array();
  fmt::print("\n{:<8} {:>10} {:>9} {:>9} {:>6} {:>9} {:>10}{}\n", "builder", "build ms", "nodes", "leaves",
             "depth", "refs", "SAH cost", a.epo ? fmt::format(" {:>9}", "EPO") : "");
  std::vector<std::pair<Builder, Accel>> accels;
  for (Builder bd : builders) {
    Accel acc = build_accel_cli(scene, bd, all_methods(), a.epo);
    const TreeStats& s = acc.stats;
    fmt::print("{:<8} {:>10.1f} {:>9} {:>9} {:>6} {:>9} {:>10.3f}{}\n", builder_id(bd), s.build_ms, s.nodes,
               s.leaves, s.depth, s.refs, s.sah_cost, a.epo ? fmt::format(" {:>9.3f}", s.epo) : "");
    nlohmann::json jb = {{"builder", builder_id(bd)}, {"build_ms", s.build_ms}, {"nodes", s.nodes},
                         {"leaves", s.leaves},       {"depth", s.depth},       {"refs", s.refs},
                         {"max_leaf_refs", s.max_leaf_refs}, {"sah_cost", s.sah_cost}};
    if (a.epo) jb["epo"] = s.epo;
    jb["peak_bytes"] = s.peak_bytes;
    if (!a.threads_list.empty()) {
      // The builder alone, best of --repeat, per thread count (median is single-threaded).
      jb["build_ms_by_threads"] = nlohmann::json::object();
      std::string line;
      for (uint32_t th : threads_list) {
        const double ms = time_build(scene, bd, th, a.repeat);
        const std::string key = th == 0 ? "all" : std::to_string(th);
        jb["build_ms_by_threads"][key] = ms;
        line += fmt::format("  {} thread{}: {:.1f} ms", key, th == 1 ? "" : "s", ms);
      }
      fmt::print("{:<8} build time (best of {}){}\n", "", a.repeat, line);
    }
    jb["layout_bytes"] = nlohmann::json::object();
    for (const auto& [id, bytes] : layout_bytes_by_id(acc)) jb["layout_bytes"][id] = bytes;
    jb["triangle_bytes"] = acc.ref_tris.size() * sizeof(Triangle) + acc.ref_prims.size() * sizeof(uint32_t);
    j["builders"].push_back(jb);
    accels.emplace_back(bd, std::move(acc));
  }
  fmt::print("\nbytes per layout (nodes only; + {} B per reference for triangles and prim ids)\n",
             sizeof(Triangle) + sizeof(uint32_t));
  fmt::print("{:<22}", "layout");
  for (const auto& [bd, acc] : accels) fmt::print(" {:>14}", builder_id(bd));
  fmt::print("\n");
  for (size_t k = 0; k < kLayoutCount - 1; ++k) {
    fmt::print("{:<22}", layout_bytes_by_id(accels.front().second)[k].first);
    for (const auto& [bd, acc] : accels) fmt::print(" {:>14}", layout_bytes_by_id(acc)[k].second);
    fmt::print("\n");
  }
  // The method table's columns, one object per method (brute first).
  j["methods"] = nlohmann::json::array();
  for (Method m : all_methods()) {
    nlohmann::json jm = {{"id", method_id(m)}};
    jm.update(method_info_json(m));
    j["methods"].push_back(jm);
  }
  if (!a.json.empty()) write_json_file(a.json, j.dump(2));
  return 0;
}

}  // namespace

Command add_info_command(CLI::App& app) {
  auto args = std::make_shared<InfoArgs>();
  CLI::App* sub = app.add_subcommand("info", "Scene and BVH statistics per builder");
  add_file_option(sub, "scene", args->scene, "Scene: proc:NAME[:SIZE] or a file (default proc:atrium)");
  sub->add_option("--builder", args->builder, "sah, median, sbvh or all (default sah)");
  sub->add_flag("--epo", args->epo, "Also compute EPO (a second pass over the tree)");
  add_file_option(sub, "--json", args->json, "Write the statistics as JSON to this file");
  sub->add_option("--threads-list", args->threads_list,
                  "Also time each builder alone on these thread counts, e.g. 1,2,all");
  add_count_option(sub, "--repeat", args->repeat, "Builds per timing; the best counts (default 3)",
                   1, kMaxRepeats);
  return {sub, [args] { return run_info(*args); }};
}

}  // namespace raycode::cli
