#pragma once
// The bounds on what one scene file may ask of the loader (docs/formats.md, "Limits"): every
// reader checks a file's counts against them before it allocates or tessellates, so the work and
// memory of a load grow with the bytes of the file, never with the numbers written in it.
#include <cstdint>

namespace raycode::detail {

struct LoadLimits {
  uint64_t max_triangles;      // RAYCODE_MAX_TRIANGLES: triangles of one file, after triangulation
  uint64_t max_face_vertices;  // RAYCODE_MAX_FACE_VERTICES: vertices of one polygon
  uint64_t max_groups;         // RAYCODE_MAX_GROUPS: OBJ o/g/usemtl statements (a mesh each)
  uint64_t max_inflated;       // RAYCODE_MAX_INFLATED_BYTES: bytes a .gz file may inflate to
};

// The defaults, each overridden by its environment variable (a positive decimal integer; anything
// else is an Error naming the variable). Read on every load, so a test may change them.
LoadLimits load_limits();

}  // namespace raycode::detail
