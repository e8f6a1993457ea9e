#pragma once
// Private to the renderer (src/render/): text rasterised into an Image (stb_easy_font's quads,
// each an axis-aligned rectangle of font units, filled at an integer scale).
#include <cstdint>
#include <string>
#include <string_view>

#include "raycode/image.hpp"
#include "render/colour_map.hpp"

namespace raycode::detail {

// The text as stb_easy_font may be given it: one line of printable ASCII (others become '?',
// since the font indexes its table by the character code).
std::string printable_text(std::string_view text);

// The extent of one line at `scale` pixels per font unit: the advance of its characters, and the
// height of a line (the cap height, digits and capitals; descenders go below it).
uint32_t text_width(std::string_view text, uint32_t scale);
uint32_t text_height(uint32_t scale);

// Draws one line with its top-left corner at (x, y) in `colour`, clipped to the image.
void draw_text(Image& image, int64_t x, int64_t y, std::string_view text, uint32_t scale,
               Rgb8 colour);

// Fills the rectangle [x0, x1) × [y0, y1), clipped to the image.
void fill_rect(Image& image, int64_t x0, int64_t y0, int64_t x1, int64_t y1, Rgb8 colour);

}  // namespace raycode::detail
