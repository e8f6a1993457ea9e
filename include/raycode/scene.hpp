#pragma once
// Scenes: one triangle array in load order, from a file (checked, then read by assimp; gzip allowed) or a
// built-in procedural generator ("proc:NAME[:SIZE]"). Host only.
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "raycode/core/box.hpp"
#include "raycode/geom/triangle.hpp"

namespace raycode {

using Face = std::array<uint32_t, 3>;  // three indices into Scene::vertices

struct Scene {
  std::string name;                 // the spec it was loaded from
  std::vector<Triangle> triangles;  // prim id = index here
  // The indexed mesh the triangles were loaded or given as, when there is one: triangle i is
  // exactly {vertices[faces[i][0]], vertices[faces[i][1]], vertices[faces[i][2]]}. A file's
  // vertices are its corners joined where bit-identical (index_scene: node transforms applied,
  // unused vertices gone), those given (Python's from_arrays) are kept as they are. Empty for a
  // soup (the procedural scenes: index_scene welds one) and where drop_indexed_mesh freed it.
  std::vector<Vec3f> vertices;
  std::vector<Face> faces;
  Box3f bounds() const;
  // Whether vertices and faces hold the scene (an empty scene is indexed: no faces).
  bool indexed() const {
    return faces.size() == triangles.size() && (!faces.empty() || vertices.empty());
  }
};

// Gives a scene without an indexed mesh one: bit-identical corners become one vertex (first
// seen first), so vertices[faces] is the triangles exactly. Indexed scenes are left as they are.
void index_scene(Scene& scene);
// Frees the indexed mesh (the CLI traces the triangles alone).
void drop_indexed_mesh(Scene& scene);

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
// The same format in memory (pickling; the name is kept too): the indexed mesh when the scene
// has one, else the triangles. scene_from_bytes throws Error for bytes of another format or
// version, truncated or corrupted ones.
std::string scene_to_bytes(const Scene& scene, const SceneSource& source = {});
Scene scene_from_bytes(std::string_view bytes, SceneSource* source = nullptr);

}  // namespace raycode
