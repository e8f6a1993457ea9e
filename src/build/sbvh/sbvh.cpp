// Spatial-split BVH builder (Stich, Friedrich, Dietrich, HPG 2009); see build/sbvh.hpp.
//
// Working memory: one reference array of floor(ref_budget × triangles) entries. A node owns
// refs[begin, end) and the free room refs[end, cap); a split hands each child its references
// and a share of the room proportional to its reference count. So the budget is respected by
// construction, memory is bounded up front, and no shared counter makes the tree depend on
// thread timing. Subtrees are built by oneTBB tasks, the lower one straight into its parent's
// node vector and the upper one into its own, appended after it: depth-first preorder, which
// numbers the nodes the same way a sequential build does. Only spatial splits whose children
// fit the node's room compete in the sweep.
//
// Where the time goes and what keeps it short. Measured (2-core machine, best of 5, wall):
// Sponza 66k triangles 485 ms → 107 ms on one thread, 56 ms on two (SAH 55.82 → 55.98);
// Conference 331k triangles 834 ms → 281 ms on one thread, 152 ms on two (SAH 33.25 → 33.22).
// - references are 32-byte PrimRefs and object splits use the SIMD centroid binning and sweep
//   of build/sah_binning.hpp (the code of build_sah);
// - spatial binning (most of the time) runs on 4-lane vectors (GCC/Clang vector extensions:
//   SSE/AVX on x86, NEON on ARM, scalar elsewhere). The three axes are binned in one pass over
//   the references. A reference inside one slab of an axis adds its box to that slab as it is;
//   only straddling references are swept plane by plane (sweep_axis): the triangle's vertices
//   sorted along the axis once, each crossed plane costs three multiply-adds and a select, with
//   no branch on the geometry (mispredictions dominated before) and no polygon clipping (the
//   piece of the whole triangle in the slab is cut to the reference box: a conservative
//   estimate). The split that wins is then performed exactly (perform_spatial clips the
//   triangle to the reference box, Sutherland–Hodgman), so the reference boxes are exact.
// - the axis is a template argument in the hot loops: a vector lane chosen at run time is
//   read through memory and stalled on the store of the vector;
// - small nodes use fewer bins (object_bins, spatial_bins), no spatial split is tried with
//   two references, and child centroid bounds are gathered by the partition itself.
// Every bin is a union of boxes (min / max) and integer counts, so any merge order of the
// parallel chunks gives bit-identical bins: the tree does not depend on the thread count.
#include "raycode/build/sbvh.hpp"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>
#if defined(__SSE__)
#include <immintrin.h>
#endif

#include "build/binning.hpp"
#include "raycode/core/error.hpp"

namespace raycode {
namespace {

constexpr uint32_t kMaxBins = 256;
constexpr uint32_t kParallelSubtree = 2048;   // refs from which the children are built as tasks
constexpr uint32_t kParallelBinning = 16384;  // refs from which a node bins in chunks as tasks
constexpr uint32_t kChunk = 4096;             // chunk size of parallel binning (fixed: determinism)

// A reference is a PrimRef: its chopped box (bounds of triangle ∩ the half-spaces of its spatial
// splits), the triangle index in `id` and in `aux` 1 when it was chopped (its box may be smaller
// than the triangle's, so cutting it again needs the clipped polygon), 0 for a whole triangle.
using Ref = PrimRef;

// ---- 4-lane vectors ------------------------------------------------------------------------
// Lane 3 is unused (kept 0 or ±inf consistently); all box math runs on lanes 0..2.
typedef float V4 __attribute__((vector_size(16)));
typedef int32_t I4 __attribute__((vector_size(16)));

inline V4 v4(float x, float y, float z) {
  return V4{x, y, z, 0.f};
}
inline V4 v4(Vec3f p) {
  return V4{p.x, p.y, p.z, 0.f};
}
inline V4 splat(float x) {
  return V4{x, x, x, x};
}
inline V4 vmin(V4 a, V4 b) {
  return b < a ? b : a;
}
inline V4 vmax(V4 a, V4 b) {
  return b > a ? b : a;
}
inline V4 load_lo(const Ref& r) {
  return V4{r.lo[0], r.lo[1], r.lo[2], 0.f};
}
inline V4 load_hi(const Ref& r) {
  return V4{r.hi[0], r.hi[1], r.hi[2], 0.f};
}

// An axis-aligned box as two vectors; empty = (+inf, −inf).
struct VBox {
  V4 lo = splat(INFINITY), hi = splat(-INFINITY);
  void extend(V4 p) { lo = vmin(lo, p), hi = vmax(hi, p); }
  void extend(const VBox& b) { lo = vmin(lo, b.lo), hi = vmax(hi, b.hi); }
  // Any of lanes 0..2 with !(lo <= hi). One vector compare: reading lanes one by one went
  // through memory and stalled on the store of the vector (12 % of the binning time).
  bool is_empty() const {
    const I4 bad = ~(lo <= hi);
#if defined(__SSE__)
    return (_mm_movemask_ps(__m128(bad)) & 7) != 0;
#else
    return (bad[0] | bad[1] | bad[2]) != 0;
#endif
  }
  Box3f box() const {
    return {{lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}};
  }
  static VBox of(const Box3f& b) {
    return {v4(b.lo), v4(b.hi)};
  }
  static VBox of(const Ref& r) {
    return {load_lo(r), load_hi(r)};
  }
};
// Surface area of a non-empty box.
inline float area(const VBox& b) {
  const V4 e = b.hi - b.lo;
  return 2.f * (e[0] * e[1] + e[1] * e[2] + e[2] * e[0]);
}

// ---- triangle clipping ---------------------------------------------------------------------
// A convex polygon: the triangle clipped by a box has at most 9 vertices. Rounding can, in
// principle, make a clipped polygon slightly non-convex; when a clip would overflow the capacity
// the caller falls back to the conservative box (reference box ∩ slab).
struct Poly {
  static constexpr int kCap = 16;
  Vec3f v[kCap];
  int n = 0;
};

// Sutherland–Hodgman against one plane, keeping x[axis] >= pos (upper) or <= pos. False on
// overflow. Points on the plane get exactly pos on axis.
bool clip_poly(const Poly& p, int axis, float pos, bool upper, Poly& out) {
  out.n = 0;
  for (int i = 0; i < p.n; ++i) {
    const Vec3f a = p.v[i], b = p.v[i + 1 == p.n ? 0 : i + 1];
    const float da = a[axis], db = b[axis];
    if (upper ? da >= pos : da <= pos) {
      if (out.n == Poly::kCap) return false;
      out.v[out.n++] = a;
    }
    if ((da < pos && db > pos) || (da > pos && db < pos)) {
      if (out.n == Poly::kCap) return false;
      Vec3f q = a + (b - a) * ((pos - da) / (db - da));
      q[axis] = pos;
      out.v[out.n++] = q;
    }
  }
  return true;
}

// The triangle clipped to box, which for a reference is exactly triangle ∩ the half-spaces of
// its spatial splits (those form a box containing the reference box). False on overflow or when
// rounding emptied it. Only the sides where the triangle sticks out are clipped.
bool clip_to_box(const Triangle& t, const Box3f& tb, const Box3f& box, Poly& out) {
  out.n = 3;
  out.v[0] = t.v0;
  out.v[1] = t.v1;
  out.v[2] = t.v2;
  Poly tmp;
  for (int a = 0; a < 3; ++a) {
    if (tb.lo[a] < box.lo[a]) {
      if (!clip_poly(out, a, box.lo[a], true, tmp)) return false;
      out = tmp;
    }
    if (tb.hi[a] > box.hi[a]) {
      if (!clip_poly(out, a, box.hi[a], false, tmp)) return false;
      out = tmp;
    }
  }
  return out.n > 0;
}

// One reference's polygon, ready to be cut along one axis into exact pieces (perform_spatial;
// the binning uses the cheaper estimate of sweep_axis). Each edge crossing a plane contributes
// its crossing point to the pieces on both sides, each vertex to its piece. Rounding is covered
// conservatively: boxes grow by a bound on the error of the crossing points (relative to the
// triangle's coordinates, so independent of the scene scale) and are then cut to the reference
// box and the slab, so they never leave the triangle's box. A box that came out empty
// (rounding, or no polygon) is the conservative reference box ∩ slab.
template <int A>
class Chopper {
 public:
  // poly may be null: then every piece is the conservative box.
  Chopper(const Poly* poly, const VBox& ref, V4 err)
      : ref_(ref), err_(err), exact_(poly != nullptr) {
    constexpr int axis = A;
    if (!poly) return;
    n_ = poly->n;
    for (int i = 0; i < n_; ++i) vs_[i] = v4(poly->v[i]), vd_[i] = poly->v[i][axis];
    if (n_ == 3) {
      // A triangle (the common case): vertices sorted along the axis (by selects, as the order
      // is unpredictable); a plane strictly between the first and last cuts the long edge
      // s0–s2 and one of the short edges.
      V4 s0 = vs_[0], s1 = vs_[1], s2 = vs_[2];
      sort2(s0, s1), sort2(s1, s2), sort2(s0, s1);
      t0_ = s0, t1_ = s1, ta_[0] = s0[axis], ta_[1] = s1[axis], ta_[2] = s2[axis];
      d02_ = slope(s0, s2), d01_ = slope(s0, s1), d12_ = slope(s1, s2);
      return;
    }
    // Edges that are not parallel to the planes: origin, slope per unit along the axis.
    for (int i = 0; i < n_; ++i) {
      const Vec3f a = poly->v[i], b = poly->v[i + 1 == n_ ? 0 : i + 1];
      const float da = a[axis], db = b[axis];
      if (da == db) continue;
      org_[ne_] = v4(a);
      oa_[ne_] = da;
      slope_[ne_] = (v4(b) - v4(a)) * splat(1.f / (db - da));
      elo_[ne_] = std::min(da, db);
      ehi_[ne_] = std::max(da, db);
      ++ne_;
    }
  }
  // Box of the polygon's crossing points with the plane x[axis] = pos (lane axis = pos).
  // Branch-free (masks): which edges cross a plane is unpredictable.
  VBox crossings(float pos) const {
    VBox x;
    const V4 p = splat(pos);
    if (n_ == 3) {
      const V4 t = splat(pos - ta_[0]);
      V4 q1 = t0_ + d02_ * t;
      V4 q2 = pos < ta_[1] ? t0_ + d01_ * t : t1_ + d12_ * splat(pos - ta_[1]);
      q1 = amask_ ? p : q1, q2 = amask_ ? p : q2;  // exactly on the plane
      if (!(pos > ta_[0] && pos < ta_[2])) return x;
      return {vmin(q1, q2), vmax(q1, q2)};
    }
    for (int i = 0; i < ne_; ++i) {
      const I4 in = (splat(elo_[i]) < p) & (p < splat(ehi_[i]));
      V4 q = org_[i] + slope_[i] * splat(pos - oa_[i]);
      q = amask_ ? p : q;  // exactly on the plane
      x.lo = in ? vmin(x.lo, q) : x.lo;
      x.hi = in ? vmax(x.hi, q) : x.hi;
    }
    return x;
  }
  // The piece in [lo, hi] on axis, given the crossing boxes at lo and hi (empty where lo / hi
  // is the reference box's own bound): those points and the vertices in [lo, hi].
  VBox piece(float lo, float hi, const VBox& x_lo, const VBox& x_hi) const {
    // (Lanes are selected by mask: writing one lane of a vector in memory stalls the next load.)
    const V4 l = splat(lo), h = splat(hi);
    const VBox slab = {amask_ ? vmax(ref_.lo, l) : ref_.lo, amask_ ? vmin(ref_.hi, h) : ref_.hi};
    if (!exact_) return slab;
    VBox b = x_lo;
    b.extend(x_hi);
    for (int i = 0; i < n_; ++i) {
      const V4 d = splat(vd_[i]);
      const I4 in = (d >= l) & (d <= h);
      b.lo = in ? vmin(b.lo, vs_[i]) : b.lo;
      b.hi = in ? vmax(b.hi, vs_[i]) : b.hi;
    }
    if (b.is_empty()) return slab;
    b.lo = vmax(b.lo - err_, slab.lo);
    b.hi = vmin(b.hi + err_, slab.hi);
    return b.is_empty() ? slab : b;
  }

 private:
  VBox ref_;
  V4 err_;
  // -1 in lane A, else 0. (The axis is a template argument: a lane picked at run time is read
  // through memory, which stalled the binning loop.)
  static constexpr I4 amask_ = {A == 0 ? -1 : 0, A == 1 ? -1 : 0, A == 2 ? -1 : 0, 0};
  bool exact_;
  int n_ = 0, ne_ = 0;
  V4 vs_[Poly::kCap];  // vertices and their coordinate on the axis
  float vd_[Poly::kCap];
  V4 org_[Poly::kCap], slope_[Poly::kCap];  // edges: origin, slope per unit along the axis,
  float oa_[Poly::kCap], elo_[Poly::kCap], ehi_[Poly::kCap];  // origin and range on the axis
  V4 t0_, t1_, d02_, d01_, d12_;  // triangle: lowest two sorted vertices, edge slopes
  float ta_[3];                   // triangle: sorted coordinates on the axis

  static void sort2(V4& a, V4& b) {
    const bool sw = b[A] < a[A];
    const V4 lo = sw ? b : a, hi = sw ? a : b;
    a = lo, b = hi;
  }
  // Change per unit along the axis from a to b (0 when the edge is parallel to the planes).
  static V4 slope(V4 a, V4 b) {
    const float d = b[A] - a[A];
    return d > 0.f ? (b - a) * splat(1.f / d) : V4{};
  }
};

// Bound on the rounding error of crossing points of triangle box tb (relative: scale-free).
inline V4 crossing_error(const Box3f& tb) {
  const Vec3f m = max(abs(tb.lo), abs(tb.hi));
  return v4(m) * splat(32.f * std::numeric_limits<float>::epsilon());
}

// ---- memory accounting ---------------------------------------------------------------------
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

// ---- spatial bins --------------------------------------------------------------------------
// Per axis and slab: the union of the chopped pieces in it, and how many references start
// (enter) and end (exit) in it. Left uninitialised but for the k slabs in use (clear()).
struct SpatialBins {
  uint32_t k = 0;
  V4 lo[3][kMaxBins], hi[3][kMaxBins];
  uint32_t enter[3][kMaxBins], exit[3][kMaxBins];
  void clear(uint32_t bins) {
    k = bins;
    for (int a = 0; a < 3; ++a)
      for (uint32_t i = 0; i < k; ++i)
        lo[a][i] = splat(INFINITY), hi[a][i] = splat(-INFINITY), enter[a][i] = exit[a][i] = 0;
  }
  void add(int a, uint32_t i, const VBox& b) {
    lo[a][i] = vmin(lo[a][i], b.lo);
    hi[a][i] = vmax(hi[a][i], b.hi);
  }
  void merge(const SpatialBins& o) {
    for (int a = 0; a < 3; ++a)
      for (uint32_t i = 0; i < k; ++i) {
        lo[a][i] = vmin(lo[a][i], o.lo[a][i]);
        hi[a][i] = vmax(hi[a][i], o.hi[a][i]);
        enter[a][i] += o.enter[a][i];
        exit[a][i] += o.exit[a][i];
      }
  }
};

// Maps a coordinate to one of k slabs over [lo, lo + extent) per axis (scale 0 on a flat axis).
struct SlabMap {
  V4 lo, scale;
  uint32_t k = 0;
  SlabMap(const Box3f& b, uint32_t bins) : lo(v4(b.lo)), scale(splat(0.f)), k(bins) {
    const Vec3f e = b.extent();
    for (int a = 0; a < 3; ++a) scale[a] = e[a] > 0.f ? float(bins) / e[a] : 0.f;
  }
  // Slabs of the three coordinates of p: clamp(trunc((p − lo)·scale), 0, k − 1).
  I4 slabs(V4 p) const {
    const V4 f = (p - lo) * scale;
    I4 b = __builtin_convertvector(f, I4);
    const I4 top = I4{int(k) - 1, int(k) - 1, int(k) - 1, int(k) - 1};
    b = b > top ? top : b;
    return b < I4{} ? I4{} : b;
  }
};

struct Range {
  uint32_t begin = 0, end = 0, cap = 0, depth = 1;
  Box3f box, cbox;  // bounds of the reference boxes and of their centroids
  uint32_t size() const { return end - begin; }
};

struct Split {
  float cost = std::numeric_limits<float>::infinity();  // C_trav·A + C_int·(A_L·N_L + A_R·N_R)
  int axis = -1;
  bool spatial = false;
  uint32_t bin = 0;  // object: first bin of the upper side; spatial: index of the plane
  float pos = 0.f;   // spatial: plane position
  uint32_t nl = 0, nr = 0;
  Box3f bl, br;
  bool valid() const { return axis >= 0; }
};

uint32_t ceil_log2(uint64_t x) {
  uint32_t r = 0;
  while ((uint64_t(1) << r) < x) ++r;
  return r;
}

class SbvhBuilder {
 public:
  SbvhBuilder(std::span<const Triangle> tris, const SbvhConfig& c) : tris_(tris), cfg_(c) {
    if (!(c.ref_budget >= 1.f) || !std::isfinite(c.ref_budget))
      throw Error(
          fmt::format("sbvh: ref_budget must be a finite number >= 1 (got {})", c.ref_budget));
    if (!(c.alpha >= 0.f)) throw Error(fmt::format("sbvh: alpha must be >= 0 (got {})", c.alpha));
    if (c.sah.bins < 2 || c.sah.bins > kMaxBins || c.spatial_bins < 2 || c.spatial_bins > kMaxBins)
      throw Error(fmt::format("sbvh: bins must lie in [2, {}] (got {} object, {} spatial)",
                              kMaxBins, c.sah.bins, c.spatial_bins));
    if (!(c.sah.costs.traversal >= 0.f) || !(c.sah.costs.intersection > 0.f))
      throw Error("sbvh: SAH costs must be C_trav >= 0 and C_int > 0");
    max_leaf_ = std::clamp<uint32_t>(c.sah.max_leaf_refs, 1, kMaxLeafRefs);
    min_leaf_ = std::min(c.sah.min_leaf_refs, max_leaf_);
    ct_ = c.sah.costs.traversal;
    ci_ = c.sah.costs.intersection;
  }

  BinaryTree run() {
    BinaryTree tree;
    const uint64_t n = tris_.size();
    if (n == 0) return tree;
    const uint64_t cap = std::max<uint64_t>(n, uint64_t(double(cfg_.ref_budget) * double(n)));
    if (cap > std::numeric_limits<uint32_t>::max() - 1)
      throw Error(fmt::format("sbvh: {} references exceed the 32-bit limit", cap));
    // Not value-initialised (PrimRef is trivial): the pages of room no split uses are never
    // touched, and the rest are first touched by the (parallel) tasks that fill them.
    refs_.reset(new Ref[cap]);
    mem_.add(int64_t(cap * sizeof(Ref)));
    Range root;
    root.end = uint32_t(n);
    root.cap = uint32_t(cap);
    for (uint32_t i = 0; i < n; ++i)
      if (!tris_[i].is_finite())
        throw Error(fmt::format("sbvh: triangle {} has a non-finite vertex", i));
    // The initial references and root bounds in fixed chunks (parallel: serial work at the
    // root limits the speed-up on two threads); min / max merge exactly in any order.
    const uint32_t chunks = uint32_t((n + kChunk - 1) / kChunk);
    std::vector<VBox> part_box(chunks), part_c(chunks);
    tbb::parallel_for(uint32_t(0), chunks, [&](uint32_t c) {
      const uint32_t e = uint32_t(std::min<uint64_t>(n, uint64_t(c + 1) * kChunk));
      for (uint32_t i = c * kChunk; i < e; ++i) {
        refs_[i] = PrimRef::make(tris_[i].bounds(), i);
        part_box[c].extend(VBox::of(refs_[i]));
        part_c[c].extend(center(refs_[i]));
      }
    });
    VBox rb, rc;
    for (uint32_t c = 0; c < chunks; ++c) rb.extend(part_box[c]), rc.extend(part_c[c]);
    root.box = rb.box();
    root.cbox = rc.box();
    alpha_area_ = cfg_.alpha * root.box.area();

    std::vector<BinaryNode> nodes;
    reserve_nodes(nodes, root.size());
    build(root, nodes);

    // Compact the references in node order (the working array has gaps of unused room).
    // Offsets first (serial, cheap), then the copies in parallel.
    std::vector<uint32_t> src(nodes.size());
    uint64_t used = 0;
    for (size_t k = 0; k < nodes.size(); ++k) {
      BinaryNode& nd = nodes[k];
      if (!nd.is_leaf()) continue;
      src[k] = nd.first_ref;
      nd.first_ref = uint32_t(used);
      used += nd.ref_count;
    }
    tree.refs.resize(used);
    tree.ref_boxes.resize(used);
    mem_.add(int64_t(used * (sizeof(uint32_t) + sizeof(Box3f))));
    tbb::parallel_for(tbb::blocked_range<size_t>(0, nodes.size(), 4096), [&](const auto& br) {
      for (size_t k = br.begin(); k < br.end(); ++k) {
        const BinaryNode& nd = nodes[k];
        for (uint32_t i = 0; i < nd.ref_count; ++i) {
          tree.refs[nd.first_ref + i] = refs_[src[k] + i].id;
          tree.ref_boxes[nd.first_ref + i] = refs_[src[k] + i].box();
        }
      }
    });
    tree.nodes = std::move(nodes);
    tree.peak_bytes = uint64_t(mem_.peak.load());
    return tree;
  }

 private:
  // Builds the subtree of r into out (preorder: node, lower subtree, upper subtree).
  void build(const Range& r, std::vector<BinaryNode>& out) {
    const uint32_t k = uint32_t(out.size());
    if (out.size() == out.capacity()) {
      const size_t old = out.capacity(), grow = std::max<size_t>(16, old);
      out.reserve(old + grow);
      mem_.add(int64_t(grow * sizeof(BinaryNode)));
    }
    out.emplace_back();
    out[k].box = r.box;
    Range lo, hi;
    int axis = -1;
    if (!split(r, lo, hi, axis)) {
      if (r.size() > kMaxLeafRefs) throw Error("sbvh: leaf limit exceeded at the maximum depth");
      out[k].first_ref = r.begin;
      out[k].ref_count = r.size();
      return;
    }
    out[k].split_axis = axis;
    if (r.size() >= kParallelSubtree) {
      // The lower subtree goes straight into out (it follows this node in preorder); only the
      // upper one is built aside and copied after it, so each join copies half the nodes.
      std::vector<BinaryNode> b;
      reserve_nodes(b, hi.size());
      tbb::parallel_invoke([&] { build(lo, out); }, [&] { build(hi, b); });
      out[k].child[0] = k + 1;
      out[k].child[1] = uint32_t(out.size());
      append(out, b);
      mem_.sub(int64_t(b.capacity() * sizeof(BinaryNode)));
    } else {
      out[k].child[0] = uint32_t(out.size());
      build(lo, out);
      out[k].child[1] = uint32_t(out.size());
      build(hi, out);
    }
  }

  // Room for the nodes of a subtree of n references: about 1.25 n on Sponza and Conference
  // (growing by doubling from empty cost reallocations, copies and page faults).
  void reserve_nodes(std::vector<BinaryNode>& v, uint32_t n) {
    v.reserve(size_t(n) + n / 4 + 16);
    mem_.add(int64_t(v.capacity() * sizeof(BinaryNode)));
  }

  void append(std::vector<BinaryNode>& out, const std::vector<BinaryNode>& sub) {
    const uint32_t offset = uint32_t(out.size());
    const size_t old = out.capacity();
    out.reserve(out.size() + sub.size());
    mem_.add(int64_t((out.capacity() - old) * sizeof(BinaryNode)));
    out.insert(out.end(), sub.begin(), sub.end());  // a plain copy (trivially copyable)
    for (BinaryNode *d = out.data() + offset, *e = out.data() + out.size(); d != e; ++d)
      if (!d->is_leaf()) d->child[0] += offset, d->child[1] += offset;
  }

  // Decides r's split and performs it; false makes r a leaf.
  bool split(const Range& r, Range& lo, Range& hi, int& axis) {
    const uint32_t n = r.size();
    if (n <= min_leaf_) return false;
    // Depth guard: a balanced split needs `need` more levels to get leaves of kMaxLeafRefs;
    // with two levels to spare switch to median splits (no duplicates), so depth stays <= 64.
    const uint32_t levels_left = kMaxDepth - r.depth;
    const uint32_t need = ceil_log2((uint64_t(n) + kMaxLeafRefs - 1) / kMaxLeafRefs);
    if (need + 2 >= levels_left) {
      if (need == 0) return false;
      median_split(r, lo, hi, axis);
      return true;
    }
    const float area = r.box.area();
    const Split obj = object_split(r);
    Split best = obj;
    // Not in nodes of two references: there the object split already gives one reference per
    // child, and a spatial split can only add references (on Sponza 13.5k such tries, 40 % of
    // all, changed the SAH cost by nothing when skipped).
    if (r.cap > r.end && n > 2) {
      // Spatial splits only where the object split's children overlap noticeably (paper §4.3).
      const float overlap = best.valid() ? intersection(best.bl, best.br).area() : INFINITY;
      if (overlap > alpha_area_) {
        const Split s = spatial_split(r);
        if (s.valid() && s.cost < best.cost && uint64_t(s.nl) + s.nr <= uint64_t(r.cap) - r.begin) {
          best = s;
        }
      }
    }
    const float leaf_cost = ci_ * float(n) * area;
    if (n <= max_leaf_ && (!best.valid() || leaf_cost <= best.cost)) return false;
    if (!best.valid()) {
      median_split(r, lo, hi, axis);
      return true;
    }
    axis = best.axis;
    if (best.spatial && perform_spatial(r, best, lo, hi)) return true;
    if (best.spatial) {
      best = obj;  // the spatial split degenerated; the references are whole again
      if (!best.valid()) {
        median_split(r, lo, hi, axis);
        return true;
      }
      axis = best.axis;
    }
    perform_object(r, best, lo, hi);
    return true;
  }

  // ---- object split ------------------------------------------------------------------------
  // Fewer bins in small nodes (as Embree does and build_sah, there 4 + n/20): the fixed cost of
  // clearing and sweeping 3 × 32 bins dominated the nodes of a few dozen references, which are
  // most nodes. Object bins 4 + n/8, spatial bins 4 + n/16 (both capped by the configuration):
  // measured SAH Sponza 55.82 → 56.00, Conference 33.25 → 33.24, build time about −40 %.
  uint32_t object_bins(uint32_t n) const { return std::min(cfg_.sah.bins, 4 + n / 8); }
  uint32_t spatial_bins(uint32_t n) const { return std::min(cfg_.spatial_bins, 4 + n / 16); }

  // Centroid binning and sweep of build/sah_binning.hpp (shared with build_sah). The sweep's
  // cost lacks the C_trav·A(node) term, added here so object and spatial costs compare.
  [[gnu::noinline]] Split object_split(const Range& r) {
    Split best;
    const CentroidMap map(r.cbox, object_bins(r.size()));
    if (!map.any_usable()) return best;
    ObjectBins bins;
    binned(
        r,
        [&](uint32_t b, uint32_t e, ObjectBins& out) {
          out.reset(map.bins);
          out.add_range(refs_.get() + b, e - b, map);
        },
        bins);
    const ObjectSplit s = sweep_object_bins(bins, map, cfg_.sah.costs);
    if (!s.valid()) return best;
    best.cost = ct_ * r.box.area() + s.cost;
    best.axis = s.axis;
    best.bin = s.pos;
    best.nl = s.left_count;
    best.nr = r.size() - s.left_count;
    VBox bl, br;
    for (uint32_t i = 0; i < map.bins; ++i) {
      const CountedBox c = bins.bin_box(s.axis, i);
      if (c.count == 0) continue;
      (i < s.pos ? bl : br).extend(VBox::of(c.box()));
    }
    best.bl = bl.box();
    best.br = br.box();
    return best;
  }

  // Bins [r.begin, r.end) through f(b, e, bins): in fixed chunks as tasks for large nodes. Box
  // unions (min/max) and counts are exact in any order, so the result does not depend on it.
  template <class Bins, class F>
  void binned(const Range& r, F f, Bins& bins) {
    const uint32_t n = r.size();
    if (n < kParallelBinning) {
      f(r.begin, r.end, bins);
      return;
    }
    const uint32_t chunks = (n + kChunk - 1) / kChunk;
    // Default-initialised (each chunk clears the bins it uses): a vector would zero ~30 KB of
    // bins per chunk, megabytes per node at the root.
    const std::unique_ptr<Bins[]> part(new Bins[chunks]);
    tbb::parallel_for(uint32_t(0), chunks, [&](uint32_t c) {
      f(r.begin + c * kChunk, std::min(r.end, r.begin + (c + 1) * kChunk), part[c]);
    });
    bins = part[0];
    for (uint32_t c = 1; c < chunks; ++c) bins.merge(part[c]);
  }

  // Partition by the same bin function the binning used (CentroidMap::bins3), so the counts and
  // boxes of the sweep are exactly those of the children.
  void perform_object(const Range& r, const Split& s, Range& lo, Range& hi) {
    const CentroidMap map(r.cbox, object_bins(r.size()));
    const int a = s.axis;
    // Hoare partition that also gathers both sides' centroid bounds (one pass, not three).
    Ref* p = refs_.get();
    uint32_t l = r.begin, h = r.end;
    VBox cl, ch;
    auto lower = [&](const Ref& x) { return map.bin(x, a) < s.bin; };
    for (;;) {
      while (l < h && lower(p[l])) cl.extend(center(p[l++]));
      while (l < h && !lower(p[h - 1])) ch.extend(center(p[--h]));
      if (l >= h) break;
      std::swap(p[l], p[h - 1]);
      cl.extend(center(p[l++]));
      ch.extend(center(p[--h]));
    }
    const uint32_t nl = l - r.begin;
    finish(r, nl, r.size() - nl, lo, hi, s.bl, s.br, &cl, &ch);
  }

  // Box centre like PrimRef::center (lo/2 + hi/2: no overflow).
  static V4 center(const Ref& x) { return load_lo(x) * splat(0.5f) + load_hi(x) * splat(0.5f); }

  // Object median on the largest centroid extent (index median when all centroids coincide):
  // always halves the count, which the depth guard relies on.
  void median_split(const Range& r, Range& lo, Range& hi, int& axis) {
    axis = r.cbox.largest_axis();
    const uint32_t nl = r.size() / 2;
    const int a = axis;
    std::nth_element(refs_.get() + r.begin, refs_.get() + r.begin + nl, refs_.get() + r.end,
                     [&](const Ref& x, const Ref& y) {
                       const float cx = x.center(a), cy = y.center(a);
                       return cx < cy || (cx == cy && x.id < y.id);
                     });
    VBox bl, br;
    for (uint32_t i = r.begin; i < r.begin + nl; ++i) bl.extend(VBox::of(refs_[i]));
    for (uint32_t i = r.begin + nl; i < r.end; ++i) br.extend(VBox::of(refs_[i]));
    finish(r, nl, r.size() - nl, lo, hi, bl.box(), br.box());
  }

  // The lower side is at refs[r.begin, +nl), the upper at refs[r.begin + nl, +nr): hand out the
  // free room in proportion to the counts and move the upper side to the start of its share.
  // cl / ch: the sides' centroid bounds when the caller has them.
  void finish(const Range& r, uint32_t nl, uint32_t nr, Range& lo, Range& hi, const Box3f& bl,
              const Box3f& br, const VBox* cl = nullptr, const VBox* ch = nullptr) {
    const uint64_t room = uint64_t(r.cap) - r.begin - nl - nr;
    const uint32_t room_l = uint32_t(room * nl / (uint64_t(nl) + nr));
    lo.begin = r.begin;
    lo.end = lo.cap = r.begin + nl;
    lo.cap += room_l;
    hi.begin = lo.cap;
    hi.end = hi.begin + nr;
    hi.cap = r.cap;
    if (hi.begin != r.begin + nl)
      std::copy_backward(refs_.get() + r.begin + nl, refs_.get() + r.begin + nl + nr,
                         refs_.get() + hi.end);
    lo.depth = hi.depth = r.depth + 1;
    lo.box = bl;
    hi.box = br;
    lo.cbox = cl ? cl->box() : centroid_bounds(lo);
    hi.cbox = ch ? ch->box() : centroid_bounds(hi);
  }

  // Bounds of the box centres, computed like PrimRef::center (lo/2 + hi/2).
  Box3f centroid_bounds(const Range& r) const {
    VBox c;
    for (uint32_t i = r.begin; i < r.end; ++i) c.extend(center(refs_[i]));
    return c.box();
  }

  // ---- spatial split -----------------------------------------------------------------------
  // Plane j (0 <= j <= k) of the spatial bins of box along axis a.
  static float plane(const Box3f& box, int a, uint32_t j, uint32_t k) {
    return box.lo[a] + box.extent()[a] * (float(j) / float(k));
  }

  using Planes = float[3][kMaxBins + 1];

  // Bins the references [b, e) on all three axes in one pass. Per axis, a reference inside one
  // slab adds its box to that slab; one that straddles planes is swept along the axis by
  // sweep_axis. The bins are only the cost estimate: the split itself is performed exactly
  // (perform_spatial), so the estimate may be conservative.
  void bin_spatial(const Planes& planes, const SlabMap& m, uint32_t b, uint32_t e,
                   SpatialBins& bins) const {
    bins.clear(m.k);
    const bool usable[3] = {m.scale[0] != 0.f, m.scale[1] != 0.f, m.scale[2] != 0.f};
    for (uint32_t i = b; i < e; ++i) {
      const Ref& ref = refs_[i];
      if (i + 8 < e) __builtin_prefetch(&tris_[refs_[i + 8].id]);  // triangles are random access
      const VBox rb = VBox::of(ref);
      const I4 s0 = m.slabs(rb.lo), s1 = m.slabs(rb.hi);
      V4 v[3];
      bool loaded = false;
      // One axis; unrolled by the template argument (constant lanes of s0 / s1).
      auto axis = [&]<int a>() {
        if (!usable[a]) return;
        const uint32_t b0 = uint32_t(s0[a]), b1 = uint32_t(s1[a]);
        if (b0 == b1) {
          bins.add(a, b0, rb);
          ++bins.enter[a][b0];
          ++bins.exit[a][b0];
          return;
        }
        if (!loaded) {
          const Triangle& tri = tris_[ref.id];
          v[0] = v4(tri.v0), v[1] = v4(tri.v1), v[2] = v4(tri.v2);
          loaded = true;
        }
        sweep_axis<a>(planes, v, ref, rb, b0, b1, bins);
      };
      axis.template operator()<0>();
      axis.template operator()<1>();
      axis.template operator()<2>();
    }
  }

  // Sweeps the planes b0 + 1 .. b1 that a reference crosses on axis a and adds a piece per slab:
  // the box of the whole triangle ∩ slab (its two crossing points with each bounding plane and
  // the middle vertex where it lies in the slab), cut to the reference box. For a chopped
  // reference this is a superset of the exact piece (triangle ∩ reference box ∩ slab) that
  // needs no polygon clipping (the triangle is clipped only against the planes of axis a, then
  // cut by the box). Cost per plane: three multiply-adds, a select and the box updates, no branch
  // on the geometry. Enter is counted in the first slab the reference really reaches and exit
  // in the last (the bin indices of its bounds may be off by one by rounding; the planes
  // decide), as perform_spatial will see it.
  template <int a>
  static void sweep_axis(const Planes& planes, const V4 (&v)[3], const Ref& ref, const VBox& rb,
                         uint32_t b0, uint32_t b1, SpatialBins& bins) {
    // Vertices sorted along the axis (by selects: the order is unpredictable).
    V4 s0 = v[0], s1 = v[1], s2 = v[2];
    auto sort2 = [](V4& x, V4& y) {
      const bool sw = y[a] < x[a];
      const V4 lo = sw ? y : x, hi = sw ? x : y;
      x = lo, y = hi;
    };
    sort2(s0, s1), sort2(s1, s2), sort2(s0, s1);
    const float a0 = s0[a], a1 = s1[a], a2 = s2[a];
    auto slope = [](V4 x, V4 y) {
      const float d = y[a] - x[a];
      return d > 0.f ? (y - x) * splat(1.f / d) : V4{};
    };
    const V4 d02 = slope(s0, s2), d01 = slope(s0, s1), d12 = slope(s1, s2);
    // Box of the triangle's points on the plane x[a] = pos, pos in [a0, a2]: one on the long
    // edge s0–s2, one on the short edge that spans pos.
    auto cross = [&](float pos) {
      const V4 t = splat(pos - a0);
      const V4 q1 = s0 + d02 * t;
      const V4 q2 = pos < a1 ? s0 + d01 * t : s1 + d12 * splat(pos - a1);
      return VBox{vmin(q1, q2), vmax(q1, q2)};
    };
    // Adds the piece between the crossing boxes x_lo (at lo) and x_hi (at hi) to slab j.
    auto add = [&](uint32_t j, const VBox& x_lo, const VBox& x_hi, float lo, float hi) {
      VBox p = x_lo;
      p.extend(x_hi);
      if (lo <= a1 && a1 <= hi) p.extend(s1);
      // Cut to the reference box (clamping both bounds keeps lo <= hi).
      p.lo = vmin(vmax(p.lo, rb.lo), rb.hi);
      p.hi = vmax(vmin(p.hi, rb.hi), rb.lo);
      bins.add(a, j, p);
    };
    float lo = ref.lo[a];
    const float hi = ref.hi[a];
    VBox x_lo = a0 >= lo ? VBox{s0, s0} : cross(lo);
    uint32_t j = b0;
    int entry = -1;
    for (uint32_t bi = b0; bi < b1; ++bi) {
      const float pos = planes[a][bi + 1];
      if (pos <= lo) {  // rounding of the bin index: nothing below this plane
        j = bi + 1;
        continue;
      }
      if (pos >= hi) break;  // rounding: the rest lies in bin bi
      const VBox x = cross(pos);
      add(bi, x_lo, x, lo, pos);
      if (entry < 0) entry = int(bi);
      x_lo = x;
      lo = pos;
      j = bi + 1;
    }
    add(j, x_lo, a2 <= hi ? VBox{s2, s2} : cross(hi), lo, hi);
    ++bins.enter[a][entry < 0 ? j : uint32_t(entry)];
    ++bins.exit[a][j];
  }

  [[gnu::noinline]] Split spatial_split(const Range& r) {
    Split best;
    const uint32_t k = spatial_bins(r.size());
    const SlabMap m(r.box, k);
    Planes planes;
    for (int a = 0; a < 3; ++a)
      for (uint32_t j = 0; j <= k; ++j) planes[a][j] = plane(r.box, a, j, k);
    SpatialBins bins;
    binned(
        r, [&](uint32_t b, uint32_t e, SpatialBins& out) { bin_spatial(planes, m, b, e, out); },
        bins);
    const float area = r.box.area();
    const uint64_t room = uint64_t(r.cap) - r.begin;  // references the children may hold
    V4 rlo[kMaxBins], rhi[kMaxBins];  // suffix unions (uninitialised: only [1, k) is used)
    uint32_t rcount[kMaxBins];
    for (int a = 0; a < 3; ++a) {
      if (m.scale[a] == 0.f) continue;
      VBox acc;
      uint32_t cnt = 0;
      for (uint32_t i = k - 1; i > 0; --i) {
        acc.lo = vmin(acc.lo, bins.lo[a][i]);
        acc.hi = vmax(acc.hi, bins.hi[a][i]);
        rlo[i] = acc.lo, rhi[i] = acc.hi;
        rcount[i] = cnt += bins.exit[a][i];
      }
      VBox lbox;
      uint32_t nl = 0;
      for (uint32_t i = 0; i + 1 < k; ++i) {
        lbox.lo = vmin(lbox.lo, bins.lo[a][i]);
        lbox.hi = vmax(lbox.hi, bins.hi[a][i]);
        nl += bins.enter[a][i];
        const uint32_t nr = rcount[i + 1];
        if (nl == 0 || nr == 0) continue;
        // Only splits that fit the node's room compete: the best split that does not fit would
        // otherwise hide one that does (with a small budget no spatial split was ever made).
        if (uint64_t(nl) + nr > room) continue;
        const float pos = planes[a][i + 1];
        if (!(pos > r.box.lo[a] && pos < r.box.hi[a])) continue;
        const float cost = ct_ * area + ci_ * (area_of(lbox) * float(nl) +
                                               area_of({rlo[i + 1], rhi[i + 1]}) * float(nr));
        if (cost < best.cost) {
          best.cost = cost;
          best.axis = a;
          best.spatial = true;
          best.bin = i + 1;
          best.pos = pos;
          best.nl = nl;
          best.nr = nr;
          best.bl = lbox.box();
          best.br = VBox{rlo[i + 1], rhi[i + 1]}.box();
        }
      }
    }
    return best;
  }

  // Area of a bin union that holds references (never empty when its count is non-zero), 0 if
  // empty anyway (like Box3f::area).
  static float area_of(const VBox& b) { return b.is_empty() ? 0.f : area(b); }

  // The two pieces of a reference cut by the plane x[a] = pos.
  template <int a>
  static void cut(const Poly* poly, const VBox& rb, V4 err, float pos, VBox& pl, VBox& pu) {
    const Chopper<a> chop(poly, rb, err);
    const VBox x = chop.crossings(pos);
    pl = chop.piece(-INFINITY, pos, VBox{}, x);
    pu = chop.piece(pos, INFINITY, x, VBox{});
  }

  // Splits at s.pos with reference unsplitting (paper §4.4): a straddling reference goes whole
  // to one side when C_1 = A(B_1 ∪ B)·N_1 + A(B_2)·(N_2 − 1) or C_2 (mirrored) beats
  // C_split = A(B_1)·N_1 + A(B_2)·N_2, B_i / N_i the binned children. When the room is used up,
  // straddlers are unsplit to the cheaper side. False when one side came out empty (then every
  // reference is whole again, in refs[r.begin, r.end)).
  bool perform_spatial(const Range& r, const Split& s, Range& lo, Range& hi) {
    const int a = s.axis;
    const float pos = s.pos;
    // Three-way partition: [lower only | straddling | upper only].
    uint32_t ls = r.begin, i = r.begin, rs = r.end;
    while (i < rs) {
      const Ref& b = refs_[i];
      if (b.hi[a] <= pos)
        std::swap(refs_[i++], refs_[ls++]);
      else if (b.lo[a] >= pos)
        std::swap(refs_[i], refs_[--rs]);
      else
        ++i;
    }
    VBox bl, br;
    for (uint32_t j = r.begin; j < ls; ++j) bl.extend(VBox::of(refs_[j]));
    for (uint32_t j = rs; j < r.end; ++j) br.extend(VBox::of(refs_[j]));
    const float a1 = s.bl.area(), a2 = s.br.area();
    const float n1 = float(s.nl), n2 = float(s.nr);
    const float c_split = a1 * n1 + a2 * n2;
    uint64_t room = uint64_t(r.cap) - r.end;
    std::vector<Ref> upper;
    upper.reserve(rs - ls + r.end - rs);
    const int64_t tmp_bytes = int64_t(upper.capacity() * sizeof(Ref));
    mem_.add(tmp_bytes);
    uint32_t w = ls;
    Poly base;
    for (uint32_t j = ls; j < rs; ++j) {
      const Ref ref = refs_[j];
      const Box3f rb = ref.box();
      const float c1 = join(s.bl, rb).area() * n1 + a2 * (n2 - 1.f);
      const float c2 = a1 * (n1 - 1.f) + join(s.br, rb).area() * n2;
      int side;  // 0 lower, 1 upper, 2 both
      if (room > 0 && c_split <= c1 && c_split <= c2)
        side = 2;
      else
        side = c1 <= c2 ? 0 : 1;
      if (side == 2) {
        const Triangle& tri = tris_[ref.id];
        const Box3f tb = tri.bounds();
        const bool exact = clip_to_box(tri, tb, rb, base);
        VBox pl, pu;
        const Poly* poly = exact ? &base : nullptr;
        switch (a) {
          case 0:
            cut<0>(poly, VBox::of(ref), crossing_error(tb), pos, pl, pu);
            break;
          case 1:
            cut<1>(poly, VBox::of(ref), crossing_error(tb), pos, pl, pu);
            break;
          default:
            cut<2>(poly, VBox::of(ref), crossing_error(tb), pos, pl, pu);
        }
        Ref l = PrimRef::make(pl.box(), ref.id), u = PrimRef::make(pu.box(), ref.id);
        l.aux = u.aux = 1;
        bl.extend(pl);
        br.extend(pu);
        refs_[w++] = l;
        upper.push_back(u);
        --room;
      } else if (side == 0) {
        bl.extend(VBox::of(ref));
        refs_[w++] = ref;
      } else {
        br.extend(VBox::of(ref));
        upper.push_back(ref);
      }
    }
    upper.insert(upper.end(), refs_.get() + rs, refs_.get() + r.end);
    const uint32_t nl = w - r.begin, nr = uint32_t(upper.size());
    bool ok = nl > 0 && nr > 0;
    if (!ok && nr > 0) {  // all went up, all whole: put them back
      std::copy(upper.begin(), upper.end(), refs_.get() + r.begin);
    } else if (ok) {
      const uint64_t free = uint64_t(r.cap) - r.begin - nl - nr;
      const uint32_t room_l = uint32_t(free * nl / (uint64_t(nl) + nr));
      lo.begin = r.begin;
      lo.end = r.begin + nl;
      lo.cap = lo.end + room_l;
      hi.begin = lo.cap;
      hi.end = hi.begin + nr;
      hi.cap = r.cap;
      std::copy(upper.begin(), upper.end(), refs_.get() + hi.begin);
      lo.depth = hi.depth = r.depth + 1;
      lo.box = bl.box();
      hi.box = br.box();
      lo.cbox = centroid_bounds(lo);
      hi.cbox = centroid_bounds(hi);
    }
    upper = {};
    mem_.sub(tmp_bytes);
    return ok;
  }

  std::span<const Triangle> tris_;
  SbvhConfig cfg_;
  uint32_t min_leaf_ = 1, max_leaf_ = 8;
  float ct_ = 1.f, ci_ = 1.f, alpha_area_ = 0.f;
  std::unique_ptr<Ref[]> refs_;
  MemCounter mem_;
};

}  // namespace

BinaryTree build_sbvh(std::span<const Triangle> triangles, const SbvhConfig& config) {
  SbvhBuilder builder(triangles, config);
  if (config.sah.threads == 0) return builder.run();
  tbb::task_arena arena(int(config.sah.threads));
  return arena.execute([&] { return builder.run(); });
}

}  // namespace raycode
