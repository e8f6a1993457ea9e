// The load limits from the environment (limits.hpp). The defaults admit every benchmark scene
// with a wide margin and keep the worst file within seconds and a few GB: 64 Mi triangles are
// 2.3 GB of triangles; a polygon is ear-clipped by assimp in O(n²) time, and 1024 vertices cost
// about a millisecond; assimp's OBJ importer does per-group work linear in the groups seen so far.
#include "scene/limits.hpp"

#include <cstdlib>
#include <fmt/format.h>
#include <string>

#include "raycode/core/error.hpp"

namespace raycode::detail {
namespace {

uint64_t from_env(const char* var, uint64_t fallback) {
  const char* v = std::getenv(var);
  if (!v || !*v) return fallback;
  uint64_t x = 0;
  for (const char* p = v; *p; ++p) {
    if (*p < '0' || *p > '9' || x > (UINT64_MAX - 9) / 10)
      throw Error(fmt::format("${}={}: must be a positive integer", var, std::string(v).substr(0, 40)));
    x = x * 10 + uint64_t(*p - '0');
  }
  if (x == 0) throw Error(fmt::format("${}={}: must be a positive integer", var, v));
  return x;
}

}  // namespace

LoadLimits load_limits() {
  return {from_env("RAYCODE_MAX_TRIANGLES", uint64_t(1) << 26), from_env("RAYCODE_MAX_FACE_VERTICES", 1024),
          from_env("RAYCODE_MAX_GROUPS", 10'000), from_env("RAYCODE_MAX_INFLATED_BYTES", uint64_t(1) << 30)};
}

}  // namespace raycode::detail
