// Tree statistics: counts, depth, SAH cost and EPO (Aila, Karras, Laine, "On quality metrics of
// bounding volume hierarchies", HPG 2013). See include/raycode/build/tree_stats.hpp.
#include "raycode/build/tree_stats.hpp"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "build/clip.hpp"
#include "raycode/core/error.hpp"

namespace raycode {
namespace {

double box_area(const Box3f& b) {
  if (b.is_empty()) return 0.0;
  const double ex = double(b.hi.x) - b.lo.x, ey = double(b.hi.y) - b.lo.y, ez = double(b.hi.z) - b.lo.z;
  return 2.0 * (ex * ey + ey * ez + ez * ex);
}

double triangle_area(const Triangle& t) {
  const Vec3d a(t.v0);
  return 0.5 * length(cross(Vec3d(t.v1) - a, Vec3d(t.v2) - a));
}

// Closed boxes overlap (touching counts; it contributes zero area anyway).
bool overlaps(const Box3f& a, const Box3f& b) {
  return a.lo.x <= b.hi.x && b.lo.x <= a.hi.x && a.lo.y <= b.hi.y && b.lo.y <= a.hi.y &&
         a.lo.z <= b.hi.z && b.lo.z <= a.hi.z;
}

double polygon_area(const Vec3d* p, int n) {
  Vec3d s{0, 0, 0};
  for (int i = 1; i + 1 < n; ++i) s = s + cross(p[i] - p[0], p[i + 1] - p[0]);
  return 0.5 * length(s);
}

}  // namespace

// Area of the part of triangle t inside box b: the triangle clipped to the planes of b that cut
// its bounds (build/clip.hpp, in double), then the polygon's area. Exact (no clipping) when t
// lies inside b. A clip cannot overflow the polygon's capacity (at most 9 vertices); if rounding
// ever made it, the part counts as empty.
double clipped_triangle_area(const Triangle& t, const Box3f& b) {
  const Box3f tb = t.bounds();
  if (b.contains(tb)) return triangle_area(t);
  if (!overlaps(tb, b)) return 0.0;
  ClipPolygon<Vec3d> poly;
  if (!clip_triangle_to_box(t, tb, b, poly) || poly.n < 3) return 0.0;
  return polygon_area(poly.v, poly.n);
}

TreeStats compute_tree_stats(const BinaryTree& tree, std::span<const Triangle> triangles,
                             const SahCosts& costs, bool with_epo) {
  TreeStats s;
  if (tree.empty()) return s;
  const uint32_t node_count = static_cast<uint32_t>(tree.nodes.size());

  // Pre-order numbering and subtree sizes: node l is in subtree(n) iff
  // pre[n] <= pre[l] < pre[n] + size[n].
  std::vector<uint32_t> pre(node_count, 0), size(node_count, 1), order;
  order.reserve(node_count);
  {
    struct Item {
      uint32_t node, depth;
    };
    std::vector<Item> todo{{0, 1}};
    while (!todo.empty()) {
      const auto [k, depth] = todo.back();
      todo.pop_back();
      pre[k] = static_cast<uint32_t>(order.size());
      order.push_back(k);
      s.depth = std::max(s.depth, depth);
      const BinaryNode& n = tree.nodes[k];
      if (n.is_leaf()) {
        ++s.leaves;
        s.refs += n.ref_count;
        s.max_leaf_refs = std::max(s.max_leaf_refs, n.ref_count);
      } else {
        todo.push_back({n.child[1], depth + 1});
        todo.push_back({n.child[0], depth + 1});
      }
    }
    for (size_t i = order.size(); i-- > 0;) {
      const BinaryNode& n = tree.nodes[order[i]];
      if (!n.is_leaf()) size[order[i]] = 1 + size[n.child[0]] + size[n.child[1]];
    }
  }
  s.nodes = static_cast<uint32_t>(order.size());

  const double root_area = box_area(tree.nodes[0].box);
  double sah = 0.0;
  for (uint32_t k : order) {
    const BinaryNode& n = tree.nodes[k];
    const double a = root_area > 0.0 ? box_area(n.box) : 1.0;  // zero-area root: weights 1
    sah += (n.is_leaf() ? costs.intersection * double(n.ref_count) : costs.traversal) * a;
  }
  s.sah_cost = root_area > 0.0 ? sah / root_area : sah;
  if (!with_epo || triangles.empty()) return s;

  // Triangle areas and, for triangles referenced more than once (spatial splits), the list of
  // (leaf, ref position) pairs, in pre-order.
  const uint32_t tri_count = static_cast<uint32_t>(triangles.size());
  for (uint32_t r : tree.refs)
    if (r >= tri_count)
      throw Error(fmt::format("tree stats: reference to triangle {} of {}", r, tri_count));
  std::vector<double> area(tri_count);
  std::vector<Box3f> tbox(tri_count);
  tbb::parallel_for(tbb::blocked_range<uint32_t>(0, tri_count, 4096), [&](const auto& r) {
    for (uint32_t t = r.begin(); t < r.end(); ++t) {
      area[t] = triangle_area(triangles[t]);
      tbox[t] = triangles[t].bounds();
    }
  });
  double total_area = 0.0;
  for (double a : area) total_area += a;
  if (!(total_area > 0.0)) return s;

  std::vector<uint32_t> mult(tri_count + 1, 0);
  for (uint32_t k : order)
    if (tree.nodes[k].is_leaf())
      for (uint32_t i = 0; i < tree.nodes[k].ref_count; ++i) ++mult[tree.refs[tree.nodes[k].first_ref + i]];
  bool any_multi = false;
  std::vector<uint32_t> first(tri_count + 1, 0);
  for (uint32_t t = 0; t < tri_count; ++t) {
    first[t + 1] = first[t] + (mult[t] > 1 ? mult[t] : 0);
    any_multi |= mult[t] > 1;
  }
  struct Occurrence {
    uint32_t leaf, pos;
  };
  std::vector<Occurrence> occ(first[tri_count]);
  if (any_multi) {
    std::vector<uint32_t> fill(first.begin(), first.end() - 1);
    for (uint32_t k : order) {
      const BinaryNode& n = tree.nodes[k];
      if (!n.is_leaf()) continue;
      for (uint32_t i = n.first_ref; i < n.first_ref + n.ref_count; ++i)
        if (mult[tree.refs[i]] > 1) occ[fill[tree.refs[i]]++] = {k, i};
    }
  }

  // For each node n: the triangles not referenced in subtree(n) whose part inside box(n) is
  // non-empty, found by a box-overlap traversal of the tree that skips subtree(n).
  std::vector<double> contrib(node_count, 0.0);
  tbb::parallel_for(tbb::blocked_range<uint32_t>(0, node_count, 16), [&](const auto& r) {
    std::vector<uint32_t> stack;
    for (uint32_t k = r.begin(); k < r.end(); ++k) {
      const BinaryNode& n = tree.nodes[k];
      const Box3f& nb = n.box;
      const uint32_t lo = pre[k], hi = pre[k] + size[k];
      double sum = 0.0;
      stack.assign(1, 0u);
      while (!stack.empty()) {
        const uint32_t j = stack.back();
        stack.pop_back();
        if (j == k) continue;
        const BinaryNode& m = tree.nodes[j];
        if (!overlaps(m.box, nb)) continue;
        if (!m.is_leaf()) {
          stack.push_back(m.child[1]);
          stack.push_back(m.child[0]);
          continue;
        }
        for (uint32_t i = m.first_ref; i < m.first_ref + m.ref_count; ++i) {
          const uint32_t t = tree.refs[i];
          if (!overlaps(tbox[t], nb)) continue;
          if (mult[t] > 1) {
            bool inside = false, counted_here = false, found = false;
            for (uint32_t o = first[t]; o < first[t + 1]; ++o) {
              const uint32_t p = pre[occ[o].leaf];
              if (p >= lo && p < hi) inside = true;
              else if (!found && overlaps(tree.nodes[occ[o].leaf].box, nb)) {
                found = true;
                counted_here = occ[o].leaf == j && occ[o].pos == i;
              }
            }
            if (inside || !counted_here) continue;
          }
          sum += clipped_triangle_area(triangles[t], nb);
        }
      }
      const double cost = n.is_leaf() ? costs.intersection * double(n.ref_count) : costs.traversal;
      contrib[k] = cost * sum;
    }
  });
  double epo = 0.0;
  for (uint32_t k : order) epo += contrib[k];  // fixed order: deterministic
  s.epo = epo / total_area;
  return s;
}

}  // namespace raycode
