// TEMPORARY placeholder until the loaders and procedural scenes land.
#include "raycode/scene.hpp"

#include <fmt/format.h>

#include "raycode/core/error.hpp"

namespace raycode {

Box3f Scene::bounds() const {
  Box3f b;
  for (const Triangle& t : triangles) b.extend(t.bounds());
  return b;
}

void check_scene(const Scene& scene) {
  for (size_t i = 0; i < scene.triangles.size(); ++i)
    if (!scene.triangles[i].is_finite())
      throw Error(fmt::format("{}: triangle {} has a NaN or infinite vertex", scene.name, i));
}

std::vector<std::string> procedural_scene_names() { return {"soup"}; }

Scene make_procedural_scene(const std::string& name, uint32_t size) {
  Scene s;
  s.name = "proc:" + name;
  uint32_t state = 12345;
  auto rnd = [&] {
    state = state * 1664525u + 1013904223u;
    return (state >> 8) * (1.f / 16777216.f);
  };
  const uint32_t n = size ? size : 1000;
  for (uint32_t i = 0; i < n; ++i) {
    Vec3f c{rnd() * 10, rnd() * 10, rnd() * 10};
    s.triangles.push_back({c, c + Vec3f{rnd(), rnd(), rnd()}, c + Vec3f{rnd(), rnd(), rnd()}});
  }
  return s;
}

Scene load_scene(const std::string& spec, const std::filesystem::path&) {
  if (spec.rfind("proc:", 0) == 0) return make_procedural_scene(spec.substr(5), 0);
  throw Error("load_scene: files not supported yet");
}

void write_scene_binary(const Scene&, const std::filesystem::path&) {}
Scene read_scene_binary(const std::filesystem::path&) { return {}; }

}  // namespace raycode
