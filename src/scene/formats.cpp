// Which file formats raycode reads (format_checks.hpp, docs/formats.md "Formats"). A format is
// accepted only where a check here shows that assimp's reading of it is the only reading:
// OBJ, PLY, STL and glTF 2.0. assimp's other importers (OFF, AC3D, ASE, NFF, FBX, ...) remap
// out-of-range indices, tessellate without bound or skip what they do not know, so they are
// refused by name unless the user lists them in $RAYCODE_ALLOW_FORMATS and takes that risk.
#include <algorithm>
#include <cstdlib>
#include <fmt/format.h>
#include <string_view>

#include "raycode/core/error.hpp"
#include "scene/format_checks.hpp"

namespace raycode::detail {
namespace {

constexpr std::string_view kChecked[] = {"obj", "ply", "stl", "gltf", "glb"};

bool listed(std::string_view list, std::string_view ext) {
  while (!list.empty()) {
    const size_t comma = list.find(',');
    const std::string_view item = list.substr(0, comma);
    if (item == "all" || item == ext) return true;
    if (comma == std::string_view::npos) break;
    list.remove_prefix(comma + 1);
  }
  return false;
}

}  // namespace

bool check_format_allowed(const std::string& name, const std::string& ext) {
  if (std::find(std::begin(kChecked), std::end(kChecked), ext) != std::end(kChecked)) return true;
  const char* allow = std::getenv("RAYCODE_ALLOW_FORMATS");
  if (allow && listed(allow, ext)) return false;
  throw Error(fmt::format(
      "{}: .{} is not a format raycode reads exactly (it reads .obj, .ply, .stl, .gltf, .glb; "
      "RAYCODE_ALLOW_FORMATS={} lets assimp read it unchecked)",
      name, ext, ext));
}

}  // namespace raycode::detail
