// The stackless layouts: threaded skip-pointer nodes (Thrane & Simonsen 2005) and ray-code
// nodes (seed notes §1.4–1.5), converted from the binary build tree, and their checks.
#include <fmt/format.h>

#include "raycode/accel.hpp"
#include "raycode/core/error.hpp"
#include "layout/checked_walk.hpp"
#include "raycode/layout/raycode_layout.hpp"
#include "raycode/layout/skip_layout.hpp"

namespace raycode {
namespace {

// splitmix64 (Steele, Lea, Flood 2014): one well-mixed 64-bit value per (seed, node), so the
// coin of a node does not depend on the order in which the conversion meets the nodes.
uint64_t mix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

const BinaryNode& tree_node_at(const BinaryTree& tree, uint32_t k, const char* what) {
  if (k >= tree.nodes.size()) throw Error(fmt::format("{}: tree node index {} out of range", what, k));
  return tree.nodes[k];
}

}  // namespace

// --- skip layout ---------------------------------------------------------------------------

SkipLayout make_skip_layout(const BinaryTree& tree, SkipOrder order, uint64_t seed) {
  SkipLayout out;
  if (tree.empty()) return out;
  out.nodes.reserve(tree.nodes.size());
  out.tree_node.reserve(tree.nodes.size());
  // Depth-first with an explicit stack; an inner node's skip index is patched when the walk
  // leaves its subtree (the marker entry below).
  struct Item {
    uint32_t tree_node;
    uint32_t patch;  // kNoPatch: visit tree_node; else: set nodes[patch].index = current size
  };
  constexpr uint32_t kNoPatch = 0xFFFFFFFFu;
  std::vector<Item> todo{{0, kNoPatch}};
  while (!todo.empty()) {
    const Item it = todo.back();
    todo.pop_back();
    if (it.patch != kNoPatch) {
      out.nodes[it.patch].index = static_cast<uint32_t>(out.nodes.size());
      continue;
    }
    if (out.nodes.size() >= tree.nodes.size())
      throw Error("skip layout: build tree is not a tree (a node is reached twice)");
    const BinaryNode& n = tree_node_at(tree, it.tree_node, "skip layout");
    const uint32_t k = static_cast<uint32_t>(out.nodes.size());
    out.tree_node.push_back(it.tree_node);
    if (n.is_leaf()) {
      if (n.ref_count > kMaxLeafRefs)
        throw Error(fmt::format("skip layout: leaf with {} references (limit {})", n.ref_count,
                                kMaxLeafRefs));
      out.nodes.push_back({n.box, n.first_ref, n.ref_count});
      continue;
    }
    out.nodes.push_back({n.box, 0u, 0u});
    const bool swap = order == SkipOrder::Random && (mix64(seed ^ mix64(it.tree_node)) & 1u);
    todo.push_back({0, k});                                  // after both subtrees: patch skip
    todo.push_back({n.child[swap ? 0 : 1], kNoPatch});       // second in depth-first order
    todo.push_back({n.child[swap ? 1 : 0], kNoPatch});       // first: the next node
  }
  if (out.nodes.size() != tree.nodes.size())
    throw Error("skip layout: build tree has unreachable nodes");
  return out;
}

void validate(const NodeArray<SkipNode>& nodes, uint32_t ref_count) {
  if (nodes.empty()) return;
  const uint64_t n = nodes.size();
  // Recursive descent over the depth-first array: subtree(k) returns the index after the
  // subtree rooted at k. Depth is limited, so a corrupted array cannot recurse deeply.
  struct Walker {
    const NodeArray<SkipNode>& nodes;
    uint32_t ref_count;
    uint64_t subtree(uint64_t k, uint32_t depth) const {
      if (k >= nodes.size())
        throw Error(fmt::format("skip layout: node index {} out of range", k));
      if (depth > kMaxDepth) throw Error(fmt::format("skip layout: depth exceeds {}", kMaxDepth));
      const SkipNode& node = nodes[k];
      if (node.is_leaf()) {
        if (node.count > kMaxLeafRefs)
          throw Error(fmt::format("skip layout: leaf {} has {} references (limit {})", k,
                                  node.count, kMaxLeafRefs));
        if (uint64_t(node.index) + node.count > ref_count)
          throw Error(fmt::format("skip layout: leaf {} references past the end", k));
        return k + 1;
      }
      const uint64_t second = subtree(k + 1, depth + 1);
      const uint64_t end = subtree(second, depth + 1);
      if (node.index != end)
        throw Error(fmt::format("skip layout: node {} skips to {}, its subtree ends at {}", k,
                                node.index, end));
      for (uint64_t c : {k + 1, second})
        if (!node.box.contains(nodes[c].box))
          throw Error(fmt::format("skip layout: child {} box not inside parent {}", c, k));
      return end;
    }
  };
  const uint64_t end = Walker{nodes, ref_count}.subtree(0, 1);
  if (end != n)
    throw Error(fmt::format("skip layout: the root's subtree ends at {} of {} nodes", end, n));
}

// --- ray-code layout -------------------------------------------------------------------------

void check_raycode_limits(uint64_t node_count, uint64_t ref_count, uint32_t max_leaf_refs) {
  if (node_count > kRayCodeMaxNodes)
    throw Error(fmt::format("ray-code layout: {} nodes exceed the limit of {} (24-bit parent index)",
                            node_count, kRayCodeMaxNodes));
  if (ref_count > kRayCodeMaxRefs)
    throw Error(fmt::format("ray-code layout: {} references exceed the limit of {} (31-bit index)",
                            ref_count, kRayCodeMaxRefs));
  if (max_leaf_refs > kMaxLeafRefs)
    throw Error(fmt::format("ray-code layout: a leaf has {} references (limit {}, 8-bit count)",
                            max_leaf_refs, kMaxLeafRefs));
}

RayCodeLayout make_raycode_layout(const BinaryTree& tree, MaskPolicy policy) {
  RayCodeLayout out;
  if (tree.empty()) return out;
  uint32_t max_leaf = 0;
  for (const BinaryNode& n : tree.nodes) max_leaf = std::max(max_leaf, n.ref_count);
  check_raycode_limits(tree.nodes.size(), tree.refs.size(), max_leaf);
  // Slot kPaddingNode is an unvisited empty leaf so that pairs start at even indices.
  const bool padded = tree.nodes.size() > 1;
  out.nodes.resize(tree.nodes.size() + (padded ? 1 : 0));
  out.tree_node.assign(out.nodes.size(), 0);
  if (padded) {
    out.nodes[kPaddingNode] = RayCodeNode{Box3f::empty(), 0x80000000u, kRayCodeNoParent};
    out.tree_node[kPaddingNode] = kNoTreeNode;
  }
  // The placement of make_bvh32: depth-first, each inner node's children in two adjacent fresh
  // slots, child 0 first. So siblings share a cache line pair and k's subtree is near k.
  struct Item {
    uint32_t src, dst, parent;
  };
  std::vector<Item> todo{{0, 0, kRayCodeNoParent}};
  uint32_t next = padded ? kFirstPairIndex : 1;
  while (!todo.empty()) {
    const Item it = todo.back();
    todo.pop_back();
    const BinaryNode& n = tree_node_at(tree, it.src, "ray-code layout");
    RayCodeNode& o = out.nodes[it.dst];
    out.tree_node[it.dst] = it.src;
    o.box = n.box;
    if (n.is_leaf()) {
      o.index = 0x80000000u | n.first_ref;
      o.link = (n.ref_count << 24) | it.parent;
      continue;
    }
    if (uint64_t(next) + 2 > out.nodes.size())
      throw Error("ray-code layout: build tree is not a binary tree");
    uint32_t mask = 0;
    if (policy == MaskPolicy::Axis) {
      if (n.split_axis < 0 || n.split_axis > 2)
        throw Error(fmt::format("ray-code layout: inner node {} has no split axis (use geo)", it.src));
      mask = raycode_axis_mask(uint32_t(n.split_axis));
    } else {
      mask = raycode_geo_mask(tree_node_at(tree, n.child[0], "ray-code layout").box,
                              tree_node_at(tree, n.child[1], "ray-code layout").box);
    }
    o.index = next;
    o.link = (mask << 24) | it.parent;
    todo.push_back({n.child[1], next + 1, it.dst});
    todo.push_back({n.child[0], next, it.dst});
    next += 2;
  }
  if (next != out.nodes.size()) throw Error("ray-code layout: build tree has unreachable nodes");
  return out;
}

void validate(const NodeArray<RayCodeNode>& nodes, uint32_t ref_count) {
  if (nodes.empty()) return;
  if (nodes.size() > kRayCodeMaxNodes)
    throw Error(fmt::format("ray-code layout: {} nodes exceed the limit of {}", nodes.size(),
                            kRayCodeMaxNodes));
  if (nodes[0].parent() != kRayCodeNoParent)
    throw Error(fmt::format("ray-code layout: root has parent {}", nodes[0].parent()));
  checked_walk(nodes.size(), "ray-code layout", padding_node_of(nodes.size()),
               [&](uint32_t k, auto&& push) {
    const RayCodeNode& n = nodes[k];
    if (n.is_leaf()) {
      if (n.count() == 0) throw Error(fmt::format("ray-code layout: leaf {} has no references", k));
      if (uint64_t(n.first()) + n.count() > ref_count)
        throw Error(fmt::format("ray-code layout: leaf {} references past the end", k));
      return;
    }
    const uint32_t c = n.first();
    if (c <= k || uint64_t(c) + 1 >= nodes.size())
      throw Error(fmt::format("ray-code layout: node {} has child index {} out of range", k, c));
    for (uint32_t ch = c; ch < c + 2; ++ch) {
      if (nodes[ch].parent() != k)
        throw Error(fmt::format("ray-code layout: node {} names parent {}, its parent is {}", ch,
                                nodes[ch].parent(), k));
      if (!n.box.contains(nodes[ch].box))
        throw Error(fmt::format("ray-code layout: child {} box not inside parent {}", ch, k));
      push(ch);
    }
  });
}

void validate(const NodeArray<RayCodeNode>& nodes, uint32_t ref_count, MaskPolicy policy) {
  validate(nodes, ref_count);
  for (size_t k = 0; k < nodes.size(); ++k) {
    const RayCodeNode& n = nodes[k];
    if (n.is_leaf() || k == padding_node_of(nodes.size())) continue;
    const uint32_t m = n.mask();
    const bool ok = policy == MaskPolicy::Axis
                        ? (m == 0xAAu || m == 0xCCu || m == 0xF0u)
                        : m == raycode_geo_mask(nodes[n.first()].box, nodes[n.first() + 1].box);
    if (!ok)
      throw Error(fmt::format("ray-code layout: node {} has mask {:#04x}, not a {} mask", k, m,
                              policy == MaskPolicy::Axis ? "split-axis" : "geo"));
  }
}

// --- the Accel's layouts ---------------------------------------------------------------------

void make_stackless_layouts(Accel& accel) {
  const uint32_t refs = static_cast<uint32_t>(accel.tree.refs.size());
  accel.skip_fixed = make_skip_layout(accel.tree, SkipOrder::Fixed).nodes;
  accel.skip_random = make_skip_layout(accel.tree, SkipOrder::Random, kSkipRandomSeed).nodes;
  accel.raycode_axis = make_raycode_layout(accel.tree, MaskPolicy::Axis).nodes;
  accel.raycode_geo = make_raycode_layout(accel.tree, MaskPolicy::Geo).nodes;
  validate(accel.skip_fixed, refs);
  validate(accel.skip_random, refs);
  validate(accel.raycode_axis, refs, MaskPolicy::Axis);
  validate(accel.raycode_geo, refs, MaskPolicy::Geo);
}

uint64_t stackless_layout_nodes(const Accel& accel, Method m) {
  switch (m) {
    case Method::SkipFixed: return accel.skip_fixed.size();
    case Method::SkipRandom: return accel.skip_random.size();
    case Method::RaycodeAxis:
    case Method::Hapala: return accel.raycode_axis.size();
    case Method::RaycodeGeo: return accel.raycode_geo.size();
    case Method::StackDist:
    case Method::StackAxis:
    case Method::StackNaive:
    case Method::StackRandom: return accel.bvh32.size();
    case Method::Brute: return 0;
  }
  return 0;
}

}  // namespace raycode
