#pragma once
// Fixtures shared by the traversal tests (test_stackless, test_raycode_sib, test_dist_trail):
// a leaf callback that never hits, hand-made trees that make every ray walk the whole tree, one
// ray per octant, and the map from the standard layout to the build tree.
#include <cstdint>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "raycode/accel.hpp"
#include "raycode/geom/ray.hpp"
#include "raycode/layout/binary_tree.hpp"

namespace raycode::test {

// A leaf callback that never hits (every box on the ray's path is then visited).
struct NoHit {
  bool operator()(uint32_t, uint32_t, float&) const { return false; }
};

// Hand-made trees, all boxes the same (so every ray meets every box and the whole tree is
// walked). "caterpillar": each inner node with a leaf child (alternating sides) down to
// `max_depth` levels; "balanced": a full tree of `size` leaves; "random": random splits.
inline BinaryTree make_shape(const std::string& shape, uint32_t size,
                             uint32_t max_depth = kMaxDepth, uint64_t seed = 3) {
  BinaryTree t;
  const Box3f box{{0, 0, 0}, {1, 1, 1}};
  std::mt19937_64 rng(seed);
  t.refs = {0};
  t.nodes.push_back({});
  struct Task {
    uint32_t node, leaves, depth;
  };
  std::vector<Task> todo{{0, size, 1}};
  while (!todo.empty()) {
    const Task task = todo.back();
    todo.pop_back();
    t.nodes[task.node].box = box;
    if (task.leaves <= 1 || task.depth >= max_depth) {
      BinaryNode& n = t.nodes[task.node];
      n.first_ref = 0;
      n.ref_count = 1;
      n.split_axis = -1;
      continue;
    }
    uint32_t left = task.leaves / 2;
    if (shape == "caterpillar") left = (task.depth & 1) ? 1 : task.leaves - 1;
    if (shape == "random") left = 1 + uint32_t(rng() % (task.leaves - 1));
    const uint32_t c = static_cast<uint32_t>(t.nodes.size());
    t.nodes.push_back({});
    t.nodes.push_back({});
    BinaryNode& n = t.nodes[task.node];
    n.child[0] = c;
    n.child[1] = c + 1;
    n.split_axis = int32_t(rng() % 3);
    todo.push_back({c, left, task.depth + 1});
    todo.push_back({c + 1, task.leaves - left, task.depth + 1});
  }
  return t;
}

// One ray per octant through the unit box, from outside it.
inline std::vector<Ray> octant_rays() {
  std::vector<Ray> rays;
  for (uint32_t c = 0; c < 8; ++c) {
    const Vec3f d{(c & 1) ? -1.f : 1.f, (c & 2) ? -1.f : 1.f, (c & 4) ? -1.f : 1.f};
    rays.push_back({Vec3f{0.5f} - d * 4.f, 0.f, d, INFINITY});
  }
  return rays;
}

// Bvh32 index → BinaryTree node, by walking both in parallel (make_bvh32 puts child[0] at
// index and child[1] at index + 1).
inline std::vector<uint32_t> bvh32_tree_nodes(const Accel& a) {
  std::vector<uint32_t> map(a.nodes<Layout::Bvh32>().size(), 0);
  if (a.nodes<Layout::Bvh32>().empty()) return map;
  std::vector<std::pair<uint32_t, uint32_t>> todo{{0, 0}};
  while (!todo.empty()) {
    const auto [k, t] = todo.back();
    todo.pop_back();
    map[k] = t;
    if (a.nodes<Layout::Bvh32>()[k].is_leaf()) continue;
    todo.push_back({a.nodes<Layout::Bvh32>()[k].index, a.tree.nodes[t].child[0]});
    todo.push_back({a.nodes<Layout::Bvh32>()[k].index + 1, a.tree.nodes[t].child[1]});
  }
  return map;
}

}  // namespace raycode::test
