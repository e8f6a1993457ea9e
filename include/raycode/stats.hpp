#pragma once
// Run statistics: the stats JSON (docs/formats.md) and the per-ray counter summaries
// (docs/metrics.md). Host only.
#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include <nlohmann/json.hpp>

#include "raycode/accel.hpp"
#include "raycode/traverse/tags.hpp"

namespace raycode {

// Means over all rays of a set, and nearest-rank percentiles.
struct CounterSummary {
  double node_visits = 0, box_tests = 0, tri_tests = 0, parent_steps = 0;
  // box_tests split by outcome (BoxOutcome): they sum to box_tests.
  double box_entered = 0, box_beside = 0, box_behind = 0, box_beyond = 0;
  std::optional<double> oracle;                // closest-hit runs only
  std::optional<double> box_tests_per_oracle;  // mean(box tests) / mean(oracle)
  uint32_t box_tests_p50 = 0, box_tests_p90 = 0, box_tests_p99 = 0;
  uint32_t node_visits_p50 = 0, node_visits_p90 = 0, node_visits_p99 = 0;
};

// oracle may be empty (any-hit runs); otherwise one count per ray.
CounterSummary summarize_counters(std::span<const RayCounters> counters,
                                  std::span<const uint32_t> oracle = {});

// The nearest-rank percentile q ∈ [0, 1] of values (copied and partially sorted); 0 if empty.
uint32_t percentile(std::span<const uint32_t> values, double q);

// One trace run (one method over one ray set).
struct RunStats {
  std::string scene;
  uint64_t triangles = 0;
  std::string builder, method, mode, device;
  // "auto" when the method was choose_method's pick (raycode/trace.hpp); empty when named.
  std::string method_requested;
  uint32_t threads = 0;      // the actual count (never 0)
  uint64_t rays = 0;
  double seconds = 0;        // best of the timed repeats, after one warm-up
  uint32_t repeats = 0;
  double build_ms = 0;
  uint64_t nodes = 0, bytes = 0, refs = 0;  // nodes and bytes of the method's layout
  uint64_t triangle_bytes = 0;  // bytes of the triangle data it reads (Accel::triangle_bytes)
  std::string isa;              // the wide methods' instruction set (WideIsa); empty for others
  std::optional<double> collapse_ms;  // the wide methods: Accel::layout_ms (blocks + collapse)
  bool tree_cut_at_wide_leaves = false;  // Accel::cut_at_wide_leaves
  double sah_cost = 0;
  std::optional<double> epo;
  std::optional<CounterSummary> counters;
  double rays_per_s() const { return seconds > 0 ? double(rays) / seconds : 0.0; }
};

// Fills scene-independent and accel fields: triangles, builder, method, nodes, bytes,
// triangle_bytes, refs, sah_cost, epo (when with_epo), build_ms; for a wide method isa, the
// instruction set Auto resolves to (set it again when another is asked for).
RunStats accel_run_stats(const Accel& accel, Method method, bool with_epo);

nlohmann::json to_json(const CounterSummary& s);
nlohmann::json to_json(const RunStats& s);

// "cpu: <model name>" from /proc/cpuinfo ("cpu: unknown" where it is not readable).
std::string cpu_device_name();
// The number of threads a threads option means (0 = all cores).
uint32_t resolve_threads(uint32_t threads);

}  // namespace raycode
