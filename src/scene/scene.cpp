// load_scene: the scene spec ("proc:NAME[:SIZE]" or a file path) to a checked triangle array.
#include "raycode/scene.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cstdio>
#include <cstring>
#include <system_error>
#include <unordered_map>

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

// A vertex by its bits: welding joins corners that are the same floats exactly (so -0 and +0
// stay apart and vertices[faces] gives back the triangles bit for bit).
struct VertexBits {
  uint32_t x, y, z;
  bool operator==(const VertexBits&) const = default;
};
struct VertexBitsHash {
  size_t operator()(const VertexBits& v) const { return size_t(detail::fnv1a64(&v, sizeof v)); }
};

}  // namespace

void index_scene(Scene& scene) {
  if (scene.indexed()) return;
  std::unordered_map<VertexBits, uint32_t, VertexBitsHash> index;
  index.reserve(scene.triangles.size());
  std::vector<Vec3f> vertices;
  std::vector<Face> faces(scene.triangles.size());
  for (size_t i = 0; i < scene.triangles.size(); ++i) {
    const Vec3f corner[3] = {scene.triangles[i].v0, scene.triangles[i].v1, scene.triangles[i].v2};
    for (int k = 0; k < 3; ++k) {
      const Vec3f& c = corner[k];
      const VertexBits key{std::bit_cast<uint32_t>(c.x), std::bit_cast<uint32_t>(c.y),
                           std::bit_cast<uint32_t>(c.z)};
      const auto [it, added] = index.try_emplace(key, uint32_t(vertices.size()));
      if (added) vertices.push_back(c);
      faces[i][k] = it->second;
    }
  }
  scene.vertices = std::move(vertices);
  scene.faces = std::move(faces);
}

void drop_indexed_mesh(Scene& scene) {
  std::vector<Vec3f>().swap(scene.vertices);
  std::vector<Face>().swap(scene.faces);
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
  if (cache_dir.empty()) {
    s = detail::load_file_mesh(path);
    s.name = spec;
    check_scene(s);
    return s;
  }

  // The key needs the file's size and mtime: a missing file is reported by the loader.
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    s = detail::load_file_mesh(path);  // throws the precise error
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
  s = detail::load_file_mesh(path);
  s.name = spec;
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
