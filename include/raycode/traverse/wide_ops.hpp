#pragma once
// The per-ray SIMD operations the wide traversals (wide_stack.hpp, wide_raycode.hpp) and their
// leaf callback (wide_leaf.hpp) are written against, and their portable scalar form, which the
// CUDA kernels and the scalar CPU path use. The CPU tracer also has AVX2 and AVX-512 forms
// (src/trace/wide_simd.hpp), chosen at run time (trace.hpp, WideIsa); every form computes, lane
// by lane, exactly what the scalar one does, so all of them give the same hits and counters.
//
// A Boxes<N> type, made once per ray from its BoxRay:
//   uint32_t intersect_ordered(const WideNode<N>& n, float tmin, float tmax, float* tnear) const
//     slab-tests every child box of n against [tmin, tmax] with intersect_box's arithmetic
//     (geom/slab.hpp) and returns the children entered as bits by position in the ray's octant
//     order (bit p: the slot n.order_slot(code, p)); tnear[p] is that slot's entry distance.
//   uint32_t intersect(const WideNode<N>& n, float tmin, float tmax, float* tnear) const
//     the same by slot (bit s, tnear[s]).
// A Triangles type, made once per ray from its WatertightRay:
//   uint32_t cross(const WideTriangles4& b, float tmin, float tmax, WideCrossings& c) const
//     the used lanes of b whose cross_triangle (geom/watertight.hpp) crosses with t in
//     [tmin, tmax], bit by lane, and for each of those lanes c holds that crossing, bit for bit.
//     The leaf then tests each against the interval as it shrinks (hit_within), so that its hits
//     are exactly intersect_triangle's, lane by lane.
#include <cstdint>

#include "raycode/core/hd.hpp"
#include "raycode/geom/slab.hpp"
#include "raycode/geom/watertight.hpp"
#include "raycode/layout/wide_node.hpp"

namespace raycode {

// Row of WideNode::bounds holding the near (far) plane of each axis for a ray of octant code.
struct WidePlanes {
  uint32_t near_x, near_y, near_z, far_x, far_y, far_z;
};
RAYCODE_HD inline WidePlanes wide_planes(uint32_t code) {
  const uint32_t nx = 0 + (code & 1u), ny = 2 + ((code >> 1) & 1u), nz = 4 + ((code >> 2) & 1u);
  return {nx, ny, nz, nx ^ 1u, ny ^ 1u, nz ^ 1u};
}

template <uint32_t N>
struct ScalarWideBoxes {
  Vec3f org, inv_dir;
  uint32_t code;
  WidePlanes planes;

  RAYCODE_HD explicit ScalarWideBoxes(const BoxRay& r)
      : org(r.org), inv_dir(r.inv_dir), code(r.code), planes(wide_planes(r.code)) {}

  RAYCODE_HD uint32_t intersect(const WideNode<N>& n, float tmin, float tmax, float* tnear) const {
    uint32_t hits = 0;
    for (uint32_t s = 0; s < N; ++s) {
      const float tnx = (n.bounds[planes.near_x][s] - org.x) * inv_dir.x;
      const float tny = (n.bounds[planes.near_y][s] - org.y) * inv_dir.y;
      const float tnz = (n.bounds[planes.near_z][s] - org.z) * inv_dir.z;
      const float tfx = (n.bounds[planes.far_x][s] - org.x) * inv_dir.x;
      const float tfy = (n.bounds[planes.far_y][s] - org.y) * inv_dir.y;
      const float tfz = (n.bounds[planes.far_z][s] - org.z) * inv_dir.z;
      const float tn = max_f(max_f(max_f(tmin, tnx), tny), tnz);
      const float tf = min_f(min_f(min_f(tmax, tfx), tfy), tfz) * kSlabFarScale;
      tnear[s] = tn;
      hits |= (tn <= tf ? 1u : 0u) << s;
    }
    return hits;
  }

  RAYCODE_HD uint32_t intersect_ordered(const WideNode<N>& n, float tmin, float tmax,
                                        float* tnear) const {
    float by_slot[N];
    const uint32_t hits = intersect(n, tmin, tmax, by_slot);
    uint32_t out = 0;
    for (uint32_t p = 0; p < N; ++p) {
      const uint32_t s = n.order_slot(code, p);
      tnear[p] = by_slot[s];
      out |= ((hits >> s) & 1u) << p;
    }
    return out;
  }
};

// The crossings of a block's four lanes (Triangles::cross above), by lane.
struct WideCrossings {
  double t[4];
  float v[4], w[4], det[4];
  RAYCODE_HD TriangleCrossing lane(uint32_t l) const { return {t[l], v[l], w[l], det[l], true}; }
  RAYCODE_HD void set(uint32_t l, const TriangleCrossing& x) {
    t[l] = x.t;
    v[l] = x.v;
    w[l] = x.w;
    det[l] = x.det;
  }
};

// cross_triangle on one lane of b: its bit when it crosses within [tmin, tmax] (then c holds the
// crossing), else 0. The scalar form of Triangles::cross, and the SIMD forms' fallback.
RAYCODE_HD inline uint32_t cross_lane(const WideTriangles4& b, uint32_t lane, const WatertightRay& r,
                                      float tmin, float tmax, WideCrossings& c) {
  const TriangleCrossing x = cross_triangle(b.triangle(lane), r);
  if (!crosses_within(x, tmin, tmax)) return 0;
  c.set(lane, x);
  return 1u << lane;
}

struct ScalarWideTriangles {
  WatertightRay ray;
  RAYCODE_HD explicit ScalarWideTriangles(const WatertightRay& r) : ray(r) {}
  RAYCODE_HD uint32_t cross(const WideTriangles4& b, float tmin, float tmax,
                            WideCrossings& c) const {
    uint32_t lanes = 0;
    for (uint32_t lane = 0; lane < 4; ++lane)
      if (b.prim[lane] != kWideNoPrim) lanes |= cross_lane(b, lane, ray, tmin, tmax, c);
    return lanes;
  }
};

// The scalar operations as one type: the Ops argument of the wide traversals.
struct ScalarWideOps {
  template <uint32_t N>
  using Boxes = ScalarWideBoxes<N>;
  using Triangles = ScalarWideTriangles;
};

}  // namespace raycode
