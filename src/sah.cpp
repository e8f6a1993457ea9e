// TEMPORARY placeholder until the binned SAH builder lands: delegates to the median builder.
#include "raycode/build/median.hpp"
#include "raycode/build/sah.hpp"

namespace raycode {
BinaryTree build_sah(std::span<const Triangle> triangles, const SahConfig& config) {
  return build_median(triangles, {std::min<uint32_t>(config.max_leaf_refs, kMaxLeafRefs)});
}
}  // namespace raycode
