#pragma once
// Private to the scene layer (src/scene/): the pieces load_scene joins.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "raycode/scene.hpp"

namespace raycode::detail {

// s with its line breaks made spaces: assimp's messages may span lines, an error stays one.
std::string one_line(std::string s);

// The triangles of a file with its indexed mesh (Scene::vertices, faces: index_scene), checked
// (format_checks.hpp) then read by assimp (gzip-compressed when the name ends in .gz), in load
// order: nodes depth first from the root, a node's meshes in order, a mesh's faces in order,
// node transforms applied. Throws Error naming the file and the problem.
// The name is the path.
Scene load_file_mesh(const std::filesystem::path& path);

// The identity of a source file (reads it whole for the content hash). Throws Error.
SceneSource source_of(const std::filesystem::path& source);

// The cache file for a source file in cache_dir: keyed by absolute path, size and mtime.
std::filesystem::path cache_file_for(const std::filesystem::path& source,
                                     const std::filesystem::path& cache_dir);

// FNV-1a 64 over 8-byte little-endian words (the tail byte by byte): the cache checksum.
uint64_t fnv1a64(const void* data, size_t bytes, uint64_t h = 0xcbf29ce484222325ull);

}  // namespace raycode::detail
