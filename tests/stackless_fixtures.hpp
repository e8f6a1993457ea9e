#pragma once
// Fixtures of the stackless traversal tests (test_stackless, test_stackless_traversal): the skip and
// ray-code layouts with their map to the build tree, and the boxes a method tests for one ray.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "raycode/layout/raycode_layout.hpp"
#include "raycode/layout/skip_layout.hpp"
#include "raycode/traverse/trace_ray.hpp"

namespace raycode::test {

// A layout with its map to the build tree: tree_node[k] is the BinaryTree node of nodes[k].
template <class Node>
struct MappedLayout {
  NodeArray<Node> nodes;
  std::vector<uint32_t> tree_node;
};
using SkipLayout = MappedLayout<SkipNode>;
using RayCodeLayout = MappedLayout<RayCodeNode>;

inline SkipLayout skip_layout(const BinaryTree& t, SkipOrder order, uint64_t seed = kSkipRandomSeed) {
  SkipLayout l;
  l.nodes = make_skip_layout(t, order, seed, &l.tree_node);
  return l;
}
inline RayCodeLayout raycode_layout(const BinaryTree& t, MaskPolicy policy) {
  RayCodeLayout l;
  l.nodes = make_raycode_layout(t, policy, &l.tree_node);
  return l;
}

// The boxes one method tests for one ray, as BinaryTree node ids in test order.
template <Method M, class HitKind>
std::vector<uint32_t> tested_boxes(const TraceViews& v, const Ray& ray,
                                   const std::vector<uint32_t>& to_tree, Hit& hit) {
  std::vector<uint32_t> buf(4 * to_tree.size() + 8);
  Counters<Recording> ctr;
  ctr.tested = buf.data();
  ctr.capacity = static_cast<uint32_t>(buf.size());
  trace_ray<M, HitKind, Recording>(v, ray, 0, hit, ctr);
  EXPECT_LE(ctr.size, ctr.capacity);
  EXPECT_EQ(ctr.size, ctr.c.box_tests);
  buf.resize(std::min(ctr.size, ctr.capacity));
  for (uint32_t& k : buf) k = to_tree.at(k);
  return buf;
}

}  // namespace raycode::test
