#pragma once
// The traversal methods' stable string ids (from the table in traverse/method_id.hpp), the
// builders and the hit modes. Host only.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "raycode/traverse/method_id.hpp"

namespace raycode {

// "stack-dist", ...; "?" for a value outside the table.
std::string_view method_id(Method m);
// Throws raycode::Error naming the valid ids when the id is unknown.
Method parse_method(std::string_view id);
// The one error for a Method value outside the table, whoever meets it (CPU tracer, GPU
// launcher, layout queries): raycode::Error "unknown method N (valid: 0..K)", K = kMethodCount - 1.
[[noreturn]] void throw_unknown_method(Method m);

// The columns of a method's row of RAYCODE_METHODS, as the reports write them
// (docs/methods.md). Vocabularies: family "reference", "stack", "naive", "skip", "raycode",
// "trail", "automaton"; order "none", "distance", "axis", "geometry", "fixed", "random"; state
// "none", "stack", "short-stack", "trail", "parent-links", "skip-links"; runs "both", "gpu-only".
struct MethodInfo {
  std::string_view id;
  std::string_view family;
  std::string_view layout;  // layout_id(layout_of(m))
  uint32_t width = 0;       // children per node; 0 for brute
  std::string_view order;
  std::string_view state;
  uint32_t state_bytes = 0;  // per-ray traversal state besides the current node
  bool stackless = false;    // is_stackless(m)
  std::string_view runs;
};
// Throws throw_unknown_method's Error for a value outside the table.
MethodInfo method_info(Method m);
std::string_view family_id(Family f);
std::string_view child_order_id(ChildOrder o);
std::string_view traversal_state_id(TraversalState s);
std::string_view runs_id(Runs r);
// The family a method belongs to, for grouping in reports (the Family column: family_id).
std::string_view method_family(Method m);
// The id of a layout (the RAYCODE_LAYOUTS table, layout/layout_id.hpp): "bvh32", "skip-fixed",
// ..., "wide8"; "none" for brute's, "?" for a value outside the table.
std::string_view layout_id(Layout l);
// Throws Error "method 'gpu-stack-aila' runs on the GPU only (--device gpu)" unless m runs on d.
void check_runs_on(Method m, Device d);
// Every method, brute first (GPU-only ones included: runs_on says where each runs).
std::vector<Method> all_methods();
// The methods that run on device d (runs_on), in the same order: methods_on(Device::Cpu) is
// every method the CPU tracer accepts.
std::vector<Method> methods_on(Device d);
// "all" → every method; otherwise a comma-separated list of ids.
std::vector<Method> parse_method_list(std::string_view list);

enum class Builder { Sah, Median, Sbvh };
std::string_view builder_id(Builder b);  // "sah", "median", "sbvh"
Builder parse_builder(std::string_view id);

enum class HitMode { Closest, Any };
std::string_view hit_mode_id(HitMode m);  // "closest", "any"
HitMode parse_hit_mode(std::string_view id);

}  // namespace raycode
