#pragma once
// Scenes: one triangle array in load order, from a file (checked, then read by assimp; gzip allowed) or a
// built-in procedural generator ("proc:NAME[:SIZE]"). Host only.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "raycode/core/box.hpp"
#include "raycode/geom/triangle.hpp"

namespace raycode {

struct Scene {
  std::string name;                 // the spec it was loaded from
  std::vector<Triangle> triangles;  // prim id = index here
  Box3f bounds() const;
};

// The default scene of every command.
inline constexpr const char* kDefaultScene = "proc:atrium";

// The largest SIZE of a procedural scene (1.8 GB of triangles); a larger one is an Error.
inline constexpr uint32_t kMaxProceduralSize = 50'000'000;

// Names of the procedural scenes (without the "proc:" prefix).
std::vector<std::string> procedural_scene_names();

// "proc:NAME" or "proc:NAME:SIZE" (SIZE a positive integer; each generator documents what it
// scales), or a path to a .obj, .ply, .stl, .gltf or .glb file (docs/formats.md; other formats
// only as $RAYCODE_ALLOW_FORMATS allows), optionally gzip-compressed (.gz), within the load
// limits of docs/formats.md ($RAYCODE_MAX_TRIANGLES, ...). Throws raycode::Error with a one-line message on any bad input:
// missing, unreadable, truncated or garbage files, NaN/inf vertices.
// cache_dir: when non-empty, a binary cache of the triangles of file scenes is kept there,
// keyed by path, size and modification time; an entry is used only when the source identity it
// holds is the file's now (else it is rebuilt); an entry that cannot be written is reported as
// a warning on stderr and the parsed scene is returned.
Scene load_scene(const std::string& spec, const std::filesystem::path& cache_dir = {});

// The procedural generator alone; deterministic for the same name and size.
Scene make_procedural_scene(const std::string& name, uint32_t size = 0);

// Throws Error when a vertex is NaN or infinite or beyond ±kMaxCoordinate (naming the first
// bad triangle).
void check_scene(const Scene& scene);

// The identity of the file a cache entry was read from (docs/formats.md, "Scene cache"): its
// size, modification time, FNV-1a 64 hash of its bytes and of its resolved absolute path. All
// zero for a scene of no file.
struct SceneSource {
  uint64_t bytes = 0;
  int64_t mtime_ns = 0;
  uint64_t content_hash = 0;
  uint64_t path_hash = 0;
  bool operator==(const SceneSource&) const = default;
};

// Binary triangle file (raycode's own cache format, docs/formats.md), with the identity of its
// source; read_scene_binary stores the identity in *source when source is not null.
void write_scene_binary(const Scene& scene, const std::filesystem::path& path, const SceneSource& source = {});
Scene read_scene_binary(const std::filesystem::path& path, SceneSource* source = nullptr);

}  // namespace raycode
