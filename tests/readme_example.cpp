// The C++ example of README.md, compiled and run as a test (keep the two identical).
#include <raycode/accel.hpp>
#include <raycode/scene.hpp>
#include <raycode/trace.hpp>

#include <cstdio>

int main() {
  using namespace raycode;
  Scene scene = load_scene("proc:atrium");                  // or a path: "sponza.obj.gz"
  Accel accel = build_accel(scene, Builder::Sah);           // binned SAH + every layout
  std::vector<Ray> rays = {{{0.f, 1.f, 0.f}, 0.f, {1.f, 0.2f, 0.1f}, INFINITY}};
  std::vector<Hit> hits(rays.size());
  trace(accel, rays, hits, {.method = Method::RaycodeGeo, .mode = HitMode::Closest});
  std::printf("t = %g, triangle %u\n", hits[0].t, hits[0].prim);
  return hits[0].is_hit() ? 0 : 1;
}
