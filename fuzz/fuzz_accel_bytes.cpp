// The accel reader (accel_from_bytes, src/accel/accel_bytes.cpp) on arbitrary payloads: every
// input is an accel or a raycode::Error, and an accepted accel traces with every method it holds
// without a crash or a DCHECK (its tree and layouts passed their validate()). The input is the
// payload; the harness puts the header in front (magic, version, flags from the first byte, the
// length and the checksum), so that mutations reach the payload's parser instead of stopping at
// the checksum. The scene is 24 triangles of small integer corners, the same bits in every build
// (a procedural scene's floating-point corners depend on -march); the seed in
// fuzz/corpus/fuzz_accel_bytes is the payload of its SAH accel with every layout (docs/testing.md).
#include <cstring>
#include <string>
#include <vector>

#include "../src/scene/scene_detail.hpp"
#include "fuzz_support.hpp"
#include "raycode/accel.hpp"
#include "raycode/core/error.hpp"
#include "raycode/method.hpp"
#include "raycode/scene.hpp"
#include "raycode/trace.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace raycode;
  static const Scene scene = [] {
    Scene s;
    s.name = "fuzz";
    for (int i = 0; i < 24; ++i) {
      const Vec3f v0{float(i % 6), float(i / 6), float(i % 3)};
      s.triangles.push_back({v0, v0 + Vec3f{1.f, 0.f, 0.f}, v0 + Vec3f{0.f, 1.f, 1.f}});
    }
    return s;
  }();
  if (size == 0) return 0;
  const std::string_view payload = fuzz::as_text(data + 1, size - 1);
  const uint32_t version = 1, flags = data[0] & 3u;
  const uint64_t length = payload.size(), checksum = detail::fnv1a64(payload.data(), length);
  std::string bytes("RCACCEL1", 8);
  bytes.append(reinterpret_cast<const char*>(&version), 4);
  bytes.append(reinterpret_cast<const char*>(&flags), 4);
  bytes.append(reinterpret_cast<const char*>(&length), 8);
  bytes.append(reinterpret_cast<const char*>(&checksum), 8);
  bytes.append(payload);
  Accel accel;
  try {
    accel = accel_from_bytes(bytes, scene);
  } catch (const Error&) {
    return 0;
  }
  std::vector<Ray> rays(8);
  const Box3f box = scene.bounds();
  for (size_t i = 0; i < rays.size(); ++i) {
    const float f = float(i) / float(rays.size());
    rays[i] = Ray{box.lo - Vec3f{1, 1, 1}, 0.f, (box.hi - box.lo) * f + Vec3f{1, 1, 1}, 1e30f};
  }
  std::vector<Hit> hits(rays.size());
  for (Method m : methods_on(Device::Cpu)) {
    try {
      check_method(accel, m);
    } catch (const Error&) {
      continue;  // a layout the bytes do not hold
    }
    trace(accel, rays, hits, TraceOptions{.method = m, .threads = 1});
  }
  return 0;
}
