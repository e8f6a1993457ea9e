// Spatial-split BVH builder (Stich, Friedrich, Dietrich, HPG 2009); see build/sbvh.hpp.
//
// Working memory: one reference array of floor(ref_budget × triangles) entries. A node owns
// refs[begin, end) and the free room refs[end, cap); a split hands each child its references
// and a share of the room proportional to its reference count. So the budget is respected by
// construction, memory is bounded up front, and no shared counter makes the tree depend on
// thread timing. Subtrees are built by oneTBB tasks into their own node vectors and joined in
// depth-first preorder, which numbers the nodes the same way a sequential build does.
#include "raycode/build/sbvh.hpp"

#include <fmt/format.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <vector>

#include "raycode/core/error.hpp"

namespace raycode {
namespace {

constexpr uint32_t kMaxBins = 256;
constexpr uint32_t kParallelSubtree = 2048;   // refs from which the children are built as tasks
constexpr uint32_t kParallelBinning = 16384;  // refs from which a node bins in chunks as tasks
constexpr uint32_t kChunk = 4096;             // chunk size of parallel binning (fixed: determinism)

struct Ref {
  Box3f box;     // the chopped box: bounds of triangle ∩ the half-spaces of its spatial splits
  uint32_t tri;  // triangle index
};

inline float centroid(const Box3f& b, int axis) {
  return (b.lo[axis] + b.hi[axis]) * 0.5f;
}

// Storage for up to N objects left uninitialised (Vec3f and Box3f are implicit-lifetime
// aggregates whose default member initialisers would otherwise zero every element): bins are
// cleared for the k in use only, since clearing kMaxBins at every node cost more than the
// binning itself, and a heap allocation per node nearly as much.
template <class T, size_t N>
struct Raw {
  alignas(T) unsigned char bytes[N * sizeof(T)];
  T* get() { return reinterpret_cast<T*>(bytes); }
  const T* get() const { return reinterpret_cast<const T*>(bytes); }
  T& operator[](size_t i) { return get()[i]; }
  const T& operator[](size_t i) const { return get()[i]; }
};

// ---- triangle clipping ---------------------------------------------------------------------
// A convex polygon: the triangle clipped by a box has at most 9 vertices. Rounding can, in
// principle, make a clipped polygon slightly non-convex; when a clip would overflow the capacity
// the caller falls back to the conservative box (reference box ∩ slab).
struct Poly {
  static constexpr int kCap = 16;
  Raw<Vec3f, kCap> v;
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
// rounding emptied it.
bool clip_to_box(const Triangle& t, const Box3f& box, Poly& out) {
  out.n = 3;
  out.v[0] = t.v0;
  out.v[1] = t.v1;
  out.v[2] = t.v2;
  const Box3f tb = t.bounds();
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

// Chops one reference's polygon along one axis into exact slab boxes. Each edge crossing a
// plane contributes its crossing point to the slabs on both sides, each vertex to its slab.
// Rounding is covered conservatively: boxes grow by a bound on the error of the crossing points
// (relative to the triangle's coordinates, so independent of the scene scale) and are then cut
// to the reference box and the slab, so they never leave the triangle's box. A box that came out
// empty (rounding, or no polygon) is the conservative reference box ∩ slab.
class Chopper {
 public:
  // poly may be null: then every piece is the conservative box.
  Chopper(const Poly* poly, const Box3f& ref, const Box3f& tri_box, int axis)
      : poly_(poly), ref_(ref), axis_(axis) {
    const Vec3f m = max(abs(tri_box.lo), abs(tri_box.hi));
    err_ = m * (32.f * std::numeric_limits<float>::epsilon());
    if (!poly) return;
    const int n = poly->n;
    if (n == 3) {
      // A whole triangle (the common case): vertices sorted along the axis; a plane strictly
      // between the first and last cuts the long edge s0–s2 and one of the short edges.
      Vec3f s0 = poly->v[0], s1 = poly->v[1], s2 = poly->v[2];
      if (s1[axis] < s0[axis]) std::swap(s0, s1);
      if (s2[axis] < s1[axis]) std::swap(s1, s2);
      if (s1[axis] < s0[axis]) std::swap(s0, s1);
      s_[0] = s0, s_[1] = s1, s_[2] = s2;
      auto slope = [&](Vec3f a, Vec3f b) {
        const float d = b[axis] - a[axis];
        return d > 0.f ? (b - a) * (1.f / d) : Vec3f{};
      };
      d02_ = slope(s0, s2), d01_ = slope(s0, s1), d12_ = slope(s1, s2);
      return;
    }
    for (int i = 0; i < n; ++i) {
      const Vec3f a = poly->v[i], b = poly->v[i + 1 == n ? 0 : i + 1];
      const float da = a[axis], db = b[axis];
      org_[i] = a;
      elo_[i] = std::min(da, db);
      ehi_[i] = std::max(da, db);
      slope_[i] = ehi_[i] > elo_[i] ? (b - a) * (1.f / (db - da)) : Vec3f{};
    }
  }
  // Box of the polygon's crossing points with the plane x[axis] = pos.
  Box3f crossings(float pos) const {
    Box3f x;
    if (!poly_) return x;
    const int a = axis_;
    if (poly_->n == 3) {
      if (!(pos > s_[0][a] && pos < s_[2][a])) return x;
      Vec3f q1 = s_[0] + d02_ * (pos - s_[0][a]);
      Vec3f q2 = pos < s_[1][a] ? s_[0] + d01_ * (pos - s_[0][a]) : s_[1] + d12_ * (pos - s_[1][a]);
      q1[a] = q2[a] = pos;
      x.extend(q1);
      x.extend(q2);
      return x;
    }
    for (int i = 0; i < poly_->n; ++i)
      if (elo_[i] < pos && pos < ehi_[i]) {
        Vec3f q = org_[i] + slope_[i] * (pos - org_[i][a]);
        q[a] = pos;
        x.extend(q);
      }
    return x;
  }
  // The piece in [lo, hi] on axis, given the crossing boxes at lo and hi (empty where lo / hi
  // is the reference box's own bound).
  Box3f piece(float lo, float hi, const Box3f& x_lo, const Box3f& x_hi) const {
    Box3f slab = ref_;
    slab.lo[axis_] = std::max(ref_.lo[axis_], lo);
    slab.hi[axis_] = std::min(ref_.hi[axis_], hi);
    if (!poly_) return slab;
    Box3f b = join(x_lo, x_hi);
    for (int i = 0; i < poly_->n; ++i) {
      const float d = poly_->v[i][axis_];
      if (d >= lo && d <= hi) b.extend(poly_->v[i]);
    }
    if (b.is_empty()) return slab;
    b.lo = b.lo - err_;
    b.hi = b.hi + err_;
    b = intersection(b, slab);
    return b.is_empty() ? slab : b;
  }

 private:
  const Poly* poly_;
  Box3f ref_;
  int axis_;
  Vec3f err_;
  Vec3f s_[3], d02_, d01_, d12_;        // triangle: sorted vertices, slopes per unit along the axis
  Raw<Vec3f, Poly::kCap> org_, slope_;  // polygon: per edge
  float elo_[Poly::kCap], ehi_[Poly::kCap];
};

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

// ---- binning -------------------------------------------------------------------------------
struct ObjBins {
  uint32_t k = 0;
  Raw<Box3f, 3 * kMaxBins> box;  // [axis * k + bin]
  Raw<uint32_t, 3 * kMaxBins> count;
  void clear(uint32_t bins) {
    k = bins;
    for (uint32_t i = 0; i < 3 * k; ++i) box[i] = Box3f{}, count[i] = 0;
  }
  void merge(const ObjBins& o) {
    for (uint32_t i = 0; i < 3 * k; ++i) box[i].extend(o.box[i]), count[i] += o.count[i];
  }
};

struct SpatialBins {
  uint32_t k = 0;
  Raw<Box3f, 3 * kMaxBins> box;
  Raw<uint32_t, 3 * kMaxBins> enter, exit;
  void clear(uint32_t bins) {
    k = bins;
    for (uint32_t i = 0; i < 3 * k; ++i) box[i] = Box3f{}, enter[i] = exit[i] = 0;
  }
  void merge(const SpatialBins& o) {
    for (uint32_t i = 0; i < 3 * k; ++i) {
      box[i].extend(o.box[i]);
      enter[i] += o.enter[i];
      exit[i] += o.exit[i];
    }
  }
};

// Maps a coordinate to one of k bins over [lo, lo + extent) per axis; the same function is used
// for binning and for partitioning, so an object split's estimate is exact.
struct BinMap {
  Vec3f lo, scale;
  uint32_t k = 0;
  BinMap(const Box3f& b, uint32_t bins) : lo(b.lo), k(bins) {
    const Vec3f e = b.extent();
    for (int a = 0; a < 3; ++a) scale[a] = e[a] > 0.f ? float(bins) / e[a] : 0.f;
  }
  uint32_t bin(float x, int a) const {
    const float f = (x - lo[a]) * scale[a];
    return f <= 0.f ? 0u : std::min(k - 1, static_cast<uint32_t>(f));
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
  uint32_t bin = 0;  // object: last bin of the lower side; spatial: index of the plane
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
    refs_.resize(cap);
    mem_.add(int64_t(cap * sizeof(Ref)));
    Range root;
    root.end = uint32_t(n);
    root.cap = uint32_t(cap);
    for (uint32_t i = 0; i < n; ++i) {
      if (!tris_[i].is_finite())
        throw Error(fmt::format("sbvh: triangle {} has a non-finite vertex", i));
      refs_[i] = {tris_[i].bounds(), i};
      root.box.extend(refs_[i].box);
      root.cbox.extend(refs_[i].box.center());
    }
    alpha_area_ = cfg_.alpha * root.box.area();

    std::vector<BinaryNode> nodes;
    build(root, nodes);

    // Compact the references in node order (the working array has gaps of unused room).
    uint64_t used = 0;
    for (const BinaryNode& nd : nodes) used += nd.ref_count;
    tree.refs.reserve(used);
    tree.ref_boxes.reserve(used);
    mem_.add(int64_t(used * (sizeof(uint32_t) + sizeof(Box3f))));
    for (BinaryNode& nd : nodes) {
      if (!nd.is_leaf()) continue;
      const uint32_t first = uint32_t(tree.refs.size());
      for (uint32_t i = nd.first_ref; i < nd.first_ref + nd.ref_count; ++i) {
        tree.refs.push_back(refs_[i].tri);
        tree.ref_boxes.push_back(refs_[i].box);
      }
      nd.first_ref = first;
    }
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
      std::vector<BinaryNode> a, b;
      tbb::parallel_invoke([&] { build(lo, a); }, [&] { build(hi, b); });
      out[k].child[0] = k + 1;
      out[k].child[1] = k + 1 + uint32_t(a.size());
      append(out, a);
      append(out, b);
      mem_.sub(int64_t((a.capacity() + b.capacity()) * sizeof(BinaryNode)));
    } else {
      out[k].child[0] = uint32_t(out.size());
      build(lo, out);
      out[k].child[1] = uint32_t(out.size());
      build(hi, out);
    }
  }

  void append(std::vector<BinaryNode>& out, const std::vector<BinaryNode>& sub) {
    const uint32_t offset = uint32_t(out.size());
    const size_t old = out.capacity();
    out.reserve(out.size() + sub.size());
    mem_.add(int64_t((out.capacity() - old) * sizeof(BinaryNode)));
    for (BinaryNode nd : sub) {
      if (!nd.is_leaf()) nd.child[0] += offset, nd.child[1] += offset;
      out.push_back(nd);
    }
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
    if (r.cap > r.end && n > 1) {
      // Spatial splits only where the object split's children overlap noticeably (paper §4.3).
      const float overlap = best.valid() ? intersection(best.bl, best.br).area() : INFINITY;
      if (overlap > alpha_area_) {
        const Split s = spatial_split(r);
        if (s.valid() && s.cost < best.cost && uint64_t(s.nl) + s.nr <= uint64_t(r.cap) - r.begin)
          best = s;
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
  void bin_objects(const BinMap& m, uint32_t b, uint32_t e, ObjBins& bins) const {
    const uint32_t k = m.k;
    bins.clear(k);
    for (uint32_t i = b; i < e; ++i) {
      const Box3f& box = refs_[i].box;
      for (int a = 0; a < 3; ++a) {
        const uint32_t j = a * k + m.bin(centroid(box, a), a);
        bins.box[j].extend(box);
        ++bins.count[j];
      }
    }
  }

  [[gnu::noinline]] Split object_split(const Range& r) {
    Split best;
    const uint32_t k = cfg_.sah.bins;
    const BinMap m(r.cbox, k);
    ObjBins bins;
    binned(
        r, [&](uint32_t b, uint32_t e, ObjBins& out) { bin_objects(m, b, e, out); }, k, bins);
    const float area = r.box.area();
    Raw<Box3f, kMaxBins> rbox;
    for (int a = 0; a < 3; ++a) {
      if (m.scale[a] == 0.f) continue;
      const Box3f* bb = bins.box.get() + a * k;
      const uint32_t* bc = bins.count.get() + a * k;
      Box3f acc;
      for (uint32_t i = k - 1; i > 0; --i) rbox[i] = acc = join(acc, bb[i]);
      Box3f lbox;
      uint32_t nl = 0;
      for (uint32_t i = 0; i + 1 < k; ++i) {
        lbox.extend(bb[i]);
        nl += bc[i];
        const uint32_t nr = r.size() - nl;
        if (nl == 0 || nr == 0) continue;
        const float cost =
            ct_ * area + ci_ * (lbox.area() * float(nl) + rbox[i + 1].area() * float(nr));
        if (cost < best.cost) {
          best.cost = cost;
          best.axis = a;
          best.bin = i;
          best.nl = nl;
          best.nr = nr;
          best.bl = lbox;
          best.br = rbox[i + 1];
        }
      }
    }
    return best;
  }

  // Bins [r.begin, r.end) through f(b, e, bins): in fixed chunks as tasks for large nodes. Box
  // unions (min/max) and counts are exact in any order, so the result does not depend on it.
  template <class Bins, class F>
  void binned(const Range& r, F f, uint32_t k, Bins& bins) {
    const uint32_t n = r.size();
    if (n < kParallelBinning) {
      f(r.begin, r.end, bins);
      return;
    }
    const uint32_t chunks = (n + kChunk - 1) / kChunk;
    std::vector<Bins> part(chunks);
    tbb::parallel_for(uint32_t(0), chunks, [&](uint32_t c) {
      f(r.begin + c * kChunk, std::min(r.end, r.begin + (c + 1) * kChunk), part[c]);
    });
    bins = part[0];
    for (uint32_t c = 1; c < chunks; ++c) bins.merge(part[c]);
  }

  void perform_object(const Range& r, const Split& s, Range& lo, Range& hi) {
    const BinMap m(r.cbox, cfg_.sah.bins);
    const int a = s.axis;
    auto* first = refs_.data() + r.begin;
    auto* mid = std::partition(first, refs_.data() + r.end,
                               [&](const Ref& x) { return m.bin(centroid(x.box, a), a) <= s.bin; });
    const uint32_t nl = uint32_t(mid - first);
    finish(r, nl, r.size() - nl, lo, hi, s.bl, s.br);
  }

  // Object median on the largest centroid extent (index median when all centroids coincide):
  // always halves the count, which the depth guard relies on.
  void median_split(const Range& r, Range& lo, Range& hi, int& axis) {
    axis = r.cbox.largest_axis();
    const uint32_t nl = r.size() / 2;
    const int a = axis;
    std::nth_element(refs_.begin() + r.begin, refs_.begin() + r.begin + nl, refs_.begin() + r.end,
                     [&](const Ref& x, const Ref& y) {
                       const float cx = centroid(x.box, a), cy = centroid(y.box, a);
                       return cx < cy || (cx == cy && x.tri < y.tri);
                     });
    Box3f bl, br;
    for (uint32_t i = r.begin; i < r.begin + nl; ++i) bl.extend(refs_[i].box);
    for (uint32_t i = r.begin + nl; i < r.end; ++i) br.extend(refs_[i].box);
    finish(r, nl, r.size() - nl, lo, hi, bl, br);
  }

  // The lower side is at refs[r.begin, +nl), the upper at refs[r.begin + nl, +nr): hand out the
  // free room in proportion to the counts and move the upper side to the start of its share.
  void finish(const Range& r, uint32_t nl, uint32_t nr, Range& lo, Range& hi, const Box3f& bl,
              const Box3f& br) {
    const uint64_t room = uint64_t(r.cap) - r.begin - nl - nr;
    const uint32_t room_l = uint32_t(room * nl / (uint64_t(nl) + nr));
    lo.begin = r.begin;
    lo.end = lo.cap = r.begin + nl;
    lo.cap += room_l;
    hi.begin = lo.cap;
    hi.end = hi.begin + nr;
    hi.cap = r.cap;
    if (hi.begin != r.begin + nl)
      std::copy_backward(refs_.begin() + r.begin + nl, refs_.begin() + r.begin + nl + nr,
                         refs_.begin() + hi.end);
    lo.depth = hi.depth = r.depth + 1;
    lo.box = bl;
    hi.box = br;
    lo.cbox = centroid_bounds(lo);
    hi.cbox = centroid_bounds(hi);
  }

  Box3f centroid_bounds(const Range& r) const {
    Box3f c;
    for (uint32_t i = r.begin; i < r.end; ++i) c.extend(refs_[i].box.center());
    return c;
  }

  // ---- spatial split -----------------------------------------------------------------------
  // Plane j (1 <= j < k) of the spatial bins of box along axis a.
  static float plane(const Box3f& box, int a, uint32_t j, uint32_t k) {
    return box.lo[a] + box.extent()[a] * (float(j) / float(k));
  }

  using Planes = float[3][kMaxBins + 1];

  void bin_spatial(const Planes& planes, const BinMap& m, uint32_t b, uint32_t e,
                   SpatialBins& bins) const {
    const uint32_t k = m.k;
    bins.clear(k);
    Poly base;
    for (uint32_t i = b; i < e; ++i) {
      const Ref& ref = refs_[i];
      const Triangle& tri = tris_[ref.tri];
      bool clipped = false, exact = true;
      for (int a = 0; a < 3; ++a) {
        if (m.scale[a] == 0.f) continue;
        Box3f* bb = bins.box.get() + a * k;
        const uint32_t b0 = m.bin(ref.box.lo[a], a), b1 = m.bin(ref.box.hi[a], a);
        if (b0 == b1) {
          bb[b0].extend(ref.box);
          ++bins.enter[a * k + b0];
          ++bins.exit[a * k + b0];
          continue;
        }
        // Chop the reference at each plane it crosses: exact boxes of triangle ∩ slab.
        if (!clipped) {
          exact = clip_to_box(tri, ref.box, base);
          clipped = true;
        }
        const Chopper chop(exact ? &base : nullptr, ref.box, tri.bounds(), a);
        float lo = ref.box.lo[a];
        const float hi = ref.box.hi[a];
        Box3f x_lo;
        uint32_t j = b0;
        int entry = -1;
        for (uint32_t bi = b0; bi < b1; ++bi) {
          const float pos = planes[a][bi + 1];
          if (pos <= lo) {  // rounding of the bin index: nothing below this plane
            j = bi + 1;
            continue;
          }
          if (pos >= hi) break;  // rounding: the rest lies in bin bi
          const Box3f x = chop.crossings(pos);
          bb[bi].extend(chop.piece(lo, pos, x_lo, x));
          if (entry < 0) entry = int(bi);
          x_lo = x;
          lo = pos;
          j = bi + 1;
        }
        bb[j].extend(chop.piece(lo, hi, x_lo, Box3f{}));
        ++bins.enter[a * k + (entry < 0 ? j : uint32_t(entry))];
        ++bins.exit[a * k + j];
      }
    }
  }

  [[gnu::noinline]] Split spatial_split(const Range& r) {
    Split best;
    const uint32_t k = cfg_.spatial_bins;
    const BinMap m(r.box, k);
    Planes planes;
    for (int a = 0; a < 3; ++a)
      for (uint32_t j = 0; j <= k; ++j) planes[a][j] = plane(r.box, a, j, k);
    SpatialBins bins;
    binned(
        r, [&](uint32_t b, uint32_t e, SpatialBins& out) { bin_spatial(planes, m, b, e, out); }, k,
        bins);
    const float area = r.box.area();
    Raw<Box3f, kMaxBins> rbox;
    Raw<uint32_t, kMaxBins> rcount;
    for (int a = 0; a < 3; ++a) {
      if (m.scale[a] == 0.f) continue;
      const Box3f* bb = bins.box.get() + a * k;
      Box3f acc;
      uint32_t cnt = 0;
      for (uint32_t i = k - 1; i > 0; --i) {
        rbox[i] = acc = join(acc, bb[i]);
        rcount[i] = cnt += bins.exit[a * k + i];
      }
      Box3f lbox;
      uint32_t nl = 0;
      for (uint32_t i = 0; i + 1 < k; ++i) {
        lbox.extend(bb[i]);
        nl += bins.enter[a * k + i];
        const uint32_t nr = rcount[i + 1];
        if (nl == 0 || nr == 0) continue;
        const float pos = planes[a][i + 1];
        if (!(pos > r.box.lo[a] && pos < r.box.hi[a])) continue;
        const float cost =
            ct_ * area + ci_ * (lbox.area() * float(nl) + rbox[i + 1].area() * float(nr));
        if (cost < best.cost) {
          best.cost = cost;
          best.axis = a;
          best.spatial = true;
          best.bin = i + 1;
          best.pos = pos;
          best.nl = nl;
          best.nr = nr;
          best.bl = lbox;
          best.br = rbox[i + 1];
        }
      }
    }
    return best;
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
      const Box3f& b = refs_[i].box;
      if (b.hi[a] <= pos)
        std::swap(refs_[i++], refs_[ls++]);
      else if (b.lo[a] >= pos)
        std::swap(refs_[i], refs_[--rs]);
      else
        ++i;
    }
    Box3f bl, br;
    for (uint32_t j = r.begin; j < ls; ++j) bl.extend(refs_[j].box);
    for (uint32_t j = rs; j < r.end; ++j) br.extend(refs_[j].box);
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
      const float c1 = join(s.bl, ref.box).area() * n1 + a2 * (n2 - 1.f);
      const float c2 = a1 * (n1 - 1.f) + join(s.br, ref.box).area() * n2;
      int side;  // 0 lower, 1 upper, 2 both
      if (room > 0 && c_split <= c1 && c_split <= c2)
        side = 2;
      else
        side = c1 <= c2 ? 0 : 1;
      if (side == 2) {
        const Triangle& tri = tris_[ref.tri];
        const bool exact = clip_to_box(tri, ref.box, base);
        const Chopper chop(exact ? &base : nullptr, ref.box, tri.bounds(), a);
        const Box3f x = chop.crossings(pos);
        Ref l{chop.piece(-INFINITY, pos, Box3f{}, x), ref.tri};
        Ref u{chop.piece(pos, INFINITY, x, Box3f{}), ref.tri};
        bl.extend(l.box);
        br.extend(u.box);
        refs_[w++] = l;
        upper.push_back(u);
        --room;
      } else if (side == 0) {
        bl.extend(ref.box);
        refs_[w++] = ref;
      } else {
        br.extend(ref.box);
        upper.push_back(ref);
      }
    }
    upper.insert(upper.end(), refs_.begin() + rs, refs_.begin() + r.end);
    const uint32_t nl = w - r.begin, nr = uint32_t(upper.size());
    bool ok = nl > 0 && nr > 0;
    if (!ok && nr > 0) {  // all went up, all whole: put them back
      std::copy(upper.begin(), upper.end(), refs_.begin() + r.begin);
    } else if (ok) {
      const uint64_t free = uint64_t(r.cap) - r.begin - nl - nr;
      const uint32_t room_l = uint32_t(free * nl / (uint64_t(nl) + nr));
      lo.begin = r.begin;
      lo.end = r.begin + nl;
      lo.cap = lo.end + room_l;
      hi.begin = lo.cap;
      hi.end = hi.begin + nr;
      hi.cap = r.cap;
      std::copy(upper.begin(), upper.end(), refs_.begin() + hi.begin);
      lo.depth = hi.depth = r.depth + 1;
      lo.box = bl;
      hi.box = br;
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
  std::vector<Ref> refs_;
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
