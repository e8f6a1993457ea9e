// TEMPORARY placeholder until the SBVH builder lands.
#include "raycode/build/sbvh.hpp"

namespace raycode {
BinaryTree build_sbvh(std::span<const Triangle> triangles, const SbvhConfig& config) {
  return build_sah(triangles, config.sah);
}
}  // namespace raycode
