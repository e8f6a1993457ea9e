// The scene cache reader (read_scene_binary, docs/formats.md) on arbitrary files: every input is
// a scene or a raycode::Error, and a file it accepts is exactly what write_scene_binary writes for
// that scene and source identity (the format has one encoding per scene and source, so the cache
// never serves a wrong one).
#include <fstream>
#include <iterator>

#include "fuzz_support.hpp"
#include "raycode/core/error.hpp"
#include "raycode/scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace raycode;
  const std::string_view bytes = fuzz::as_text(data, size);
  const std::filesystem::path in = fuzz::scratch_file("in.rcscene", bytes);
  Scene s;
  SceneSource source;
  try {
    s = read_scene_binary(in, &source);
  } catch (const Error&) {
    return 0;
  }
  const std::filesystem::path out = fuzz::scratch_dir() / "out.rcscene";
  write_scene_binary(s, out, source);
  std::ifstream f(out, std::ios::binary);
  const std::string written{std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
  if (written != bytes)
    fuzz::fail(
        fmt::format("an accepted file of {} bytes is not what the writer makes of its {} triangles",
                    size, s.triangles.size()));
  return 0;
}
