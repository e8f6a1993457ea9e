#pragma once
// The file-scene path of load_scene (src/scene/loader.cpp: our checks, then assimp) on arbitrary
// bytes as a file with the given extension: every input is a scene or a raycode::Error, and a
// scene is non-empty and finite. assimp itself is not instrumented; what it does with memory is
// seen only where it crashes or hands back a broken scene.
#include "fuzz_support.hpp"
#include "raycode/core/error.hpp"
#include "raycode/scene.hpp"

namespace raycode::fuzz {

inline int load_mesh_file(const uint8_t* data, size_t size, const std::string& extension) {
  const std::filesystem::path path = scratch_file("in." + extension, as_text(data, size));
  Scene s;
  try {
    s = load_scene(path.string());
  } catch (const Error&) {
    return 0;
  }
  if (s.triangles.empty()) fail("a file scene without triangles");
  for (const Triangle& t : s.triangles)
    if (!t.is_finite()) fail("a file scene with a NaN or infinite vertex");
  return 0;
}

}  // namespace raycode::fuzz
