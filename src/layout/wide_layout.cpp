#include "raycode/layout/wide_layout.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "layout/checked_walk.hpp"
#include "layout/sibling_pairs.hpp"
#include "raycode/core/error.hpp"
#include "raycode/layout/limits.hpp"
#include "raycode/layout/raycode_layout.hpp"

namespace raycode {
namespace {

constexpr uint32_t kLanes = 4;

// The references in the subtree of each tree node (a tree of at most 2^32 - 1 references).
std::vector<uint64_t> subtree_refs(const BinaryTree& tree) {
  std::vector<uint64_t> refs(tree.nodes.size(), 0);
  // Parents come before their children in a pre-order; summing in reverse pre-order is bottom-up.
  std::vector<uint32_t> order, todo{0};
  while (!todo.empty()) {
    const uint32_t k = todo.back();
    todo.pop_back();
    const BinaryNode& n = tree_node_at(tree, k, "wide layouts");
    if (order.size() >= tree.nodes.size()) throw Error("wide layouts: build tree is not a tree");
    order.push_back(k);
    if (!n.is_leaf()) {
      todo.push_back(n.child[1]);
      todo.push_back(n.child[0]);
    }
  }
  for (size_t i = order.size(); i-- > 0;) {
    const BinaryNode& n = tree.nodes[order[i]];
    refs[order[i]] = n.is_leaf() ? n.ref_count : refs[n.child[0]] + refs[n.child[1]];
  }
  return refs;
}

// The tree nodes under k (k included) depth-first, child 0's subtree first; fn(index, node).
template <class Fn>
void for_each_below(const BinaryTree& tree, uint32_t k, Fn&& fn) {
  std::vector<uint32_t> todo{k};
  while (!todo.empty()) {
    const uint32_t j = todo.back();
    todo.pop_back();
    const BinaryNode& n = tree.nodes[j];
    fn(j, n);
    if (!n.is_leaf()) {
      todo.push_back(n.child[1]);
      todo.push_back(n.child[0]);
    }
  }
}

void set_slot(float (&bounds)[6][8], uint32_t slot, const Box3f& b) {
  bounds[0][slot] = b.lo.x;
  bounds[1][slot] = b.hi.x;
  bounds[2][slot] = b.lo.y;
  bounds[3][slot] = b.hi.y;
  bounds[4][slot] = b.lo.z;
  bounds[5][slot] = b.hi.z;
}

// One wide node's children: the cut of the binary subtree under `root`.
struct Collapse {
  std::vector<uint32_t> cut;     // binary nodes that are the wide node's children, in slot order
  std::vector<uint32_t> opened;  // binary inner nodes inside the wide node (root first)
};

// The SAH-optimal collapse of Ylitie, Karras & Laine ("Efficient incoherent ray traversal on
// GPUs through compressed wide BVHs", HPG 2017): dynamic programming over the binary tree,
// bottom-up. best(k, i) is the least cost of binary subtree k as at most i children of one wide
// node; one(k) = best(k, 1) is k as one child: a wide leaf, or a wide node at k with the best
// split of its binary children over N slots. The wide leaves are fixed (make_wide_leaves), so
// every cut pays the same for them, and the cost is the surface area of the wide nodes (the
// SAH's node term: one SIMD test of all children per node entered).
// Only the binary nodes the collapse may open (inner, not inside a wide leaf) have a row of
// costs; every other node reads row 0, all zeros: a wide leaf costs the same in every cut, and
// its choices 0 make it one child.
struct OptimalCollapse {
  uint32_t width = 0;
  std::vector<uint32_t> row;    // [k]: k's row of best, choice and split (0: none)
  std::vector<double> best;     // [row * width + i - 1]
  std::vector<uint8_t> choice;  // [row * width + i - 1], i >= 2: 0 = as i - 1, s = s | i - s
  std::vector<uint8_t> split;   // [row]: the split s | width - s of k's own wide node
  uint8_t choice_of(uint32_t k, uint32_t i) const { return choice[size_t(row[k]) * width + i - 1]; }
};

OptimalCollapse optimal_collapse(const BinaryTree& tree, const WideLeaves& leaves, uint32_t width) {
  OptimalCollapse o;
  o.width = width;
  o.row.assign(tree.nodes.size(), 0);
  o.split.push_back(0);  // row 0: the nodes the collapse never opens
  std::vector<uint32_t> order, todo{0};
  while (!todo.empty()) {
    const uint32_t k = todo.back();
    todo.pop_back();
    if (order.size() >= tree.nodes.size()) throw Error("wide layouts: build tree is not a tree");
    order.push_back(k);
    const BinaryNode& n = tree_node_at(tree, k, "wide layouts");
    if (leaves.block_count[k] == 0 && !n.is_leaf()) {
      o.row[k] = uint32_t(o.split.size());
      o.split.push_back(0);
      todo.push_back(n.child[1]);
      todo.push_back(n.child[0]);
    }
  }
  o.best.assign(o.split.size() * width, 0.0);
  o.choice.assign(o.split.size() * width, 0);
  for (size_t q = order.size(); q-- > 0;) {  // reverse pre-order: children first
    const uint32_t k = order[q], r = o.row[k];
    if (r == 0) continue;  // a wide leaf
    const BinaryNode& n = tree.nodes[k];
    double* b = &o.best[size_t(r) * width];
    const double* b0 = &o.best[size_t(o.row[n.child[0]]) * width];
    const double* b1 = &o.best[size_t(o.row[n.child[1]]) * width];
    // dist(i): both children over i slots, the first taking s of them.
    const auto dist = [&](uint32_t i, uint8_t& at) {
      double m = INFINITY;
      for (uint32_t s2 = 1; s2 < i; ++s2)
        if (b0[s2 - 1] + b1[i - s2 - 1] < m) {
          m = b0[s2 - 1] + b1[i - s2 - 1];
          at = uint8_t(s2);
        }
      return m;
    };
    b[0] = double(n.box.area()) + dist(width, o.split[r]);
    for (uint32_t i = 2; i <= width; ++i) {
      uint8_t at = 0;
      const double d = dist(i, at);
      b[i - 1] = b[i - 2];
      if (d < b[i - 1]) {
        b[i - 1] = d;
        o.choice[size_t(r) * width + i - 1] = at;
      }
    }
  }
  return o;
}

// Appends to c the roots of binary subtree k as at most i children (best(k, i)'s cut).
void take(const BinaryTree& tree, const OptimalCollapse& o, uint32_t k, uint32_t i, Collapse& c) {
  while (i >= 2 && o.choice_of(k, i) == 0) --i;
  if (i < 2) {
    c.cut.push_back(k);
    return;
  }
  const uint32_t s = o.choice_of(k, i);
  c.opened.push_back(k);
  take(tree, o, tree.nodes[k].child[0], s, c);
  take(tree, o, tree.nodes[k].child[1], i - s, c);
}

Collapse collapse(const BinaryTree& tree, const WideLeaves& leaves, const OptimalCollapse& o,
                  uint32_t root) {
  Collapse c;
  const BinaryNode& r = tree.nodes[root];
  if (leaves.block_count[root] != 0) {
    c.cut = {root};
    return c;
  }
  c.opened = {root};
  const uint32_t s = o.split[o.row[root]];
  take(tree, o, r.child[0], s, c);
  take(tree, o, r.child[1], o.width - s, c);
  return c;
}

// The slots of the cut under binary node k in raycode-geo's order for octant c, appended to
// order[count...]; geo_masks[j] is raycode_geo_mask of the children of c.opened[j], made once
// per wide node for all 8 octants.
void geo_order(const BinaryTree& tree, const Collapse& c, const uint32_t* geo_masks, uint32_t k,
               uint32_t octant, uint32_t* order, uint32_t& count) {
  for (uint32_t s = 0; s < c.cut.size(); ++s)
    if (c.cut[s] == k) {
      order[count++] = s;
      return;
    }
  uint32_t j = 0;
  while (c.opened[j] != k) ++j;  // k is in the cut or opened
  const BinaryNode& n = tree.nodes[k];
  const bool second_first = (geo_masks[j] >> octant) & 1u;
  geo_order(tree, c, geo_masks, n.child[second_first ? 1 : 0], octant, order, count);
  geo_order(tree, c, geo_masks, n.child[second_first ? 0 : 1], octant, order, count);
}

template <uint32_t N>
void set_order(WideNode<N>& node, uint32_t octant, const uint32_t* slots) {
  constexpr uint32_t bits = kWideSlotBits<N>;
  for (uint32_t p = 0; p < N; ++p) {
    const uint32_t bit = (octant * N + p) * bits;
    for (uint32_t b = 0; b < bits; ++b)
      if ((slots[p] >> b) & 1u) node.order[(bit + b) / 8] |= uint8_t(1u << ((bit + b) % 8));
  }
}

}  // namespace

WideLeaves make_wide_leaves(const BinaryTree& tree, std::span<const Triangle> ref_tris,
                            std::span<const uint32_t> ref_prims, std::string* unavailable) {
  if (unavailable) unavailable->clear();
  WideLeaves out;
  out.first_block.assign(tree.nodes.size(), 0);
  out.block_count.assign(tree.nodes.size(), 0);
  if (tree.empty()) return out;
  if (ref_tris.size() != tree.refs.size() || ref_prims.size() != tree.refs.size())
    throw Error("wide layouts: one triangle and prim per reference expected");
  const std::vector<uint64_t> refs = subtree_refs(tree);
  // The wide leaves, top-most first in depth-first order, with their reference lists.
  std::vector<uint32_t> wide_leaves, todo{0};
  while (!todo.empty()) {
    const uint32_t k = todo.back();
    todo.pop_back();
    const BinaryNode& n = tree.nodes[k];
    if (n.is_leaf() || refs[k] <= kWideLeafRefs) {
      wide_leaves.push_back(k);
    } else {
      todo.push_back(n.child[1]);
      todo.push_back(n.child[0]);
    }
  }
  std::string why;
  uint64_t blocks = 0;
  for (uint32_t k : wide_leaves) {
    const uint64_t b = (refs[k] + kLanes - 1) / kLanes;
    if (b > kWideMaxLeafBlocks && why.empty())
      why = fmt::format("a leaf of {} references exceeds its limit of {} (5-bit block count)",
                        refs[k], kWideMaxLeafBlocks * kLanes);
    blocks += b;
  }
  if (why.empty() && blocks > kWideMaxBlocks)
    why = fmt::format("{} blocks of 4 triangles exceed its limit of {} (26-bit first block)",
                      blocks, kWideMaxBlocks);
  if (!why.empty()) {
    if (!unavailable) throw Error("wide layouts: " + why);
    *unavailable = why;
    return out;
  }
  out.blocks.reserve(blocks);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  WideTriangles4 empty_block;
  for (uint32_t lane = 0; lane < kLanes; ++lane) {
    for (uint32_t i = 0; i < 9; ++i) empty_block.v[i][lane] = nan;
    empty_block.prim[lane] = kWideNoPrim;
  }
  // Writes reference r into the next free lane of block b (lanes fill from 0: used lanes first).
  const auto put = [&](uint32_t b, uint32_t r) {
    WideTriangles4& blk = out.blocks[b];
    uint32_t lane = 0;
    while (blk.prim[lane] != kWideNoPrim) ++lane;
    const Triangle& t = ref_tris[r];
    const Vec3f v[3] = {t.v0, t.v1, t.v2};
    for (uint32_t vi = 0; vi < 3; ++vi)
      for (uint32_t a = 0; a < 3; ++a) blk.v[3 * vi + a][lane] = v[vi][int(a)];
    blk.prim[lane] = ref_prims[r];
  };
  // Blocks with free lanes that a later leaf's tail may share: open[f] lists those with f free
  // lanes, the latest last (nearest in the array to the leaves still to come). A leaf's blocks
  // are one run, so a leaf of full blocks and a tail puts its tail first into a shared block
  // only when that block is the last one so far.
  std::vector<uint32_t> open[kLanes];
  const auto used_lanes_of = [&](uint32_t b) {
    uint32_t u = 0;
    for (uint32_t lane = 0; lane < kLanes; ++lane) u += out.blocks[b].prim[lane] != kWideNoPrim;
    return u;
  };
  const auto reopen = [&](uint32_t b) {
    const uint32_t f = kLanes - used_lanes_of(b);
    if (f > 0) open[f].push_back(b);
  };
  // The free-lane count of the open block of fewest free lanes >= need (best fit), or kNone;
  // with at_end, only the last block so far qualifies.
  constexpr uint32_t kNone = 0xFFFFFFFFu;
  const auto find_open = [&](uint32_t need, bool at_end) {
    for (uint32_t f = need; f < kLanes; ++f)
      if (!open[f].empty() && (!at_end || open[f].back() + 1 == out.blocks.size())) return f;
    return kNone;
  };
  std::vector<uint32_t> leaf_refs;
  for (uint32_t k : wide_leaves) {
    // The subtree's references in order, each prim once (a spatial split may reference one
    // triangle from two of its leaves).
    leaf_refs.clear();
    for_each_below(tree, k, [&](uint32_t, const BinaryNode& n) {
      if (!n.is_leaf()) return;
      if (uint64_t(n.first_ref) + n.ref_count > tree.refs.size())
        throw Error("wide layouts: leaf references out of range");
      for (uint32_t r = n.first_ref; r < n.first_ref + n.ref_count; ++r) {
        bool seen = false;
        if (refs[k] <= kWideLeafRefs)
          for (uint32_t q : leaf_refs) seen = seen || ref_prims[q] == ref_prims[r];
        if (!seen) leaf_refs.push_back(r);
      }
    });
    // Lanes by prim id: the leaf's lanes do not depend on how its subtree was split below it
    // (BuildOptions::cut_at_wide_leaves gives the same blocks).
    std::stable_sort(leaf_refs.begin(), leaf_refs.end(),
                     [&](uint32_t x, uint32_t y) { return ref_prims[x] < ref_prims[y]; });
    const uint32_t n = uint32_t(leaf_refs.size());
    const uint32_t full = n / kLanes, tail = n % kLanes;
    // The tail (n mod 4 references) shares a block with other leaves' tails: a leaf of one
    // partial block takes any open block it fits; a longer one an open block that ends the array
    // (its full blocks follow), else its tail opens a new block after its full blocks.
    const uint32_t f = tail == 0 ? kNone : find_open(tail, full > 0);
    uint32_t first;
    size_t r = 0;
    if (f != kNone) {
      const uint32_t b = open[f].back();
      open[f].pop_back();
      first = b;
      for (; r < tail; ++r) put(b, leaf_refs[r]);
      reopen(b);
    } else {
      first = uint32_t(out.blocks.size());
    }
    for (uint32_t i = 0; i < full; ++i) {
      out.blocks.push_back(empty_block);
      for (uint32_t lane = 0; lane < kLanes; ++lane, ++r)
        put(uint32_t(out.blocks.size() - 1), leaf_refs[r]);
    }
    if (r < n) {
      out.blocks.push_back(empty_block);
      const uint32_t b = uint32_t(out.blocks.size() - 1);
      for (; r < n; ++r) put(b, leaf_refs[r]);
      reopen(b);
    }
    out.first_block[k] = first;
    out.block_count[k] = uint32_t(out.blocks.size()) - first;
    if (f != kNone && full == 0) out.block_count[k] = 1;
  }
  return out;
}

template <uint32_t N>
NodeArray<WideNode<N>> make_wide_layout(const BinaryTree& tree, const WideLeaves& leaves) {
  NodeArray<WideNode<N>> out;
  if (tree.empty()) return out;
  if (leaves.first_block.size() != tree.nodes.size() ||
      leaves.block_count.size() != tree.nodes.size())
    throw Error("wide layouts: one leaf entry per tree node expected");
  const OptimalCollapse opt = optimal_collapse(tree, leaves, N);
  struct Item {
    uint32_t src, parent_word;
  };
  std::vector<Item> todo{{0, 0}};
  uint64_t reached = 0;
  while (!todo.empty()) {
    const Item it = todo.back();
    todo.pop_back();
    if (++reached > tree.nodes.size()) throw Error("wide layouts: build tree is not a tree");
    if (out.size() >= kWideMaxNodes)
      throw Error(fmt::format("wide layouts: more than {} nodes", kWideMaxNodes));
    const uint32_t index = uint32_t(out.size());
    if (index > 0) out[it.parent_word >> 3].child[it.parent_word & 7u] = index;
    out.emplace_back();
    WideNode<N>& node = out.back();
    node = WideNode<N>{};
    float bounds[6][8];
    for (uint32_t s = 0; s < N; ++s) set_slot(bounds, s, Box3f::empty());
    const Collapse c = collapse(tree, leaves, opt, it.src);
    node.child_count = uint32_t(c.cut.size());
    node.parent = it.parent_word;
    for (uint32_t s = 0; s < N; ++s) node.child[s] = kWideEmpty;
    // Inner children are pushed in reverse so that slot 0's subtree is numbered first.
    for (uint32_t s = uint32_t(c.cut.size()); s-- > 0;) {
      const BinaryNode& n = tree_node_at(tree, c.cut[s], "wide layouts");
      set_slot(bounds, s, n.box);
      if (leaves.block_count[c.cut[s]] != 0) {
        node.child[s] = wide_leaf_word(leaves.first_block[c.cut[s]], leaves.block_count[c.cut[s]]);
      } else {
        todo.push_back({c.cut[s], (index << 3) | s});
      }
    }
    for (uint32_t a = 0; a < 6; ++a)
      for (uint32_t s = 0; s < N; ++s) node.bounds[a][s] = bounds[a][s];
    uint32_t geo_masks[N];
    for (uint32_t j = 0; j < c.opened.size(); ++j) {
      const BinaryNode& o = tree.nodes[c.opened[j]];
      geo_masks[j] = raycode_geo_mask(tree.nodes[o.child[0]].box, tree.nodes[o.child[1]].box);
    }
    for (uint32_t oct = 0; oct < 8; ++oct) {
      uint32_t slots[N], count = 0;
      if (c.opened.empty()) {
        slots[count++] = 0;
      } else {
        geo_order(tree, c, geo_masks, it.src, oct, slots, count);
      }
      for (uint32_t s = uint32_t(c.cut.size()); s < N; ++s) slots[count++] = s;
      set_order(node, oct, slots);
    }
  }
  return out;
}

template <uint32_t N>
void validate(const NodeArray<WideNode<N>>& nodes, std::span<const WideTriangles4> blocks,
              uint32_t ref_count) {
  const char* what = N == 4 ? "wide4 layout" : "wide8 layout";
  if (nodes.empty()) {
    if (!blocks.empty() || ref_count != 0)
      throw Error(fmt::format("{}: no nodes but {} references", what, ref_count));
    return;
  }
  if (nodes[0].parent != 0) throw Error(fmt::format("{}: the root has a parent link", what));
  std::vector<uint8_t> block_seen(blocks.size(), 0);
  uint64_t used_lanes = 0;
  const auto inside = [](const Box3f& in, const Box3f& out) {
    return in.lo.x >= out.lo.x && in.lo.y >= out.lo.y && in.lo.z >= out.lo.z &&
           in.hi.x <= out.hi.x && in.hi.y <= out.hi.y && in.hi.z <= out.hi.z;
  };
  checked_walk(nodes.size(), what, kNoUnreachedNode, [&](uint32_t k, auto&& push) {
    const WideNode<N>& n = nodes[k];
    if (n.child_count < 1 || n.child_count > N)
      throw Error(fmt::format("{}: node {} has {} children", what, k, n.child_count));
    if (k > 0 && (n.parent_node() >= nodes.size() || n.slot_in_parent() >= N ||
                  nodes[n.parent_node()].child[n.slot_in_parent()] != k))
      throw Error(fmt::format("{}: node {} has a wrong parent link", what, k));
    // Read through the parent link only once it is known to be in range.
    const Box3f own = k == 0 ? Box3f{} : nodes[n.parent_node()].box(n.slot_in_parent());
    for (uint32_t s = 0; s < N; ++s) {
      const uint32_t w = n.child[s];
      const Box3f b = n.box(s);
      if (s >= n.child_count) {
        if (w != kWideEmpty || !(b.lo.x == INFINITY && b.hi.x == -INFINITY && b.lo.y == INFINITY &&
                                 b.hi.y == -INFINITY && b.lo.z == INFINITY && b.hi.z == -INFINITY))
          throw Error(fmt::format("{}: node {} slot {} should be empty", what, k, s));
        continue;
      }
      if (w == kWideEmpty) throw Error(fmt::format("{}: node {} slot {} is empty", what, k, s));
      if (k > 0 && !inside(b, own))
        throw Error(fmt::format("{}: node {} child {} box is not inside the node's", what, k, s));
      if (wide_is_leaf(w)) {
        const uint64_t first = wide_leaf_first(w), count = wide_leaf_count(w);
        if (first + count > blocks.size())
          throw Error(fmt::format("{}: node {} leaf blocks out of range", what, k));
        for (uint64_t b2 = first; b2 < first + count; ++b2) {
          // Leaves share blocks (make_wide_leaves): a block's lanes are counted once.
          if (block_seen[b2]) continue;
          block_seen[b2] = 1;
          bool gap = false;
          for (uint32_t lane = 0; lane < 4; ++lane) {
            const bool used = blocks[b2].prim[lane] != kWideNoPrim;
            if (used && gap)
              throw Error(fmt::format("{}: block {} has an unused lane first", what, b2));
            gap = gap || !used;
            used_lanes += used;
          }
        }
      } else {
        push(w);
      }
    }
    for (uint32_t oct = 0; oct < 8; ++oct) {
      uint32_t seen = 0;
      for (uint32_t p = 0; p < N; ++p) {
        const uint32_t s = n.order_slot(oct, p);
        if (s >= N || (seen >> s) & 1u || (p < n.child_count) != (s < n.child_count))
          throw Error(
              fmt::format("{}: node {} octant {} order is not a permutation with empty "
                          "slots last",
                          what, k, oct));
        seen |= 1u << s;
      }
    }
  });
  for (size_t b = 0; b < blocks.size(); ++b)
    if (!block_seen[b]) throw Error(fmt::format("{}: block {} in no leaf", what, b));
  if (used_lanes > ref_count || (ref_count > 0 && used_lanes == 0))
    throw Error(fmt::format("{}: {} references in the blocks for {} in the tree", what, used_lanes,
                            ref_count));
}

template NodeArray<WideNode<4>> make_wide_layout<4>(const BinaryTree&, const WideLeaves&);
template NodeArray<WideNode<8>> make_wide_layout<8>(const BinaryTree&, const WideLeaves&);
template void validate<4>(const NodeArray<WideNode<4>>&, std::span<const WideTriangles4>, uint32_t);
template void validate<8>(const NodeArray<WideNode<8>>&, std::span<const WideTriangles4>, uint32_t);

}  // namespace raycode
