// PNG files through stb_image_write (the one translation unit with its implementation; static,
// so a program that links raycode may carry its own copy of stb).
#include <fmt/format.h>

#include <climits>
#include <string>

#include "raycode/core/error.hpp"
#include "raycode/file_io.hpp"
#include "raycode/image.hpp"

#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STB_IMAGE_WRITE_STATIC
#define STBI_WRITE_NO_STDIO
#include <stb_image_write.h>

namespace raycode {

namespace {

// stb_image_write counts bytes in int; the filtered rows are kept below half of INT_MAX so that
// the zlib stream (at worst a little larger than its input) fits as well.
constexpr uint64_t kMaxPngRowBytes = uint64_t(1) << 30;

void append(void* context, void* data, int size) {
  static_cast<std::string*>(context)->append(static_cast<const char*>(data), size_t(size));
}

}  // namespace

void check_png_size(uint64_t width, uint64_t height) {
  if (width == 0 || height == 0)
    throw Error(
        fmt::format("a {}x{} image is empty: width and height must be positive", width, height));
  if (width > kMaxPngRowBytes || height > kMaxPngRowBytes ||
      (3 * width + 1) * height > kMaxPngRowBytes)
    throw Error(
        fmt::format("a {}x{} image is too large for a PNG file (limit {} MiB of pixel rows)", width,
                    height, kMaxPngRowBytes >> 20));
}

void write_png(const std::string& path, const Image& image) {
  check_png_size(image.width, image.height);
  if (image.rgb.size() != uint64_t(image.width) * image.height * 3)
    throw Error(fmt::format("{}: image data holds {} bytes, not 3 x {} x {}", path,
                            image.rgb.size(), image.width, image.height));
  std::string png;
  if (!stbi_write_png_to_func(append, &png, int(image.width), int(image.height), 3,
                              image.rgb.data(), int(image.width * 3)))
    throw Error(fmt::format("{}: cannot encode the PNG (out of memory)", path));
  write_file_atomic(path, {png});
}

}  // namespace raycode
