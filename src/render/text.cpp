#include "render/text.hpp"

#include <stb_easy_font.h>

#include <algorithm>
#include <cstring>
#include <vector>

namespace raycode::detail {

namespace {

// stb_easy_font's units: digits and capitals span 7 rows from the top of the line.
constexpr uint32_t kCapHeight = 7;
// A quad is 4 vertices of 16 bytes; no character of the font has more than 32 quads.
constexpr size_t kBytesPerChar = 32 * 4 * 16;

}  // namespace

std::string printable_text(std::string_view text) {
  std::string s(text);
  for (char& c : s)
    if (c < 32 || c > 126) c = '?';  // also newlines: one line only
  return s;
}

uint32_t text_width(std::string_view text, uint32_t scale) {
  std::string s = printable_text(text);
  return uint32_t(stb_easy_font_width(s.data())) * scale;
}

uint32_t text_height(uint32_t scale) {
  return kCapHeight * scale;
}

void fill_rect(Image& image, int64_t x0, int64_t y0, int64_t x1, int64_t y1, Rgb8 colour) {
  x0 = std::max<int64_t>(x0, 0);
  y0 = std::max<int64_t>(y0, 0);
  x1 = std::min<int64_t>(x1, image.width);
  y1 = std::min<int64_t>(y1, image.height);
  for (int64_t y = y0; y < y1; ++y)
    for (int64_t x = x0; x < x1; ++x) {
      uint8_t* p = &image.rgb[(size_t(y) * image.width + size_t(x)) * 3];
      p[0] = colour[0], p[1] = colour[1], p[2] = colour[2];
    }
}

void draw_text(Image& image, int64_t x, int64_t y, std::string_view text, uint32_t scale,
               Rgb8 colour) {
  std::string s = printable_text(text);
  std::vector<char> buf((s.size() + 1) * kBytesPerChar);
  const int quads = stb_easy_font_print(0.f, 0.f, s.data(), nullptr, buf.data(), int(buf.size()));
  const int64_t k = scale;
  for (int q = 0; q < quads; ++q) {
    // Vertices 0 and 2 are opposite corners: (x0, y0) and (x1, y1), in whole font units.
    float v0[2], v2[2];
    std::memcpy(v0, buf.data() + size_t(q) * 64, sizeof v0);
    std::memcpy(v2, buf.data() + size_t(q) * 64 + 32, sizeof v2);
    fill_rect(image, x + int64_t(v0[0]) * k, y + int64_t(v0[1]) * k, x + int64_t(v2[0]) * k,
              y + int64_t(v2[1]) * k, colour);
  }
}

}  // namespace raycode::detail
