#pragma once
// Scenes: one triangle array in load order, from a file (through assimp, gzip allowed) or a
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
// scales), or a path to any file assimp reads (.obj, .ply, .gltf, .glb, .fbx, ...), optionally
// gzip-compressed (.gz). Throws raycode::Error with a one-line message on any bad input:
// missing, unreadable, truncated or garbage files, NaN/inf vertices.
// cache_dir: when non-empty, a binary cache of the triangles of file scenes is kept there,
// keyed by path, size and modification time; an entry that cannot be written is reported as a
// warning on stderr and the parsed scene is returned.
Scene load_scene(const std::string& spec, const std::filesystem::path& cache_dir = {});

// The procedural generator alone; deterministic for the same name and size.
Scene make_procedural_scene(const std::string& name, uint32_t size = 0);

// Throws Error when a vertex is NaN or infinite or beyond ±kMaxCoordinate (naming the first
// bad triangle).
void check_scene(const Scene& scene);

// Binary triangle file (raycode's own cache format, docs/formats.md).
void write_scene_binary(const Scene& scene, const std::filesystem::path& path);
Scene read_scene_binary(const std::filesystem::path& path);

}  // namespace raycode
