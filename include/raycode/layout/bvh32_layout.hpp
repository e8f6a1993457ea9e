#pragma once
// The standard layout (layout/bvh32.hpp) made from a build tree, and its check. Host only.
#include <cstdint>
#include <string>

#include "raycode/core/node_array.hpp"
#include "raycode/layout/binary_tree.hpp"
#include "raycode/layout/bvh32.hpp"
#include "raycode/layout/layout_build.hpp"

namespace raycode {

// Convert a build tree to the 32-byte standard layout (children adjacent: the converter
// places them so); throws Error on a malformed tree.
NodeArray<Bvh32Node> make_bvh32(const BinaryTree& tree);
// Checks a Bvh32 layout (indices in range, each node reached once, boxes nested); throws Error.
void validate(const NodeArray<Bvh32Node>& nodes, uint32_t ref_count);

template <>
struct LayoutBuild<Layout::Bvh32> : NodeArrayStore<Bvh32Node> {
  static Stored build(const LayoutInput& in, std::string*) { return make_bvh32(in.tree); }
  static void validate(const Stored& n, const LayoutInput& in) {
    raycode::validate(n, in.ref_count);
  }
};

}  // namespace raycode
