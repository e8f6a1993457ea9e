// The top-down driver's shared operations; see build/top_down.hpp.
#include "build/top_down.hpp"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <limits>

#include "raycode/core/error.hpp"

namespace raycode {
namespace {

constexpr uint32_t kBigNode = 1u << 16;       // stable block partition above (else in place)
constexpr uint32_t kBlock = 8192;             // block of the stable partition (fixed: determinism)
constexpr uint32_t kChunk = 4096;             // chunk of the root setup

// Box and centroid bounds of a set of references, and their count.
struct Bounds {
  VBox box, centers;
  uint32_t n = 0;
  void add(const PrimRef& p) { add(ref_lo(p), ref_hi(p)); }
  // The same from the box's corners (lane 3 zero), without reading back a reference just
  // written: a 16-byte load of scalar stores cannot be forwarded and stalls.
  void add(V4 lo, V4 hi) {
    box.lo = vmin(box.lo, lo), box.hi = vmax(box.hi, hi);
    centers.extend(lo * splat(0.5f) + hi * splat(0.5f));
    ++n;
  }
  void merge(const Bounds& o) {
    box.extend(o.box), centers.extend(o.centers);
    n += o.n;
  }
};

// Runs f(k) for k in [0, count) as parallel tasks.
template <class F>
void for_each_block(uint32_t count, F&& f) {
  tbb::parallel_for(uint32_t(0), count, f);
}

}  // namespace

void check_sah_config(const char* name, const SahConfig& c) {
  if (c.bins < 2 || c.bins > kMaxSahBins)
    throw Error(fmt::format("{}: bins must be between 2 and {} (got {})", name, kMaxSahBins, c.bins));
  const SahCosts& k = c.costs;
  if (!(k.traversal >= 0.f && k.intersection > 0.f && is_finite(k.traversal) &&
        is_finite(k.intersection)))
    throw Error(fmt::format(
        "{}: cost constants must be finite, traversal >= 0 and intersection > 0", name));
}

BuildContext::BuildContext(std::span<const Triangle> triangles, const TopDownConfig& config)
    : tris_(triangles), cfg_(config) {
  cfg_.max_leaf_refs = std::clamp<uint32_t>(cfg_.max_leaf_refs, 1, kMaxLeafRefs);
  cfg_.min_leaf_refs = std::clamp<uint32_t>(cfg_.min_leaf_refs, 1, cfg_.max_leaf_refs);
  const uint64_t n = triangles.size();
  if (n >= (uint64_t(1) << 31))
    throw Error(fmt::format("{}: {} triangles exceed the limit of 2^31", cfg_.name, n));
  cap_ = std::max<uint64_t>(n, uint64_t(double(cfg_.ref_budget) * double(n)));
  if (cap_ > std::numeric_limits<uint32_t>::max() - 1)
    throw Error(fmt::format("{}: {} references exceed the 32-bit limit", cfg_.name, cap_));
  // Not value-initialised (PrimRef is trivial): pages of room that no split uses are never
  // touched, and the rest are first touched by the tasks that fill them.
  refs_.reset(new PrimRef[cap_]);
  mem_.add(int64_t(cap_ * sizeof(PrimRef)));
}

BuildNode BuildContext::make_root() {
  const uint32_t n = uint32_t(tris_.size());
  const uint32_t chunks = (n + kChunk - 1) / kChunk;
  std::vector<Bounds> part(chunks);
  std::atomic<uint32_t> first_bad{n};  // the lowest index of a non-finite triangle
  for_each_block(chunks, [&](uint32_t c) {
    const uint32_t e = std::min(n, (c + 1) * kChunk);
    for (uint32_t i = c * kChunk; i < e; ++i) {
      if (!tris_[i].is_traceable()) {
        uint32_t seen = first_bad.load();
        while (i < seen && !first_bad.compare_exchange_weak(seen, i)) {
        }
        return;
      }
      const Box3f b = tris_[i].bounds();
      refs_[i] = PrimRef::make(b, i);
      part[c].add(v4(b.lo), v4(b.hi));
    }
  });
  if (first_bad.load() < n)
    throw Error(fmt::format("{}: triangle {} {}", cfg_.name, first_bad.load(),
                            triangle_problem(tris_[first_bad.load()])));
  Bounds all;
  for (const Bounds& b : part) all.merge(b);
  BuildNode root;
  root.end = n;
  root.cap = uint32_t(cap_);
  root.box = all.box.box();
  root.cbox = all.centers.box();
  return root;
}

ObjectSplit BuildContext::find_object_split(const BuildNode& node, const CentroidMap& map,
                                            const SahCosts& costs) const {
  ObjectBins bins;
  bin_in_chunks(
      node,
      [&](uint32_t b, uint32_t e, ObjectBins& out) {
        out.reset(map.bins);
        out.add_range(refs_.get() + b, e - b, map);
      },
      bins);
  return sweep_object_bins(bins, map, costs);
}

void BuildContext::share_room(const BuildNode& node, uint32_t nl, uint32_t nr, BuildNode& lower,
                              BuildNode& upper) {
  const uint64_t room = uint64_t(node.cap) - node.begin - nl - nr;
  const uint32_t room_l = uint32_t(room * nl / (uint64_t(nl) + nr));
  lower.begin = node.begin;
  lower.end = node.begin + nl;
  lower.cap = lower.end + room_l;
  upper.begin = lower.cap;
  upper.end = upper.begin + nr;
  upper.cap = node.cap;
  lower.depth = upper.depth = node.depth + 1;
}

Box3f BuildContext::centroid_bounds(const BuildNode& node) const {
  VBox c;
  for (uint32_t i = node.begin; i < node.end; ++i) c.extend(ref_center(refs_[i]));
  return c.box();
}

namespace {

// The children of a split whose lower side is refs[node.begin, +nl) and upper side follows:
// shares the room and moves the upper side to the start of its share.
void make_children(PrimRef* refs, const BuildNode& node, const Bounds& lo, const Bounds& hi,
                   BuildNode& lower, BuildNode& upper) {
  BuildContext::share_room(node, lo.n, hi.n, lower, upper);
  if (upper.begin != node.begin + lo.n)
    std::copy_backward(refs + node.begin + lo.n, refs + node.begin + lo.n + hi.n,
                       refs + upper.end);
  lower.box = lo.box.box(), lower.cbox = lo.centers.box();
  upper.box = hi.box.box(), upper.cbox = hi.centers.box();
}

}  // namespace

bool BuildContext::partition(const BuildNode& node, const CentroidMap& map, int axis, uint32_t pos,
                             BuildNode& lower, BuildNode& upper) {
  auto is_lower = [&](const PrimRef& p) { return map.bin(p, axis) < pos; };
  PrimRef* p = refs_.get();
  const uint32_t begin = node.begin, end = node.end, n = node.size();
  Bounds lo, hi;
  if (n <= kBigNode) {
    // In-place Hoare partition.
    uint32_t l = begin, r = end;
    for (;;) {
      while (l < r && is_lower(p[l])) lo.add(p[l++]);
      while (l < r && !is_lower(p[r - 1])) hi.add(p[--r]);
      if (l >= r) break;
      std::swap(p[l], p[r - 1]);
      lo.add(p[l++]);
      hi.add(p[--r]);
    }
  } else {
    // Stable partition through the scratch array in fixed blocks, as parallel tasks; its result
    // is unique, so it is the same with any thread count.
    const uint32_t blocks = (n + kBlock - 1) / kBlock;
    struct Block {
      Bounds lo, hi;
      uint32_t lower_offset = 0, upper_offset = 0;
    };
    std::vector<Block> blk(blocks);
    for_each_block(blocks, [&](uint32_t k) {
      const uint32_t b = begin + k * kBlock, e = std::min(end, b + kBlock);
      for (uint32_t i = b; i < e; ++i) (is_lower(p[i]) ? blk[k].lo : blk[k].hi).add(p[i]);
    });
    uint32_t lower_total = 0;
    for (const Block& b : blk) lower_total += b.lo.n;
    uint32_t lo_off = begin, hi_off = begin + lower_total;
    for (Block& b : blk) {
      b.lower_offset = lo_off, b.upper_offset = hi_off;
      lo_off += b.lo.n, hi_off += b.hi.n;
      lo.merge(b.lo), hi.merge(b.hi);
    }
    // The scratch of this node only, freed when it is partitioned: the big nodes are the top
    // levels, so the build's later (and larger) node arrays never coexist with a whole-size
    // scratch, and concurrent siblings' scratches sum to at most their parent's.
    const std::unique_ptr<PrimRef[]> scratch(new PrimRef[n]);
    mem_.add(int64_t(uint64_t(n) * sizeof(PrimRef)));
    PrimRef* s = scratch.get();  // s[i - begin] for i in [begin, end)
    for_each_block(blocks, [&](uint32_t k) {
      uint32_t l = blk[k].lower_offset - begin, h = blk[k].upper_offset - begin;
      const uint32_t b = begin + k * kBlock, e = std::min(end, b + kBlock);
      for (uint32_t i = b; i < e; ++i) s[is_lower(p[i]) ? l++ : h++] = p[i];
    });
    for_each_block(blocks, [&](uint32_t k) {
      const uint32_t b = begin + k * kBlock, e = std::min(end, b + kBlock);
      std::copy(s + (b - begin), s + (e - begin), p + b);
    });
    mem_.sub(int64_t(uint64_t(n) * sizeof(PrimRef)));
  }
  if (lo.n == 0 || hi.n == 0) return false;
  make_children(p, node, lo, hi, lower, upper);
  return true;
}

int BuildContext::median_split(const BuildNode& node, BuildNode& lower, BuildNode& upper) {
  const int axis = node.cbox.largest_axis();
  const uint32_t nl = node.size() / 2;
  PrimRef* p = refs_.get();
  std::nth_element(p + node.begin, p + node.begin + nl, p + node.end,
                   [&](const PrimRef& x, const PrimRef& y) {
                     const float cx = x.center(axis), cy = y.center(axis);
                     return cx < cy || (cx == cy && x.id < y.id);
                   });
  Bounds lo, hi;
  for (uint32_t i = node.begin; i < node.begin + nl; ++i) lo.add(p[i]);
  for (uint32_t i = node.begin + nl; i < node.end; ++i) hi.add(p[i]);
  make_children(p, node, lo, hi, lower, upper);
  return axis;
}

namespace top_down_detail {

void reserve_nodes(BuildContext& ctx, std::vector<BinaryNode>& v, uint32_t n) {
  // A binary tree over n references has at most 2n - 1 nodes; SAH trees of leaves of a few
  // references have about 1.25 n, and growing by doubling from empty costs copies.
  v.reserve(size_t(n) + n / 4 + 16);
  ctx.memory().add(int64_t(v.capacity() * sizeof(BinaryNode)));
}

void append_subtree(BuildContext& ctx, std::vector<BinaryNode>& out,
                    const std::vector<BinaryNode>& sub) {
  const uint32_t offset = uint32_t(out.size());
  const size_t old = out.capacity();
  out.reserve(out.size() + sub.size());
  ctx.memory().add(int64_t((out.capacity() - old) * sizeof(BinaryNode)));
  out.insert(out.end(), sub.begin(), sub.end());
  for (BinaryNode *d = out.data() + offset, *e = out.data() + out.size(); d != e; ++d)
    if (!d->is_leaf()) d->child[0] += offset, d->child[1] += offset;
}

void throw_leaf_limit(const BuildContext& ctx, const BuildNode& node) {
  throw Error(fmt::format("{}: {} references left at the depth limit {} (leaf limit {})",
                          ctx.config().name, node.size(), kMaxDepth, kMaxLeafRefs));
}

void finish_tree(BuildContext& ctx, std::vector<BinaryNode>& nodes, BinaryTree& tree) {
  // Compact the references in node order (the working array has gaps of unused room): offsets
  // first (serial, cheap), then the copies as parallel tasks.
  std::vector<uint32_t> src(nodes.size());
  uint64_t used = 0;
  for (size_t k = 0; k < nodes.size(); ++k) {
    BinaryNode& nd = nodes[k];
    if (!nd.is_leaf()) continue;
    src[k] = nd.first_ref;
    nd.first_ref = uint32_t(used);
    used += nd.ref_count;
  }
  const bool boxes = ctx.config().keep_ref_boxes;
  tree.refs.resize(used);
  if (boxes) tree.ref_boxes.resize(used);
  ctx.memory().add(int64_t(used * (sizeof(uint32_t) + (boxes ? sizeof(Box3f) : 0))));
  const PrimRef* refs = ctx.refs();
  tbb::parallel_for(tbb::blocked_range<size_t>(0, nodes.size(), 4096), [&](const auto& r) {
    for (size_t k = r.begin(); k < r.end(); ++k) {
      const BinaryNode& nd = nodes[k];
      for (uint32_t i = 0; i < nd.ref_count; ++i) {
        tree.refs[nd.first_ref + i] = refs[src[k] + i].id;
        if (boxes) tree.ref_boxes[nd.first_ref + i] = refs[src[k] + i].box();
      }
    }
  });
  tree.nodes = std::move(nodes);
  tree.peak_bytes = uint64_t(ctx.memory().peak.load());
}

}  // namespace top_down_detail
}  // namespace raycode
