#include "raycode/build/median.hpp"

#include <algorithm>
#include <numeric>

#include "raycode/core/error.hpp"

namespace raycode {

BinaryTree build_median(std::span<const Triangle> triangles, const MedianConfig& config) {
  BinaryTree tree;
  if (triangles.empty()) return tree;
  const uint32_t max_leaf = std::clamp<uint32_t>(config.max_leaf_refs, 1, kMaxLeafRefs);
  std::vector<Box3f> boxes(triangles.size());
  std::vector<Vec3f> centroids(triangles.size());
  for (size_t i = 0; i < triangles.size(); ++i) {
    boxes[i] = triangles[i].bounds();
    centroids[i] = boxes[i].center();
  }
  tree.refs.resize(triangles.size());
  std::iota(tree.refs.begin(), tree.refs.end(), 0u);
  struct Task {
    uint32_t node, begin, end, depth;
  };
  tree.nodes.emplace_back();
  std::vector<Task> todo{{0, 0, static_cast<uint32_t>(triangles.size()), 1}};
  while (!todo.empty()) {
    const Task t = todo.back();
    todo.pop_back();
    Box3f box, cbox;
    for (uint32_t i = t.begin; i < t.end; ++i) {
      box.extend(boxes[tree.refs[i]]);
      cbox.extend(centroids[tree.refs[i]]);
    }
    BinaryNode& n = tree.nodes[t.node];
    n.box = box;
    const uint32_t count = t.end - t.begin;
    if (count <= max_leaf || t.depth >= kMaxDepth) {
      if (count > kMaxLeafRefs) throw Error("median: leaf limit exceeded at the maximum depth");
      n.first_ref = t.begin;
      n.ref_count = count;
      continue;
    }
    // Object median along the largest centroid extent (index median when all coincide).
    const int axis = cbox.largest_axis();
    const uint32_t mid = t.begin + count / 2;
    std::nth_element(tree.refs.begin() + t.begin, tree.refs.begin() + mid, tree.refs.begin() + t.end,
                     [&](uint32_t a, uint32_t b) { return centroids[a][axis] < centroids[b][axis]; });
    const uint32_t left = static_cast<uint32_t>(tree.nodes.size());
    n.split_axis = axis;
    n.child[0] = left;
    n.child[1] = left + 1;
    tree.nodes.emplace_back();
    tree.nodes.emplace_back();
    todo.push_back({left + 1, mid, t.end, t.depth + 1});
    todo.push_back({left, t.begin, mid, t.depth + 1});
  }
  return tree;
}

}  // namespace raycode
