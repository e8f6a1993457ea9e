#pragma once
// The PLY checks that run before assimp reads a .ply file (loader.cpp): assimp's PLY reader
// trusts its header and body in ways that hang or allocate without bound, so both are walked
// here first against the PLY grammar.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "scene/limits.hpp"

namespace raycode::detail {

// The layout a PLY header declares, as check_ply_body walks it. Types index kPlyTypes.
struct PlyType {
  const char* name;
  uint8_t bytes;
  char kind;  // 'u' unsigned, 's' signed, 'f' floating point
};
constexpr PlyType kPlyTypes[] = {
    {"char", 1, 's'},  {"uchar", 1, 'u'},  {"short", 2, 's'},   {"ushort", 2, 'u'},
    {"int", 4, 's'},   {"uint", 4, 'u'},   {"float", 4, 'f'},   {"double", 8, 'f'},
    {"int8", 1, 's'},  {"uint8", 1, 'u'},  {"int16", 2, 's'},   {"uint16", 2, 'u'},
    {"int32", 4, 's'}, {"uint32", 4, 'u'}, {"float32", 4, 'f'}, {"float64", 8, 'f'}};
struct PlyProperty {
  std::string name;
  int type = 0;
  int count_type = -1;  // >= 0: a list, its count of that type, then that many items of `type`
};
struct PlyElement {
  std::string name;
  uint64_t count = 0;
  std::vector<PlyProperty> props;
};
struct PlyLayout {
  char format = 'a';  // 'a' ascii, 'l' binary_little_endian, 'b' binary_big_endian
  std::vector<PlyElement> elements;
  size_t body = 0;       // offset of the first byte after the end_header line
  size_t body_line = 0;  // line number of the body's first line
};

// Checks the header of a file named .ply (ext "ply") and returns its layout; no layout for a file
// of another extension. Throws Error naming the line and the fault.
std::optional<PlyLayout> check_ply_header(const std::string& name, const char* data, size_t size,
                                          uint64_t file_bytes, const std::string& ext);
// Walks the body as the layout declares it; throws Error naming the element and instance.
// Also bounds the faces' polygon sizes and triangles by limits.
void check_ply_body(const std::string& name, const char* data, size_t size, const PlyLayout& layout,
                    const LoadLimits& limits);

}  // namespace raycode::detail
