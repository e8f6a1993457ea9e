#pragma once
// Images of a scene: the shaded view (normal colour × headlight × ambient occlusion) and heat
// maps of the per-ray counters with a colour bar (docs/render.md). Host only.
#include <cstdint>
#include <span>
#include <string_view>

#include "raycode/accel.hpp"
#include "raycode/image.hpp"
#include "raycode/method.hpp"
#include "raycode/raygen.hpp"
#include "raycode/scene.hpp"
#include "raycode/traverse/tags.hpp"

namespace raycode {

// The counter a heat map shows (traverse/tags.hpp, docs/metrics.md).
enum class HeatQuantity { BoxTests, NodeVisits, TriTests };
std::string_view heat_quantity_id(HeatQuantity q);      // "box_tests", "node_visits", "tri_tests"
HeatQuantity parse_heat_quantity(std::string_view id);  // throws Error naming the valid ids
uint32_t heat_value(const RayCounters& c, HeatQuantity q);
// The colour bar's label of a quantity: "box tests / ray", "node visits / ray", "tri tests / ray".
std::string_view heat_quantity_label(HeatQuantity q);

struct ShadeOptions {
  Method method = Method::StackDist;  // traces the primary and AO rays
  uint32_t ao_samples = 16;           // per pixel; 0 = no ambient occlusion
  float ao_distance = 0.f;            // 0: default_ao_distance(bounds) (raygen.hpp)
  uint64_t seed = 1;
  uint32_t threads = 0;
};

// One ray per pixel (primary_rays of cam, pixel centres), closest hit through trace() with
// options.method. A hit's colour is its geometric normal n turned toward the viewer as
// 0.5 + 0.5·n, times the headlight term |cos| between n and the ray, times the ambient
// visibility: the fraction of ao_samples cosine-weighted rays (generate_rays' ao rays: the same
// sampling and start offset, any hit up to ao_distance, traced with the method) that escape.
// Linear values are encoded as sRGB; misses get a fixed background colour. Deterministic for the
// same inputs and seed at any thread count. Throws Error for an accel not built from scene, a
// bad camera or size (primary_rays' errors; width·height·max(1, ao_samples) <= 2^31 rays), a
// negative or non-finite ao_distance and the method errors of trace().
Image render_shaded(const Scene& scene, const Accel& accel, const Camera& cam, uint32_t width,
                    uint32_t height, const ShadeOptions& options = {});

// A heat map of per-pixel values (row-major, width·height of them) on the scale [0, scale_max]
// (values above it saturate) in a perceptual colour map (viridis), with a colour bar appended on
// the right: the gradient, tick labels from 0 to scale_max at round steps, and `label` above it
// (stb_easy_font; characters outside printable ASCII drawn as '?'). The image is
// (width + heat_bar_width(height, label)) × height. Throws Error when values.size() is not
// width·height, for a zero width or height, or a scale_max that is not finite and positive.
Image render_heat_map(std::span<const uint32_t> values, uint32_t width, uint32_t height,
                      float scale_max, std::string_view label);
// The width in pixels of the colour bar render_heat_map appends (it depends on the height, which
// sets the text size, and on the label).
uint32_t heat_bar_width(uint32_t height, std::string_view label);
// The default scale of a heat map: the 99th percentile of the values (nearest rank, stats.hpp's
// percentile), at least 1.
float heat_scale_max(std::span<const uint32_t> values);

}  // namespace raycode
