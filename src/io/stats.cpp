#include "raycode/stats.hpp"

#include "raycode/trace.hpp"

#include <tbb/info.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <vector>

namespace raycode {

uint32_t percentile(std::span<const uint32_t> values, double q) {
  if (values.empty()) return 0;
  std::vector<uint32_t> v(values.begin(), values.end());
  // Nearest rank: the smallest value with at least q·n values at or below it.
  const double rank = std::ceil(std::clamp(q, 0.0, 1.0) * double(v.size()));
  const size_t k = rank < 1 ? 0 : size_t(rank) - 1;
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

CounterSummary summarize_counters(std::span<const RayCounters> c, std::span<const uint32_t> oracle) {
  CounterSummary s;
  if (c.empty()) return s;
  double nv = 0, bt = 0, tt = 0, ps = 0, beside = 0, behind = 0, beyond = 0;
  std::vector<uint32_t> box(c.size()), node(c.size());
  for (size_t i = 0; i < c.size(); ++i) {
    nv += c[i].node_visits;
    bt += c[i].box_tests;
    tt += c[i].tri_tests;
    ps += c[i].parent_steps;
    beside += c[i].box_beside;
    behind += c[i].box_behind;
    beyond += c[i].box_beyond;
    box[i] = c[i].box_tests;
    node[i] = c[i].node_visits;
  }
  const double n = double(c.size());
  s.node_visits = nv / n;
  s.box_tests = bt / n;
  s.tri_tests = tt / n;
  s.parent_steps = ps / n;
  s.box_beside = beside / n;
  s.box_behind = behind / n;
  s.box_beyond = beyond / n;
  s.box_entered = (bt - beside - behind - beyond) / n;
  if (!oracle.empty()) {
    double o = 0;
    for (uint32_t x : oracle) o += x;
    s.oracle = o / double(oracle.size());
    if (*s.oracle > 0) s.box_tests_per_oracle = s.box_tests / *s.oracle;
  }
  s.box_tests_p50 = percentile(box, 0.5);
  s.box_tests_p90 = percentile(box, 0.9);
  s.box_tests_p99 = percentile(box, 0.99);
  s.node_visits_p50 = percentile(node, 0.5);
  s.node_visits_p90 = percentile(node, 0.9);
  s.node_visits_p99 = percentile(node, 0.99);
  return s;
}

RunStats accel_run_stats(const Accel& a, Method m, bool with_epo) {
  RunStats s;
  s.triangles = a.triangle_count;
  s.builder = std::string(builder_id(a.builder));
  s.method = std::string(method_id(m));
  s.build_ms = a.stats.build_ms;
  s.nodes = a.layout_nodes(m);
  s.bytes = a.layout_bytes(m);
  s.triangle_bytes = a.triangle_bytes(m);
  if (wide_width(m) != 0) {
    s.isa = std::string(wide_isa_id(best_wide_isa()));
    s.collapse_ms = a.layout_ms(m);
  }
  s.refs = a.stats.refs;
  s.sah_cost = a.stats.sah_cost;
  s.tree_cut_at_wide_leaves = a.cut_at_wide_leaves;
  if (with_epo) s.epo = a.stats.epo;
  return s;
}

nlohmann::json to_json(const CounterSummary& s) {
  nlohmann::json j = {
      {"node_visits", s.node_visits},
      {"box_tests", s.box_tests},
      {"tri_tests", s.tri_tests},
      {"parent_steps", s.parent_steps},
      {"box_entered", s.box_entered},
      {"box_beside", s.box_beside},
      {"box_behind", s.box_behind},
      {"box_beyond", s.box_beyond},
      {"oracle", s.oracle ? nlohmann::json(*s.oracle) : nlohmann::json()},
      {"box_tests_per_oracle", s.box_tests_per_oracle ? nlohmann::json(*s.box_tests_per_oracle) : nlohmann::json()},
      {"box_tests_p50", s.box_tests_p50},
      {"box_tests_p90", s.box_tests_p90},
      {"box_tests_p99", s.box_tests_p99},
      {"node_visits_p50", s.node_visits_p50},
      {"node_visits_p90", s.node_visits_p90},
      {"node_visits_p99", s.node_visits_p99},
  };
  return j;
}

nlohmann::json to_json(const RunStats& s) {
  nlohmann::json j = {
      {"scene", s.scene},         {"triangles", s.triangles}, {"builder", s.builder},
      {"method", s.method},       {"mode", s.mode},           {"device", s.device},
      {"threads", s.threads},     {"rays", s.rays},           {"seconds", s.seconds},
      {"repeats", s.repeats},     {"rays_per_s", s.rays_per_s()},
      {"build_ms", s.build_ms},   {"nodes", s.nodes},         {"bytes", s.bytes},
      {"sah_cost", s.sah_cost},   {"refs", s.refs},           {"triangle_bytes", s.triangle_bytes},
      {"isa", s.isa.empty() ? nlohmann::json() : nlohmann::json(s.isa)},
  };
  if (!s.method_requested.empty()) j["method_requested"] = s.method_requested;
  if (s.epo) j["epo"] = *s.epo;
  if (s.collapse_ms) j["collapse_ms"] = *s.collapse_ms;
  if (s.tree_cut_at_wide_leaves) j["tree_cut_at_wide_leaves"] = true;
  if (s.counters) j["counters"] = to_json(*s.counters);
  return j;
}

std::string cpu_device_name() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) != 0) continue;
    const size_t colon = line.find(':');
    if (colon == std::string::npos) break;
    size_t b = line.find_first_not_of(" \t", colon + 1);
    return "cpu: " + (b == std::string::npos ? std::string("unknown") : line.substr(b));
  }
  return "cpu: unknown";
}

uint32_t resolve_threads(uint32_t threads) {
  return threads ? threads : static_cast<uint32_t>(tbb::info::default_concurrency());
}

}  // namespace raycode
