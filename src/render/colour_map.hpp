#pragma once
// Private to the renderer (src/render/): the heat maps' colour map.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

namespace raycode::detail {

using Rgb8 = std::array<uint8_t, 3>;

// Viridis (van der Walt and Smith, matplotlib 2.0's default map): perceptually uniform and
// monotonic in lightness, so equal steps of a counter read as equal steps of brightness, also in
// greyscale and for the common colour-vision deficiencies. Nine samples at t = k/8, sRGB.
inline constexpr std::array<std::array<float, 3>, 9> kViridis = {{
    {0.2670f, 0.0049f, 0.3294f},
    {0.2788f, 0.1755f, 0.4834f},
    {0.2297f, 0.3224f, 0.5457f},
    {0.1727f, 0.4488f, 0.5579f},
    {0.1276f, 0.5669f, 0.5506f},
    {0.1579f, 0.6838f, 0.5017f},
    {0.3692f, 0.7889f, 0.3829f},
    {0.6785f, 0.8637f, 0.1895f},
    {0.9932f, 0.9062f, 0.1439f},
}};

// The colour of t ∈ [0, 1] (clamped; NaN as 0): linear between the two nearest samples.
inline Rgb8 colour_map(float t) {
  t = t > 0.f ? std::min(t, 1.f) : 0.f;
  const float x = t * float(kViridis.size() - 1);
  const size_t k = std::min(size_t(x), kViridis.size() - 2);
  const float f = x - float(k);
  Rgb8 out;
  for (int c = 0; c < 3; ++c) {
    const float v = kViridis[k][c] + (kViridis[k + 1][c] - kViridis[k][c]) * f;
    out[c] = uint8_t(std::lround(std::clamp(v, 0.f, 1.f) * 255.f));
  }
  return out;
}

}  // namespace raycode::detail
