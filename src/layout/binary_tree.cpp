#include <fmt/format.h>

#include "raycode/core/error.hpp"
#include "raycode/layout/binary_tree.hpp"
#include "layout/checked_walk.hpp"

namespace raycode {

void validate(const BinaryTree& tree, uint32_t triangle_count) {
  if (tree.empty()) {
    if (!tree.refs.empty()) throw Error("tree: no nodes but references");
    return;
  }
  if (!tree.ref_boxes.empty() && tree.ref_boxes.size() != tree.refs.size())
    throw Error("tree: ref_boxes and refs differ in length");
  for (size_t i = 0; i < tree.refs.size(); ++i)
    if (tree.refs[i] >= triangle_count)
      throw Error(fmt::format("tree: reference {} names triangle {} of {}", i, tree.refs[i],
                              triangle_count));
  checked_walk(tree.nodes.size(), "tree", kNoUnreachedNode, [&](uint32_t k, auto&& push) {
    const BinaryNode& n = tree.nodes[k];
    if (n.is_leaf()) {
      if (n.ref_count > kMaxLeafRefs)
        throw Error(fmt::format("tree: leaf {} has {} references (limit {})", k, n.ref_count,
                                kMaxLeafRefs));
      if (uint64_t(n.first_ref) + n.ref_count > tree.refs.size())
        throw Error(fmt::format("tree: leaf {} references past the end", k));
      return;
    }
    if (n.split_axis < 0 || n.split_axis > 2)
      throw Error(fmt::format("tree: inner node {} has split axis {}", k, n.split_axis));
    for (uint32_t c : n.child) {
      if (c >= tree.nodes.size()) throw Error(fmt::format("tree: node {} child out of range", k));
      if (!n.box.contains(tree.nodes[c].box))
        throw Error(fmt::format("tree: child {} box not inside parent {}", c, k));
      push(c);
    }
  });
}

}  // namespace raycode
