// Uses only the installed public headers: one triangle, the SAH accel, one ray straight at it.
#include <raycode/accel.hpp>
#include <raycode/scene.hpp>
#include <raycode/trace.hpp>

#include <cmath>
#include <cstdio>
#include <vector>

int main() {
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
  return 0;
}
