// SBVH's spatial split; see build/sbvh/spatial_split.hpp.
#include "build/sbvh/spatial_split.hpp"

#include <vector>

#include "build/sbvh/chopper.hpp"
#include "build/sbvh/spatial_bins.hpp"

namespace raycode {
namespace {

// The two pieces of a reference cut by the plane x[a] = pos.
template <int a>
static void cut(const ClipPolygon<Vec3f>* poly, const VBox& rb, V4 err, float pos, VBox& pl, VBox& pu) {
  const Chopper<a> chop(poly, rb, err);
  const VBox x = chop.crossings(pos);
  pl = chop.piece(-INFINITY, pos, VBox{}, x);
  pu = chop.piece(pos, INFINITY, x, VBox{});
}

}  // namespace

SpatialSplit find_spatial_split(const BuildContext& ctx, const BuildNode& r, uint32_t k,
                                const SahCosts& costs) {
  SpatialSplit best;
  const float ct = costs.traversal, ci = costs.intersection;
  const SlabMap m(r.box, k);
  Planes planes;
  for (int a = 0; a < 3; ++a)
    for (uint32_t j = 0; j <= k; ++j) planes[a][j] = plane(r.box, a, j, k);
  SpatialBins bins;
  bin_in_chunks(
      r,
      [&](uint32_t b, uint32_t e, SpatialBins& out) {
        bin_spatial(ctx.triangles(), ctx.refs(), planes, m, b, e, out);
      },
      bins);
  const float area = r.box.area();
  const uint64_t room = uint64_t(r.cap) - r.begin;  // references the children may hold
  V4 rlo[kMaxSahBins], rhi[kMaxSahBins];  // suffix unions (uninitialised: only [1, k) is used)
  uint32_t rcount[kMaxSahBins];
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
      // Only splits that fit the node's room compete.
      if (uint64_t(nl) + nr > room) continue;
      const float pos = planes[a][i + 1];
      if (!(pos > r.box.lo[a] && pos < r.box.hi[a])) continue;
      const float cost = ct * area + ci * (lbox.area() * float(nl) +
                                             VBox{rlo[i + 1], rhi[i + 1]}.area() * float(nr));
      if (cost < best.cost) {
        best.cost = cost;
        best.axis = a;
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

bool perform_spatial_split(BuildContext& ctx, const BuildNode& r, const SpatialSplit& s,
                           BuildNode& lo, BuildNode& hi) {
  PrimRef* refs = ctx.refs();
  const int a = s.axis;
  const float pos = s.pos;
  // Three-way partition: [lower only | straddling | upper only].
  uint32_t ls = r.begin, i = r.begin, rs = r.end;
  while (i < rs) {
    const PrimRef& b = refs[i];
    if (b.hi[a] <= pos)
      std::swap(refs[i++], refs[ls++]);
    else if (b.lo[a] >= pos)
      std::swap(refs[i], refs[--rs]);
    else
      ++i;
  }
  VBox bl, br;
  for (uint32_t j = r.begin; j < ls; ++j) bl.extend(ref_box(refs[j]));
  for (uint32_t j = rs; j < r.end; ++j) br.extend(ref_box(refs[j]));
  const float a1 = s.bl.area(), a2 = s.br.area();
  const float n1 = float(s.nl), n2 = float(s.nr);
  const float c_split = a1 * n1 + a2 * n2;
  uint64_t room = uint64_t(r.cap) - r.end;
  std::vector<PrimRef> upper;
  upper.reserve(rs - ls + r.end - rs);
  const int64_t tmp_bytes = int64_t(upper.capacity() * sizeof(PrimRef));
  ctx.memory().add(tmp_bytes);
  uint32_t w = ls;
  ClipPolygon<Vec3f> base;
  for (uint32_t j = ls; j < rs; ++j) {
    const PrimRef ref = refs[j];
    const Box3f rb = ref.box();
    const float c1 = join(s.bl, rb).area() * n1 + a2 * (n2 - 1.f);
    const float c2 = a1 * (n1 - 1.f) + join(s.br, rb).area() * n2;
    int side;  // 0 lower, 1 upper, 2 both
    if (room > 0 && c_split <= c1 && c_split <= c2)
      side = 2;
    else
      side = c1 <= c2 ? 0 : 1;
    if (side == 2) {
      const Triangle& tri = ctx.triangles()[ref.id];
      const Box3f tb = tri.bounds();
      const bool exact = clip_triangle_to_box(tri, tb, rb, base);
      VBox pl, pu;
      const ClipPolygon<Vec3f>* poly = exact ? &base : nullptr;
      switch (a) {
        case 0:
          cut<0>(poly, ref_box(ref), crossing_error(tb), pos, pl, pu);
          break;
        case 1:
          cut<1>(poly, ref_box(ref), crossing_error(tb), pos, pl, pu);
          break;
        default:
          cut<2>(poly, ref_box(ref), crossing_error(tb), pos, pl, pu);
      }
      PrimRef l = PrimRef::make(pl.box(), ref.id), u = PrimRef::make(pu.box(), ref.id);
      l.aux = u.aux = 1;
      bl.extend(pl);
      br.extend(pu);
      refs[w++] = l;
      upper.push_back(u);
      --room;
    } else if (side == 0) {
      bl.extend(ref_box(ref));
      refs[w++] = ref;
    } else {
      br.extend(ref_box(ref));
      upper.push_back(ref);
    }
  }
  upper.insert(upper.end(), refs + rs, refs + r.end);
  const uint32_t nl = w - r.begin, nr = uint32_t(upper.size());
  bool ok = nl > 0 && nr > 0;
  if (!ok && nr > 0) {  // all went up, all whole: put them back
    std::copy(upper.begin(), upper.end(), refs + r.begin);
  } else if (ok) {
    BuildContext::share_room(r, nl, nr, lo, hi);
    std::copy(upper.begin(), upper.end(), refs + hi.begin);
    lo.box = bl.box();
    hi.box = br.box();
    lo.cbox = ctx.centroid_bounds(lo);
    hi.cbox = ctx.centroid_bounds(hi);
  }
  upper = {};
  ctx.memory().sub(tmp_bytes);
  return ok;
}


}  // namespace raycode
