#include "raycode/method.hpp"

#include <fmt/format.h>

#include <array>
#include <utility>

#include "raycode/core/error.hpp"

namespace raycode {
namespace {

constexpr std::array<std::pair<Method, std::string_view>, kMethodCount> kMethods = {{
#define RAYCODE_METHOD_ROW(name, id, layout, runs) {Method::name, id},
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

std::string_view method_family(Method m) {
  switch (m) {
    case Method::Brute: return "reference";
    case Method::StackDist:
    case Method::StackAxis:
    case Method::GpuStackAila: return "stack";
    case Method::StackNaive:
    case Method::StackRandom: return "naive";
    case Method::SkipFixed:
    case Method::SkipRandom: return "skip";
    case Method::RaycodeAxis:
    case Method::RaycodeGeo:
    case Method::RaycodeSib: return "raycode";
    case Method::RaycodeTrail:
    case Method::DistTrail:
    case Method::DistTrailShort: return "trail";
    case Method::Hapala: return "automaton";
    case Method::Wide4Stack:
    case Method::Wide8Stack:
    case Method::Wide4Raycode:
    case Method::Wide8Raycode: return "wide";
  }
  throw_unknown_method(m);
}

Method parse_method(std::string_view id) {
  for (const auto& [m, mid] : kMethods)
    if (mid == id) return m;
  throw Error(fmt::format("unknown method '{}' (valid: {}, all)", id, joined_ids()));
}

void throw_unknown_method(Method m) {
  throw Error(fmt::format("unknown method {} (valid: 0..{})", static_cast<int>(m), kMethodCount - 1));
}

std::string_view layout_id(Layout l) {
  switch (l) {
    case Layout::None: return "none";
    case Layout::Bvh32: return "bvh32";
    case Layout::SkipFixed: return "skip-fixed";
    case Layout::SkipRandom: return "skip-random";
    case Layout::RaycodeAxis: return "raycode-axis";
    case Layout::RaycodeGeo: return "raycode-geo";
    case Layout::RaycodeSib: return "raycode-sib";
    case Layout::Aila64: return "aila64";
    case Layout::Wide4: return "wide4";
    case Layout::Wide8: return "wide8";
  }
  return "?";
}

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
