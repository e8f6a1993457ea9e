#pragma once
// The strict checks that run on a scene file's bytes before assimp reads them (loader.cpp).
// assimp repairs or skips what it does not understand (a byte-order mark, a malformed number or
// face, an index out of range, an overlapping glTF stride), so a file is read by assimp only
// once these checks have shown that it holds nothing assimp could read in more than one way.
// Each throws Error "NAME: WHERE: WHAT" for the first fault, and bounds the file's counts by the
// LoadLimits (limits.hpp) before anything is allocated for them.
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

#include "scene/limits.hpp"

namespace raycode::detail {

// The formats raycode reads (docs/formats.md): "obj", "ply", "stl", "gltf", "glb"; any other
// extension is refused by name unless $RAYCODE_ALLOW_FORMATS lists it (comma-separated, or
// "all"), in which case assimp reads it unchecked. Returns whether ext is checked here.
bool check_format_allowed(const std::string& name, const std::string& ext);

// Whether t is one whole decimal number, [+-]digits[.[digits]][(e|E)[+-]digits]: what
// assimp's fast_atoreal_move reads to its end (it reads hex floats as 0, stops "1.5.5" at 1.5).
bool decimal_number(std::string_view t);

// Wavefront OBJ, the subset of docs/formats.md (v, vt, vn, f, l, p, o, g, s, usemtl, mtllib).
void check_obj(const std::string& name, const char* data, size_t size, const LoadLimits& limits);

// STL, binary (84-byte header + 50 bytes per facet, exactly) or ASCII (the grammar of the spec).
void check_stl(const std::string& name, const char* data, size_t size, const LoadLimits& limits);

// glTF 2.0: the JSON of a .gltf (dir: where its relative buffer uris are) or a whole .glb.
void check_gltf(const std::string& name, const char* data, size_t size, bool binary,
                const std::filesystem::path& dir, const LoadLimits& limits);

}  // namespace raycode::detail
