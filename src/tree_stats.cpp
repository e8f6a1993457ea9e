// TEMPORARY placeholder until the tree statistics land.
#include "raycode/build/tree_stats.hpp"

namespace raycode {
TreeStats compute_tree_stats(const BinaryTree& tree, std::span<const Triangle>, const SahCosts&,
                             bool) {
  TreeStats s;
  s.nodes = static_cast<uint32_t>(tree.nodes.size());
  s.refs = static_cast<uint32_t>(tree.refs.size());
  return s;
}
}  // namespace raycode
