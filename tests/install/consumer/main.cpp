// Uses only the installed public headers: one triangle, the SAH accel, one ray straight at it;
// then a small shaded image written as a PNG (stb is inside the library: nothing to link).
#include <raycode/accel.hpp>
#include <raycode/image.hpp>
#include <raycode/render.hpp>
#include <raycode/scene.hpp>
#include <raycode/trace.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <vector>

int main(int, char** argv) {
  using namespace raycode;
  Scene scene;
  scene.name = "consumer";
  scene.triangles = {{{-1.f, -1.f, 2.f}, {1.f, -1.f, 2.f}, {0.f, 1.f, 2.f}}};
  const Accel accel = build_accel(scene, Builder::Sah);
  const std::vector<Ray> rays = {{{0.f, 0.f, 0.f}, 0.f, {0.f, 0.f, 1.f}, INFINITY}};
  std::vector<Hit> hits(rays.size());
  trace(accel, rays, hits, {.method = Method::RaycodeGeo, .mode = HitMode::Closest});
  if (!hits[0].is_hit() || hits[0].prim != 0 || std::fabs(hits[0].t - 2.f) > 1e-5f) {
    std::fprintf(stderr, "raycode_consumer: expected triangle 0 at t = 2, got t = %g, prim %u\n", hits[0].t,
                 hits[0].prim);
    return 1;
  }
  std::printf("raycode_consumer: t = %g, triangle %u\n", hits[0].t, hits[0].prim);
  const Image image = render_shaded(scene, accel, {{0.f, 0.f, 0.f}, {0.f, 0.f, 1.f}}, 16, 12);
  // Beside the executable: a folder of this build tree only.
  const std::filesystem::path png = std::filesystem::absolute(argv[0]).parent_path() / "consumer.png";
  write_png(png.string(), image);
  const auto bytes = std::filesystem::file_size(png);
  std::filesystem::remove(png);
  if (bytes < 8) {
    std::fprintf(stderr, "raycode_consumer: %s holds %ju bytes\n", png.c_str(), uintmax_t(bytes));
    return 1;
  }
  std::printf("raycode_consumer: 16x12 image, %ju bytes of PNG\n", uintmax_t(bytes));
  return 0;
}
