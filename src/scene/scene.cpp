// load_scene: the scene spec ("proc:NAME[:SIZE]" or a file path) to a checked triangle array.
#include "raycode/scene.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <system_error>

#include "raycode/core/error.hpp"
#include "scene_detail.hpp"

namespace raycode {

namespace fs = std::filesystem;

Box3f Scene::bounds() const {
  Box3f b;
  for (const Triangle& t : triangles) b.extend(t.bounds());
  return b;
}

void check_scene(const Scene& scene) {
  for (size_t i = 0; i < scene.triangles.size(); ++i)
    if (const char* problem = triangle_problem(scene.triangles[i]))
      throw Error(fmt::format("{}: triangle {} {}", scene.name, i, problem));
}

namespace {

Scene load_procedural(const std::string& spec) {
  const std::string rest = spec.substr(5);
  const size_t colon = rest.find(':');
  const std::string name = rest.substr(0, colon);
  uint32_t size = 0;
  if (colon != std::string::npos) {
    const std::string digits = rest.substr(colon + 1);
    bool ok = !digits.empty();
    uint64_t v = 0;
    for (char c : digits) {
      if (c < '0' || c > '9') ok = false;
      else v = std::min<uint64_t>(v * 10 + uint64_t(c - '0'), 0xFFFFFFFFull);  // saturates: "too large" below
    }
    if (!ok || v == 0)
      throw Error(fmt::format("{}: SIZE must be a positive integer (proc:NAME or proc:NAME:SIZE)", spec));
    size = uint32_t(v);
  }
  Scene s = make_procedural_scene(name, size);
  s.name = spec;
  return s;
}

}  // namespace

Scene load_scene(const std::string& spec, const fs::path& cache_dir) {
  if (spec.empty()) throw Error("empty scene name (give a file or proc:NAME)");
  if (spec.rfind("proc:", 0) == 0) return load_procedural(spec);

  const fs::path path(spec);
  Scene s;
  s.name = spec;
  if (cache_dir.empty()) {
    s.triangles = detail::load_file_triangles(path);
    check_scene(s);
    return s;
  }

  // The key needs the file's size and mtime: a missing file is reported by the loader.
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    s.triangles = detail::load_file_triangles(path);  // throws the precise error
  }
  const fs::path cached = detail::cache_file_for(path, cache_dir);
  const SceneSource source = detail::source_of(path);
  if (fs::is_regular_file(cached, ec)) {
    try {
      SceneSource held;
      Scene c = read_scene_binary(cached, &held);
      // An entry of another file, or of this file before it changed, is not this scene's; and
      // the loader never gives a file scene without triangles.
      if (!(held == source)) throw Error("cache entry of another source");
      if (c.triangles.empty()) throw Error("empty cache entry");
      c.name = spec;
      check_scene(c);
      return c;
    } catch (const Error&) {
      // A stale, foreign or damaged cache entry is rebuilt below and overwritten.
    }
  }
  s.triangles = detail::load_file_triangles(path);
  check_scene(s);
  // A source that changed while it was read is not cached under its old identity.
  std::error_code ec2;
  if (fs::file_size(path, ec2) != source.bytes ||
      int64_t(fs::last_write_time(path, ec2).time_since_epoch().count()) != source.mtime_ns)
    return s;
  // The scene is good without its cache entry: a cache that cannot be written costs the next
  // load time, not this one its result.
  try {
    fs::create_directories(cache_dir, ec);
    if (ec) throw Error(fmt::format("{}: cannot create the cache folder: {}", cache_dir.string(), ec.message()));
    write_scene_binary(s, cached, source);
  } catch (const Error& e) {
    std::fprintf(stderr, "raycode: warning: scene cache not written: %s\n", e.what());
  }
  return s;
}

}  // namespace raycode
