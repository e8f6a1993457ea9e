// Binned SAH builder (Wald 2007), task-parallel with oneTBB and deterministic.
//
// Determinism: the tree depends only on the input, never on the thread count. Binning and box
// reductions are min/max/count (exact in any order); the partition algorithm is chosen by node
// size alone (stable block partition above kBigNode references, in-place Hoare partition
// below); nodes are written into slots fixed by the reference range (the subtree of a range of
// N references has at most 2N-1 nodes, so the lower child of slot s is s+1 and the upper one
// s+2·N_L) and renumbered in pre-order at the end.
#include "raycode/build/sah.hpp"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/parallel_reduce.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <memory>
#include <vector>

#include "build/binning.hpp"
#include "raycode/core/error.hpp"

namespace raycode {
namespace {

constexpr uint32_t kBigNode = 1u << 16;      // parallel binning + stable block partition above
constexpr uint32_t kTaskNode = 4096;         // children built as parallel tasks above
constexpr uint32_t kBlock = 8192;            // block of the stable partition (fixed: determinism)

// A node while building, 32 bytes; trivially constructible, so the slot array is not
// zero-filled. Leaf: a = first ref, b = count (1..255). Inner: a = slot of the upper child (the
// lower one is the next slot), b = kInner | axis.
struct Slot {
  float lo[3], hi[3];
  uint32_t a, b;
};
constexpr uint32_t kInner = 1u << 31;

struct Ctx {
  PrimRef* refs;
  PrimRef* scratch;  // size of refs when the root is big, else null
  Slot* slots;
  SahCosts costs;
  uint32_t bins, min_leaf, max_leaf;
  bool parallel;
};

// Box and centroid bounds of a range (SIMD where available: this runs once per reference in
// every partition).
struct Bounds {
#if defined(__SSE4_1__)
  __m128 lo, hi, clo, chi;
  uint32_t n;
  void reset() {
    lo = clo = _mm_set1_ps(INFINITY), hi = chi = _mm_set1_ps(-INFINITY);
    n = 0;
  }
  void add(const PrimRef& p) {
    const __m128 l = _mm_and_ps(_mm_loadu_ps(p.lo), lanes3());
    const __m128 h = _mm_and_ps(_mm_loadu_ps(p.hi), lanes3());
    const __m128 c = simd_center(l, h);
    lo = _mm_min_ps(lo, l), hi = _mm_max_ps(hi, h);
    clo = _mm_min_ps(clo, c), chi = _mm_max_ps(chi, c);
    ++n;
  }
  void merge(const Bounds& o) {
    lo = _mm_min_ps(lo, o.lo), hi = _mm_max_ps(hi, o.hi);
    clo = _mm_min_ps(clo, o.clo), chi = _mm_max_ps(chi, o.chi);
    n += o.n;
  }
  static Box3f to_box(__m128 l, __m128 h) {
    alignas(16) float a[4], b[4];
    _mm_store_ps(a, l), _mm_store_ps(b, h);
    return {{a[0], a[1], a[2]}, {b[0], b[1], b[2]}};
  }
  Box3f box() const { return to_box(lo, hi); }
  Box3f cbox() const { return to_box(clo, chi); }
#else
  CountedBox b, c;
  uint32_t n;
  void reset() { b.reset(), c.reset(), n = 0; }
  void add(const PrimRef& p) {
    b.add(p);
    c.add_point(p.center(0), p.center(1), p.center(2));
    ++n;
  }
  void merge(const Bounds& o) { b.merge(o.b), c.merge(o.c), n += o.n; }
  Box3f box() const { return b.box(); }
  Box3f cbox() const { return c.box(); }
#endif
};

Bounds range_bounds(const Ctx& c, uint32_t begin, uint32_t end) {
  auto serial = [&](uint32_t b, uint32_t e, Bounds acc) {
    for (uint32_t i = b; i < e; ++i) acc.add(c.refs[i]);
    return acc;
  };
  Bounds init;
  init.reset();
  if (!c.parallel || end - begin <= kBigNode) return serial(begin, end, init);
  return tbb::parallel_reduce(
      tbb::blocked_range<uint32_t>(begin, end, kBlock), init,
      [&](const tbb::blocked_range<uint32_t>& r, Bounds acc) { return serial(r.begin(), r.end(), acc); },
      [](Bounds a, const Bounds& b) { a.merge(b); return a; });
}

// Bins a range and sweeps it; the bins live in this frame only (not across the recursion).
ObjectSplit find_object_split(const Ctx& c, uint32_t begin, uint32_t end, const CentroidMap& map) {
  const uint32_t n = end - begin;
  if (!c.parallel || n <= kBigNode) {
    ObjectBins bins;
    bins.reset(map.bins);
    bins.add_range(c.refs + begin, n, map);
    return sweep_object_bins(bins, map, c.costs);
  }
  const uint32_t blocks = (n + kBlock - 1) / kBlock;
  std::vector<ObjectBins> part(blocks);
  tbb::parallel_for(uint32_t(0), blocks, [&](uint32_t k) {
    const uint32_t b = begin + k * kBlock, e = std::min(end, b + kBlock);
    part[k].reset(map.bins);
    part[k].add_range(c.refs + b, e - b, map);
  });
  for (uint32_t k = 1; k < blocks; ++k) part[0].merge(part[k]);
  return sweep_object_bins(part[0], map, c.costs);
}

// The predicate of a split: true for the lower side.
struct SplitSide {
  const CentroidMap* map;  // null: split by index at `mid`
  int axis;
  uint32_t pos;
  bool lower(const PrimRef& p) const { return map->bin(p, axis) < pos; }
};

// In-place Hoare partition; returns the first upper index and the bounds of both sides.
uint32_t partition_small(const Ctx& c, uint32_t begin, uint32_t end, const SplitSide& side,
                         Bounds& lower, Bounds& upper) {
  PrimRef* p = c.refs;
  uint32_t l = begin, r = end;
  for (;;) {
    while (l < r && side.lower(p[l])) lower.add(p[l++]);
    while (l < r && !side.lower(p[r - 1])) upper.add(p[--r]);
    if (l >= r) break;
    std::swap(p[l], p[r - 1]);
    lower.add(p[l++]);
    upper.add(p[--r]);
  }
  return l;
}

// Stable partition through the scratch array in fixed blocks (parallel when allowed); the
// result is unique, so it is the same with any thread count.
uint32_t partition_big(const Ctx& c, uint32_t begin, uint32_t end, const SplitSide& side,
                       Bounds& lower, Bounds& upper) {
  const uint32_t n = end - begin, blocks = (n + kBlock - 1) / kBlock;
  struct Block {
    Bounds lo, hi;
    uint32_t lower_offset, upper_offset;
  };
  std::vector<Block> blk(blocks);
  auto each_block = [&](auto&& f) {
    if (c.parallel) tbb::parallel_for(uint32_t(0), blocks, f);
    else for (uint32_t k = 0; k < blocks; ++k) f(k);
  };
  each_block([&](uint32_t k) {
    Block& B = blk[k];
    B.lo.reset(), B.hi.reset();
    const uint32_t b = begin + k * kBlock, e = std::min(end, b + kBlock);
    for (uint32_t i = b; i < e; ++i) (side.lower(c.refs[i]) ? B.lo : B.hi).add(c.refs[i]);
  });
  uint32_t lower_total = 0;
  for (const Block& B : blk) lower_total += B.lo.n;
  uint32_t lo_off = begin, hi_off = begin + lower_total;
  for (Block& B : blk) {
    B.lower_offset = lo_off, B.upper_offset = hi_off;
    lo_off += B.lo.n, hi_off += B.hi.n;
    lower.merge(B.lo), upper.merge(B.hi);
  }
  each_block([&](uint32_t k) {
    uint32_t lo = blk[k].lower_offset, hi = blk[k].upper_offset;
    const uint32_t b = begin + k * kBlock, e = std::min(end, b + kBlock);
    for (uint32_t i = b; i < e; ++i) c.scratch[side.lower(c.refs[i]) ? lo++ : hi++] = c.refs[i];
  });
  each_block([&](uint32_t k) {
    const uint32_t b = begin + k * kBlock, e = std::min(end, b + kBlock);
    std::copy(c.scratch + b, c.scratch + e, c.refs + b);
  });
  return begin + lower_total;
}

void set_box(Slot& s, const Box3f& b) {
  for (int a = 0; a < 3; ++a) s.lo[a] = b.lo[a], s.hi[a] = b.hi[a];
}

// Builds the subtree of refs [begin, end) into `slot`; returns its node count.
uint32_t build_node(const Ctx& c, uint32_t slot, uint32_t begin, uint32_t end, uint32_t depth,
                    const Bounds& bounds) {
  Slot& s = c.slots[slot];
  const Box3f box = bounds.box();
  set_box(s, box);
  const uint32_t n = end - begin;
  auto make_leaf = [&] {
    if (n > kMaxLeafRefs)
      throw Error(fmt::format("sah: {} references left at the depth limit {} (leaf limit {})", n,
                              kMaxDepth, kMaxLeafRefs));
    s.a = begin, s.b = n;
    return 1u;
  };
  if (n <= c.min_leaf || depth >= kMaxDepth) return make_leaf();

  // Fewer bins for small nodes (as Embree does, 4 + n/20): there the fixed cost of the bins
  // and the sweep dominates, and on Sponza the SAH cost even drops slightly.
  const uint32_t bins = std::min(c.bins, 4 + n / 20);
  const Box3f cbox = bounds.cbox();
  const CentroidMap map(cbox, bins);
  // Depth guard: a node with n <= 127·2^r (r levels left) that is split by SAH has children
  // below 254·2^(r-1), which halving (object median) fits into leaves of <= 254 at the depth
  // limit. So halve from here on when n exceeds that bound; the limit error is then reachable
  // only past 127·2^63 references. Never triggers on ordinary scenes (r >= 40 above depth 24).
  const uint32_t levels_left = kMaxDepth - depth;
  const bool must_halve =
      levels_left < 40 && uint64_t(n) > (uint64_t(kMaxLeafRefs / 2) << levels_left);
  ObjectSplit split;
  if (map.any_usable() && !must_halve) split = find_object_split(c, begin, end, map);

  Bounds lower, upper;
  uint32_t mid = begin;
  int axis = 0;
  if (split.valid()) {
    const float area = box.area();
    const float leaf_cost = c.costs.intersection * float(n) * area;
    if (n <= c.max_leaf && leaf_cost <= c.costs.traversal * area + split.cost) return make_leaf();
    const SplitSide side{&map, split.axis, split.pos};
    lower.reset(), upper.reset();
    mid = n > kBigNode ? partition_big(c, begin, end, side, lower, upper)
                       : partition_small(c, begin, end, side, lower, upper);
    axis = split.axis;
  }
  if (mid == begin || mid == end) {
    // No usable centroid axis (all centres equal), halving forced, or (never expected) a split
    // that left a side empty: median by index along the largest centroid extent.
    if (n <= c.max_leaf) return make_leaf();
    axis = cbox.largest_axis();
    mid = begin + n / 2;
    if (map.any_usable())
      std::nth_element(c.refs + begin, c.refs + mid, c.refs + end, [&](const PrimRef& a, const PrimRef& b) {
        const float ca = a.center(axis), cb = b.center(axis);
        return ca < cb || (ca == cb && a.id < b.id);
      });
    lower.reset(), upper.reset();
    for (uint32_t i = begin; i < mid; ++i) lower.add(c.refs[i]);
    for (uint32_t i = mid; i < end; ++i) upper.add(c.refs[i]);
  }

  s.a = slot + 2 * (mid - begin);
  s.b = kInner | uint32_t(axis);
  uint32_t nl = 0, nr = 0;
  auto left = [&] { nl = build_node(c, slot + 1, begin, mid, depth + 1, lower); };
  auto right = [&] { nr = build_node(c, s.a, mid, end, depth + 1, upper); };
  if (c.parallel && n > kTaskNode) tbb::parallel_invoke(left, right);
  else left(), right();
  return 1 + nl + nr;
}

BinaryTree build(std::span<const Triangle> tris, const SahConfig& cfg, bool parallel) {
  BinaryTree tree;
  const uint32_t n = static_cast<uint32_t>(tris.size());
  std::unique_ptr<PrimRef[]> refs(new PrimRef[n]);
  std::unique_ptr<PrimRef[]> scratch(n > kBigNode ? new PrimRef[n] : nullptr);
  std::unique_ptr<Slot[]> slots(new Slot[2 * size_t(n) - 1]);
  Ctx c{refs.get(), scratch.get(), slots.get(), cfg.costs, cfg.bins,
        std::clamp<uint32_t>(cfg.min_leaf_refs, 1, kMaxLeafRefs),
        std::clamp<uint32_t>(cfg.max_leaf_refs, 1, kMaxLeafRefs), parallel};
  c.min_leaf = std::min(c.min_leaf, c.max_leaf);

  auto setup = [&](uint32_t b, uint32_t e) {
    for (uint32_t i = b; i < e; ++i) {
      if (!tris[i].is_finite())
        throw Error(fmt::format("sah: triangle {} has a NaN or infinite vertex", i));
      refs[i] = PrimRef::make(tris[i].bounds(), i);
    }
  };
  if (parallel && n > kBigNode)
    tbb::parallel_for(tbb::blocked_range<uint32_t>(0, n, kBlock),
                      [&](const tbb::blocked_range<uint32_t>& r) { setup(r.begin(), r.end()); });
  else setup(0, n);

  const uint32_t count = build_node(c, 0, 0, n, 1, range_bounds(c, 0, n));

  // Pre-order renumbering: root 0, lower child = parent + 1.
  tree.nodes.resize(count);
  struct Item {
    uint32_t slot, parent, side;
  };
  Item stack[2 * kMaxDepth + 2];
  uint32_t top = 0, next = 0;
  stack[top++] = {0, ~0u, 0};
  while (top) {
    const Item it = stack[--top];
    const Slot& s = slots[it.slot];
    const uint32_t k = next++;
    if (it.parent != ~0u) tree.nodes[it.parent].child[it.side] = k;
    BinaryNode& out = tree.nodes[k];
    out.box = {{s.lo[0], s.lo[1], s.lo[2]}, {s.hi[0], s.hi[1], s.hi[2]}};
    if (!(s.b & kInner)) {
      out.first_ref = s.a, out.ref_count = s.b, out.split_axis = -1;
    } else {
      out.split_axis = int32_t(s.b & 3u);
      stack[top++] = {s.a, k, 1};
      stack[top++] = {it.slot + 1, k, 0};
    }
  }
  tree.refs.resize(n);
  for (uint32_t i = 0; i < n; ++i) tree.refs[i] = refs[i].id;
  return tree;
}

}  // namespace

uint64_t sah_peak_bytes(size_t triangle_count) {
  const uint64_t n = triangle_count;
  if (n == 0) return 0;
  // refs + scratch (big inputs) + slots + the output (at most 2n-1 nodes, n refs).
  return n * sizeof(PrimRef) * (n > kBigNode ? 2 : 1) + (2 * n - 1) * sizeof(Slot) +
         (2 * n - 1) * sizeof(BinaryNode) + n * sizeof(uint32_t);
}

BinaryTree build_sah(std::span<const Triangle> triangles, const SahConfig& config) {
  if (config.bins < 2 || config.bins > kMaxSahBins)
    throw Error(fmt::format("sah: bins must be between 2 and {} (got {})", kMaxSahBins, config.bins));
  const SahCosts& k = config.costs;
  if (!(k.traversal >= 0.f && k.intersection > 0.f && is_finite(k.traversal) &&
        is_finite(k.intersection)))
    throw Error("sah: cost constants must be finite, traversal >= 0 and intersection > 0");
  if (triangles.size() >= (size_t(1) << 31))
    throw Error(fmt::format("sah: {} triangles exceed the limit of 2^31", triangles.size()));
  if (triangles.empty()) return {};
  if (config.threads == 1) return build(triangles, config, false);
  if (config.threads == 0) return build(triangles, config, true);
  tbb::task_arena arena(static_cast<int>(config.threads));
  return arena.execute([&] { return build(triangles, config, true); });
}

}  // namespace raycode
