#include "raycode/method.hpp"

#include <fmt/format.h>

#include <array>
#include <utility>

#include "raycode/core/error.hpp"

namespace raycode {
namespace {

constexpr std::array<std::pair<Method, std::string_view>, kMethodCount> kMethods = {{
#define RAYCODE_METHOD_ROW(name, id, ...) {Method::name, id},
    RAYCODE_METHODS(RAYCODE_METHOD_ROW)
#undef RAYCODE_METHOD_ROW
}};

std::string joined_ids() {
  std::string s;
  for (const auto& [m, id] : kMethods) s += (s.empty() ? "" : ", ") + std::string(id);
  return s;
}

}  // namespace

std::string_view method_id(Method m) {
  for (const auto& [mm, id] : kMethods)
    if (mm == m) return id;
  return "?";
}

std::string_view family_id(Family f) {
  switch (f) {
    case Family::Reference: return "reference";
    case Family::Stack: return "stack";
    case Family::Naive: return "naive";
    case Family::Skip: return "skip";
    case Family::Raycode: return "raycode";
    case Family::Trail: return "trail";
    case Family::Automaton: return "automaton";
  }
  return "?";
}

std::string_view child_order_id(ChildOrder o) {
  switch (o) {
    case ChildOrder::None: return "none";
    case ChildOrder::Distance: return "distance";
    case ChildOrder::Axis: return "axis";
    case ChildOrder::Geometry: return "geometry";
    case ChildOrder::Fixed: return "fixed";
    case ChildOrder::Random: return "random";
  }
  return "?";
}

std::string_view traversal_state_id(TraversalState s) {
  switch (s) {
    case TraversalState::None: return "none";
    case TraversalState::Stack: return "stack";
    case TraversalState::ShortStack: return "short-stack";
    case TraversalState::Trail: return "trail";
    case TraversalState::ParentLinks: return "parent-links";
    case TraversalState::SkipLinks: return "skip-links";
  }
  return "?";
}

std::string_view runs_id(Runs r) { return r == Runs::Both ? "both" : "gpu-only"; }

MethodInfo method_info(Method m) {
  if (!is_known(m)) throw_unknown_method(m);
  const MethodRow row = method_row(m);
  return {method_id(m),         family_id(row.family),         layout_id(row.layout),
          row.width,            child_order_id(row.order),     traversal_state_id(row.state),
          row.state_bytes,      is_stackless(m),               runs_id(row.runs)};
}

std::string_view method_family(Method m) { return method_info(m).family; }

Method parse_method(std::string_view id) {
  for (const auto& [m, mid] : kMethods)
    if (mid == id) return m;
  throw Error(fmt::format("unknown method '{}' (valid: {}, all)", id, joined_ids()));
}

void throw_unknown_method(Method m) {
  throw Error(fmt::format("unknown method {} (valid: 0..{})", static_cast<int>(m), kMethodCount - 1));
}

std::string_view layout_id(Layout l) { return layout_name(l); }

std::vector<Method> all_methods() {
  std::vector<Method> v;
  for (const auto& [m, id] : kMethods) v.push_back(m);
  return v;
}

void check_runs_on(Method m, Device d) {
  if (!runs_on(m, d))
    throw Error(fmt::format("method '{}' runs on the GPU only (--device gpu)", method_id(m)));
}

std::vector<Method> methods_on(Device d) {
  std::vector<Method> v;
  for (const auto& [m, id] : kMethods)
    if (runs_on(m, d)) v.push_back(m);
  return v;
}

std::vector<Method> parse_method_list(std::string_view list) {
  if (list == "all") return all_methods();
  std::vector<Method> v;
  size_t start = 0;
  while (start <= list.size()) {
    size_t end = list.find(',', start);
    if (end == std::string_view::npos) end = list.size();
    v.push_back(parse_method(list.substr(start, end - start)));
    start = end + 1;
  }
  return v;
}

std::string_view builder_id(Builder b) {
  switch (b) {
    case Builder::Sah: return "sah";
    case Builder::Median: return "median";
    case Builder::Sbvh: return "sbvh";
  }
  return "?";
}

Builder parse_builder(std::string_view id) {
  if (id == "sah") return Builder::Sah;
  if (id == "median") return Builder::Median;
  if (id == "sbvh") return Builder::Sbvh;
  throw Error(fmt::format("unknown builder '{}' (valid: sah, median, sbvh)", id));
}

std::string_view hit_mode_id(HitMode m) { return m == HitMode::Closest ? "closest" : "any"; }

HitMode parse_hit_mode(std::string_view id) {
  if (id == "closest") return HitMode::Closest;
  if (id == "any") return HitMode::Any;
  throw Error(fmt::format("unknown mode '{}' (valid: closest, any)", id));
}

}  // namespace raycode
