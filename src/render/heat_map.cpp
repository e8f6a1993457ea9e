// Heat maps of per-pixel counters with their colour bar (render.hpp).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "raycode/core/error.hpp"
#include "raycode/render.hpp"
#include "render/colour_map.hpp"
#include "render/text.hpp"

namespace raycode {
namespace {

using detail::colour_map;
using detail::draw_text;
using detail::fill_rect;
using detail::Rgb8;
using detail::text_height;
using detail::text_width;

constexpr Rgb8 kPaper{255, 255, 255};
constexpr Rgb8 kInk{0, 0, 0};

// The tick labels are given the width of this many digits, so that the bar's width depends on
// the height and the label only (heat maps of one size line up whatever their scales).
constexpr std::string_view kTickLabelReserve = "00000000";

// The colour bar's geometry for an image of `height` rows, in pixels; u is the pixel size of one
// font unit (the text grows with the image so that it stays legible at the same relative size).
struct BarLayout {
  uint32_t u, margin, gradient_x, gradient_w, label_y, gradient_top, gradient_bottom, tick_x,
      text_x, width;
};

BarLayout bar_layout(uint32_t height, std::string_view label) {
  BarLayout b;
  b.u = std::clamp<uint32_t>(height / 240, 1, 8);
  const uint32_t u = b.u;
  b.margin = 6 * u;
  b.gradient_x = b.margin;
  b.gradient_w = 12 * u;
  b.label_y = b.margin;
  // Below the label (9 units with descenders) and a gap, with half a tick label above the top.
  b.gradient_top = b.label_y + 9 * u + 4 * u + text_height(u) / 2;
  const uint32_t bottom_room = b.margin + text_height(u) / 2;
  b.gradient_bottom = height > bottom_room ? height - bottom_room : 0;  // inclusive
  b.tick_x = b.gradient_x + b.gradient_w;
  b.text_x = b.tick_x + 5 * u;
  const uint32_t ticks_w = b.text_x + text_width(kTickLabelReserve, u);
  const uint32_t label_w = b.margin + text_width(label, u);
  b.width = std::max(ticks_w, label_w) + b.margin;
  return b;
}

// The round step for about five ticks on [0, scale_max]: 1, 2, 2.5 or 5 times a power of ten.
double tick_step(double scale_max) {
  const double target = scale_max / 5.0;
  const double p = std::pow(10.0, std::floor(std::log10(target)));
  for (double m : {1.0, 2.0, 2.5, 5.0})
    if (m * p >= target * (1 - 1e-9)) return m * p;
  return 10.0 * p;
}

// Whole numbers as they are (counters are integers); others with three significant digits.
std::string tick_text(double v) {
  if (v == std::floor(v) && v < 1e7) return fmt::format("{}", int64_t(v));
  return fmt::format("{:.3g}", v);
}

}  // namespace

uint32_t heat_bar_width(uint32_t height, std::string_view label) {
  return bar_layout(height, label).width;
}

Image render_heat_map(std::span<const uint32_t> values, uint32_t width, uint32_t height,
                      float scale_max, std::string_view label) {
  if (width == 0 || height == 0)
    throw Error(fmt::format("heat map: a {}x{} image is empty", width, height));
  if (values.size() != uint64_t(width) * height)
    throw Error(fmt::format("heat map: {} values for a {}x{} image", values.size(), width, height));
  if (!(std::isfinite(scale_max) && scale_max > 0.f))
    throw Error(
        fmt::format("heat map: the scale maximum must be finite and positive, not {}", scale_max));
  const BarLayout bar = bar_layout(height, label);
  Image img;
  img.width = width + bar.width;
  img.height = height;
  img.rgb.assign(size_t(img.width) * height * 3, 255);
  for (uint32_t y = 0; y < height; ++y)
    for (uint32_t x = 0; x < width; ++x) {
      const Rgb8 c = colour_map(float(values[size_t(y) * width + x]) / scale_max);
      uint8_t* p = &img.rgb[(size_t(y) * img.width + x) * 3];
      p[0] = c[0], p[1] = c[1], p[2] = c[2];
    }
  const int64_t x0 = width;  // the bar's left edge
  fill_rect(img, x0, 0, img.width, height, kPaper);
  draw_text(img, x0 + bar.margin, bar.label_y, label, bar.u, kInk);
  if (bar.gradient_bottom <= bar.gradient_top) return img;  // too low for a gradient
  const int64_t top = bar.gradient_top, bottom = bar.gradient_bottom, span = bottom - top;
  // A one-pixel frame, then the gradient: the bottom row is 0 (the map's first colour), the top
  // row scale_max (its last).
  fill_rect(img, x0 + bar.gradient_x - 1, top - 1, x0 + bar.tick_x + 1, bottom + 2, kInk);
  for (int64_t y = top; y <= bottom; ++y)
    fill_rect(img, x0 + bar.gradient_x, y, x0 + bar.tick_x, y + 1,
              colour_map(float(bottom - y) / float(span)));
  // Ticks from the bottom at round steps, and scale_max at the top; a round tick within half a
  // step of the top one, or whose label would overlap a neighbour's, is left out.
  const double step = tick_step(scale_max);
  const int64_t min_gap = text_height(bar.u) + 2 * bar.u;
  auto tick_y = [&](double v) { return bottom - int64_t(std::lround(v / scale_max * span)); };
  auto draw_tick = [&](double v) {
    const int64_t y = tick_y(v);
    fill_rect(img, x0 + bar.tick_x, y - (bar.u - 1) / 2, x0 + bar.tick_x + 3 * bar.u,
              y - (bar.u - 1) / 2 + bar.u, kInk);
    draw_text(img, x0 + bar.text_x, y - text_height(bar.u) / 2, tick_text(v), bar.u, kInk);
  };
  int64_t last_y = INT64_MAX;
  for (int k = 0;; ++k) {
    const double v = k * step;
    if (v > scale_max - 0.5 * step) break;
    const int64_t y = tick_y(v);
    if (y - tick_y(scale_max) < min_gap) break;
    if (last_y - y < min_gap) continue;
    draw_tick(v);
    last_y = y;
  }
  draw_tick(scale_max);
  return img;
}

}  // namespace raycode
