#pragma once
// 8-bit RGB images and their PNG files (the renderer's output, render.hpp). Host only.
#include <cstdint>
#include <string>
#include <vector>

namespace raycode {

// 8-bit sRGB, row-major, top row first, 3 bytes per pixel: rgb.size() == 3·width·height.
struct Image {
  uint32_t width = 0, height = 0;
  std::vector<uint8_t> rgb;
};

// Throws Error unless a width × height RGB image fits a PNG file that write_png can encode:
// both positive, and the filtered rows ((3·width + 1)·height bytes) within stb_image_write's
// int sizes. For checking the size of an output up front.
void check_png_size(uint64_t width, uint64_t height);

// PNG (8-bit RGB) encoded in memory, then written whole through file_io.hpp (PendingFile): a
// failed write is an Error naming the path and leaves no partial file. Throws Error for an
// image whose rgb does not hold 3·width·height bytes or past check_png_size.
// check_output_path (file_io.hpp) checks `path` before long work.
void write_png(const std::string& path, const Image& image);

}  // namespace raycode
