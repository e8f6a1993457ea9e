#pragma once
// The top-down driver shared by build_sah, build_median and build_sbvh (the structure of
// madmann91/bvh's TopDownSahBuilder: one driver, a builder supplies only how it splits).
//
// The driver owns everything that is not the split choice: the input checks (one place, one
// message each), the reference array, the leaf rules (min / max leaf size, the leaf limit), the
// depth guard, the fallback split, the partition with the children's bounds, the order of the
// output nodes, parallel tasks inside the caller's thread count and the memory accounting.
//
// A node owns refs[begin, end) and the free room refs[end, cap): spatial splits add references
// (cap > end only for them); a split hands each child its references and a share of the room in
// proportion to its reference count. So a reference budget is respected by construction, memory
// is bounded up front, and no shared counter makes the tree depend on thread timing. Subtrees
// are built by oneTBB tasks, the lower one straight into its parent's node vector and the upper
// one into its own, appended after it: depth-first pre-order (root 0, lower child = parent + 1),
// the numbering of a sequential build. Every reduction is a min, a max or a count and the
// partition algorithm depends on the node size only, so the tree never depends on the thread
// count.
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "build/binning.hpp"
#include "raycode/build/sah.hpp"
#include "raycode/geom/triangle.hpp"
#include "raycode/layout/binary_tree.hpp"

namespace raycode {

// A node while it is built.
struct BuildNode {
  uint32_t begin = 0, end = 0, cap = 0, depth = 1;
  Box3f box, cbox;  // bounds of the reference boxes and of their centres
  uint32_t size() const { return end - begin; }
  uint32_t room() const { return cap - end; }
};

// What a builder decided for a node.
enum class SplitDecision {
  Leaf,      // make the node a leaf (the driver checks the leaf limit)
  Split,     // the builder performed a split into the two children it filled
  Fallback,  // no usable split: the driver halves the node (or makes a leaf when it fits)
};

// Peak-tracking byte counter (builders' working memory, reported as BinaryTree::peak_bytes).
struct MemCounter {
  std::atomic<int64_t> now{0}, peak{0};
  void add(int64_t bytes) {
    const int64_t v = now.fetch_add(bytes) + bytes;
    int64_t p = peak.load();
    while (v > p && !peak.compare_exchange_weak(p, v)) {
    }
  }
  void sub(int64_t bytes) { now.fetch_sub(bytes); }
};

// The leaf rules and limits of a build, from the builder's config.
struct TopDownConfig {
  const char* name = "build";    // prefix of error messages
  uint32_t min_leaf_refs = 1;    // never split a node with this many references or fewer
  uint32_t max_leaf_refs = 8;    // a builder may make a leaf only up to this size
  float ref_budget = 1.f;        // room for ref_budget × triangles references
  bool keep_ref_boxes = false;   // fill BinaryTree::ref_boxes (references smaller than triangles)
};

// Bins refs[node.begin, node.end) through bin(begin, end, bins), which resets and fills `bins`:
// directly for small nodes, in fixed chunks as parallel tasks for big ones, merged in chunk
// order. Bins are unions (min / max) and counts, exact in any order, so the result does not
// depend on the chunking or the thread count.
template <class Bins, class F>
void bin_in_chunks(const BuildNode& node, F&& bin, Bins& bins) {
  constexpr uint32_t kParallelBinning = 16384, kChunk = 4096;
  const uint32_t n = node.size();
  if (n < kParallelBinning) return bin(node.begin, node.end, bins);
  const uint32_t chunks = (n + kChunk - 1) / kChunk;
  // Default-initialised (each chunk resets the bins it uses): value-initialising would clear
  // every bin of every chunk.
  const std::unique_ptr<Bins[]> part(new Bins[chunks]);
  tbb::parallel_for(uint32_t(0), chunks, [&](uint32_t c) {
    const uint32_t b = node.begin + c * kChunk;
    bin(b, b + kChunk < node.end ? b + kChunk : node.end, part[c]);
  });
  bins = part[0];
  for (uint32_t c = 1; c < chunks; ++c) bins.merge(part[c]);
}

// Checks the shared part of a builder's config (bins, cost constants); throws Error.
void check_sah_config(const char* name, const SahConfig& config);

// The state every split sees: the triangles, the references and the shared operations.
class BuildContext {
 public:
  BuildContext(std::span<const Triangle> triangles, const TopDownConfig& config);

  // Fills the references from the triangles (parallel) and returns the root node.
  BuildNode make_root();

  std::span<const Triangle> triangles() const { return tris_; }
  PrimRef* refs() const { return refs_.get(); }
  const TopDownConfig& config() const { return cfg_; }
  MemCounter& memory() { return mem_; }

  // The best object split of the node with `bins` centroid bins (parallel above a fixed size).
  ObjectSplit find_object_split(const BuildNode& node, const CentroidMap& map,
                                const SahCosts& costs) const;
  // Partitions the node by bin (map.bin(ref, axis) < pos goes to the lower child) and fills both
  // children (bounds from the partition). False, with the references still a permutation of the
  // node's, when one side came out empty.
  bool partition(const BuildNode& node, const CentroidMap& map, int axis, uint32_t pos,
                 BuildNode& lower, BuildNode& upper);
  // Object median on the largest centroid extent, ties by triangle id (index median when all
  // centres coincide): always halves the count, which the depth guard relies on.
  int median_split(const BuildNode& node, BuildNode& lower, BuildNode& upper);
  // The children's ranges of a split into nl lower and nr upper references (the lower child
  // starts at node.begin, the upper one where its share of the room begins).
  static void share_room(const BuildNode& node, uint32_t nl, uint32_t nr, BuildNode& lower,
                         BuildNode& upper);
  // Bounds of the centres of a child's references.
  Box3f centroid_bounds(const BuildNode& node) const;

 private:
  std::span<const Triangle> tris_;
  TopDownConfig cfg_;
  std::unique_ptr<PrimRef[]> refs_;
  uint64_t cap_ = 0;
  MemCounter mem_;
};

// Builds the tree: `splitter` is the builder's side, with
//   SplitDecision decide(BuildContext&, const BuildNode& node, BuildNode& lower,
//                        BuildNode& upper, int& axis)
//   void start(const BuildNode& root)   (called once, before the first decide)
// threads: 0 = all cores.
template <class Splitter>
BinaryTree build_top_down(std::span<const Triangle> triangles, const TopDownConfig& config,
                          uint32_t threads, Splitter& splitter);

// Runs f() on `threads` threads (0 = all cores, else a oneTBB arena of that many).
template <class F>
void run_with_threads(uint32_t threads, F&& f) {
  if (threads == 0) return f();
  tbb::task_arena arena{int(threads)};
  arena.execute(f);
}

namespace top_down_detail {

constexpr uint32_t kTaskNode = 4096;  // children built as parallel tasks above

void reserve_nodes(BuildContext& ctx, std::vector<BinaryNode>& v, uint32_t n);
void append_subtree(BuildContext& ctx, std::vector<BinaryNode>& out,
                    const std::vector<BinaryNode>& sub);
[[noreturn]] void throw_leaf_limit(const BuildContext& ctx, const BuildNode& node);

inline uint32_t ceil_log2(uint64_t x) {
  uint32_t r = 0;
  while ((uint64_t(1) << r) < x) ++r;
  return r;
}

// The depth guard: false when the node must be a leaf; `halve` when only halving keeps the
// tree within kMaxDepth.
inline bool depth_allows_split(const BuildNode& node, bool& halve) {
  if (node.depth >= kMaxDepth) return false;
  // Halving (the median split) needs `need` more levels to bring the node down to leaves of
  // kMaxLeafRefs; with two levels to spare, halve from here on. The leaf-limit error is then
  // reachable only past kMaxLeafRefs · 2^61 references.
  const uint32_t levels_left = kMaxDepth - node.depth;
  const uint32_t need = ceil_log2((uint64_t(node.size()) + kMaxLeafRefs - 1) / kMaxLeafRefs);
  if (need + 2 >= levels_left) {
    if (need == 0) return false;
    halve = true;
  }
  return true;
}

// Applies the driver's part of a decision (the fallback split); false makes a leaf.
inline bool apply_decision(BuildContext& ctx, SplitDecision d, const BuildNode& node,
                           BuildNode& lower, BuildNode& upper, int& axis) {
  if (d == SplitDecision::Leaf) return false;
  if (d == SplitDecision::Split) return true;
  if (node.size() <= ctx.config().max_leaf_refs) return false;
  axis = ctx.median_split(node, lower, upper);
  return true;
}

inline void make_leaf(const BuildContext& ctx, const BuildNode& node, BinaryNode& out) {
  if (node.size() > kMaxLeafRefs) throw_leaf_limit(ctx, node);
  out.first_ref = node.begin;
  out.ref_count = node.size();
}

void finish_tree(BuildContext& ctx, std::vector<BinaryNode>& nodes, BinaryTree& tree);

template <class Splitter>
struct Recursion {
  BuildContext& ctx;
  Splitter& splitter;

  void build(const BuildNode& node, std::vector<BinaryNode>& out) {
    const uint32_t k = uint32_t(out.size());
    if (out.size() == out.capacity()) {
      const size_t old = out.capacity(), grow = old > 16 ? old : 16;
      out.reserve(old + grow);
      ctx.memory().add(int64_t(grow * sizeof(BinaryNode)));
    }
    out.emplace_back();
    out[k].box = node.box;
    BuildNode lower, upper;
    int axis = -1;
    bool halve = false, split = false;
    if (node.size() > ctx.config().min_leaf_refs && depth_allows_split(node, halve)) {
      const SplitDecision d =
          halve ? SplitDecision::Fallback : splitter.decide(ctx, node, lower, upper, axis);
      split = apply_decision(ctx, d, node, lower, upper, axis);
    }
    if (!split) return make_leaf(ctx, node, out[k]);
    out[k].split_axis = axis;
    if (node.size() >= kTaskNode && tbb::this_task_arena::max_concurrency() > 1) {
      // The lower subtree goes straight into out (it follows this node in pre-order); only the
      // upper one is built aside and copied after it, so each join copies half the nodes.
      std::vector<BinaryNode> aside;
      reserve_nodes(ctx, aside, upper.size());
      tbb::parallel_invoke([&] { build(lower, out); }, [&] { build(upper, aside); });
      out[k].child[0] = k + 1;
      out[k].child[1] = uint32_t(out.size());
      append_subtree(ctx, out, aside);
      ctx.memory().sub(int64_t(aside.capacity() * sizeof(BinaryNode)));
    } else {
      out[k].child[0] = uint32_t(out.size());
      build(lower, out);
      out[k].child[1] = uint32_t(out.size());
      build(upper, out);
    }
  }
};

}  // namespace top_down_detail

template <class Splitter>
BinaryTree build_top_down(std::span<const Triangle> triangles, const TopDownConfig& config,
                          uint32_t threads, Splitter& splitter) {
  using namespace top_down_detail;
  BinaryTree tree;
  run_with_threads(threads, [&] {
    BuildContext ctx(triangles, config);
    if (triangles.empty()) return;
    const BuildNode root = ctx.make_root();
    splitter.start(root);
    std::vector<BinaryNode> nodes;
    reserve_nodes(ctx, nodes, root.size());
    Recursion<Splitter>{ctx, splitter}.build(root, nodes);
    finish_tree(ctx, nodes, tree);
  });
  return tree;
}

}  // namespace raycode
