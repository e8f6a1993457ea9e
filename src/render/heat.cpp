// The counters a heat map shows, and its default scale.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <tuple>

#include "raycode/core/error.hpp"
#include "raycode/render.hpp"
#include "raycode/stats.hpp"

namespace raycode {
namespace {

constexpr std::array<std::tuple<HeatQuantity, std::string_view, std::string_view>, 3> kQuantities =
    {{
        {HeatQuantity::BoxTests, "box_tests", "box tests / ray"},
        {HeatQuantity::NodeVisits, "node_visits", "node visits / ray"},
        {HeatQuantity::TriTests, "tri_tests", "tri tests / ray"},
    }};

}  // namespace

std::string_view heat_quantity_id(HeatQuantity q) {
  for (const auto& [qq, id, label] : kQuantities)
    if (qq == q) return id;
  return "?";
}

std::string_view heat_quantity_label(HeatQuantity q) {
  for (const auto& [qq, id, label] : kQuantities)
    if (qq == q) return label;
  return "?";
}

HeatQuantity parse_heat_quantity(std::string_view id) {
  for (const auto& [q, qid, label] : kQuantities)
    if (qid == id) return q;
  throw Error(
      fmt::format("unknown heat quantity '{}' (valid: box_tests, node_visits, tri_tests)", id));
}

uint32_t heat_value(const RayCounters& c, HeatQuantity q) {
  switch (q) {
    case HeatQuantity::BoxTests:
      return c.box_tests;
    case HeatQuantity::NodeVisits:
      return c.node_visits;
    case HeatQuantity::TriTests:
      return c.tri_tests;
  }
  throw Error(fmt::format("unknown heat quantity {}", static_cast<int>(q)));
}

float heat_scale_max(std::span<const uint32_t> values) {
  return std::max(1.f, float(percentile(values, 0.99)));
}

}  // namespace raycode
