// The point and all-hits queries from Python (raycode/query.hpp), and the one-pass ray cast with
// Open3D's result values that raycode.RaycastingScene is built on. Inputs and outputs are numpy
// buffers the caller made; every call runs with the GIL released, in chunks between which
// Ctrl-C is looked for (as trace_into).
#include "raycode/query.hpp"

#include <nanobind/ndarray.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <shared_mutex>
#include <span>
#include <string>
#include <tuple>
#include <vector>

#include "bindings.hpp"
#include "raycode/method.hpp"
#include "raycode/trace.hpp"

namespace raycode::python {
namespace {

template <class T, int... Shape>
using In = nb::ndarray<const T, nb::shape<Shape...>, nb::c_contig, nb::device::cpu>;
template <class T, int... Shape>
using Out = nb::ndarray<T, nb::shape<Shape...>, nb::c_contig, nb::device::cpu>;
template <class T>
using Owned = nb::ndarray<nb::numpy, T, nb::ndim<1>>;

static_assert(sizeof(Vec3f) == 3 * sizeof(float) && sizeof(Ray) == 8 * sizeof(float));

// Chunks as trace_into's: the first of kChunk items, each later one as many as the last did in
// kChunkSeconds (at most 8× a step, never below kChunk). body(first, count) runs without the
// GIL and with the accel's layouts read-locked (Accel.prepare may add one meanwhile); Ctrl-C
// between chunks raises KeyboardInterrupt.
constexpr size_t kChunk = size_t(1) << 16;
constexpr double kChunkSeconds = 0.25;
template <class Body>
void in_chunks(const Accel& a, size_t n, Body&& body) {
  size_t chunk = kChunk;
  for (size_t first = 0; first < n;) {
    const size_t count = std::min(chunk, n - first);
    const auto t0 = std::chrono::steady_clock::now();
    {
      nb::gil_scoped_release unlocked;
      std::shared_lock read(layouts_mutex(a));
      body(first, count);
    }
    if (PyErr_CheckSignals() != 0) throw nb::python_error();
    first += count;
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    chunk = size_t(std::clamp(double(count) * kChunkSeconds / std::max(s, 1e-9), double(kChunk),
                              double(chunk) * 8));
  }
}

uint32_t thread_count(uint64_t threads) {
  value_errors([&] { check_thread_count(threads); });
  return uint32_t(threads);
}

void same_rows(const char* call, size_t n, std::initializer_list<size_t> rows) {
  for (size_t r : rows)
    if (r != n)
      throw nb::value_error(
          (std::string(call) + ": the outputs and the inputs differ in length").c_str());
}

template <class T>
Owned<T> to_numpy(std::vector<T>&& v) {
  auto* held = new std::vector<T>(std::move(v));
  nb::capsule owner(held, [](void* p) noexcept { delete static_cast<std::vector<T>*>(p); });
  return Owned<T>(held->data(), {held->size()}, owner);
}

void closest_points_into(const Accel& a, const In<float, -1, 3>& points,
                         const Out<float, -1, 3>& out_points, const Out<uint32_t, -1>& out_prim,
                         const Out<float, -1, 2>& out_uv, const std::string& method,
                         uint64_t threads) {
  ClosestOptions o;
  o.threads = thread_count(threads);
  {
    nb::gil_scoped_release unlocked;
    std::shared_lock read(layouts_mutex(a));
    o.method = value_errors([&] { return parse_closest_method_or_auto(a, method); });
    check_closest_method(a, o.method);
  }
  const size_t n = points.shape(0);
  same_rows("closest_points", n, {out_points.shape(0), out_prim.shape(0), out_uv.shape(0)});
  const std::span<const Vec3f> all(reinterpret_cast<const Vec3f*>(points.data()), n);
  {
    nb::gil_scoped_release unlocked;
    value_errors([&] { check_points(all); });
  }
  float* op = out_points.data();
  uint32_t* oprim = out_prim.data();
  float* ouv = out_uv.data();
  std::vector<ClosestPoint> piece;
  in_chunks(a, n, [&](size_t first, size_t count) {
    piece.resize(count);
    closest_points(a, all.subspan(first, count), piece, o);
    for (size_t i = 0; i < count; ++i) {
      const ClosestPoint& c = piece[i];
      const size_t k = first + i;
      op[3 * k] = c.point.x, op[3 * k + 1] = c.point.y, op[3 * k + 2] = c.point.z;
      oprim[k] = c.prim;
      ouv[2 * k] = c.u, ouv[2 * k + 1] = c.v;
    }
  });
}

HitsOptions hits_options(const Accel& a, uint64_t threads) {
  HitsOptions o;
  o.threads = thread_count(threads);
  nb::gil_scoped_release unlocked;
  std::shared_lock read(layouts_mutex(a));
  o.method = choose_hits_method(a);
  return o;
}

void count_hits_into(const Accel& a, const In<float, -1, 8>& rays, const Out<uint32_t, -1>& out,
                     uint64_t threads) {
  const HitsOptions o = hits_options(a, threads);
  const size_t n = rays.shape(0);
  same_rows("count_hits", n, {out.shape(0)});
  const std::span<const Ray> all(reinterpret_cast<const Ray*>(rays.data()), n);
  const std::span<uint32_t> counts(out.data(), n);
  in_chunks(a, n, [&](size_t first, size_t count) {
    count_hits(a, all.subspan(first, count), counts.subspan(first, count), o);
  });
}

std::tuple<Owned<uint32_t>, Owned<uint32_t>, Owned<float>, Owned<float>, Owned<float>> list_hits_of(
    const Accel& a, const In<float, -1, 8>& rays, uint64_t threads) {
  const HitsOptions o = hits_options(a, threads);
  const size_t n = rays.shape(0);
  const std::span<const Ray> all(reinterpret_cast<const Ray*>(rays.data()), n);
  std::vector<uint32_t> counts(n), prim;
  std::vector<float> t, u, v;
  in_chunks(a, n, [&](size_t first, size_t count) {
    const HitList l = list_hits(a, all.subspan(first, count), o);
    std::copy(l.counts.begin(), l.counts.end(), counts.begin() + first);
    for (const Hit& h : l.hits) {
      prim.push_back(h.prim);
      t.push_back(h.t);
      u.push_back(h.u);
      v.push_back(h.v);
    }
  });
  return {to_numpy(std::move(counts)), to_numpy(std::move(prim)), to_numpy(std::move(t)),
          to_numpy(std::move(u)), to_numpy(std::move(v))};
}

void cast_open3d_into(const Accel& a, const In<float, -1, 6>& rays6, float tnear, float tfar,
                      const std::string& mode, const std::string& method, uint64_t threads,
                      const In<uint32_t, -1>& geometry_of_prim,
                      const In<uint32_t, -1>& first_prim_of_geometry,
                      const In<float, -1, 3>& face_normals, const Out<float, -1>& out_t,
                      const Out<uint32_t, -1>& out_geom, const Out<uint32_t, -1>& out_prim,
                      const Out<float, -1, 2>& out_uv, const Out<float, -1, 3>& out_normal) {
  TraceOptions o;
  o.mode = value_errors([&] { return parse_hit_mode(mode); });
  o.threads = thread_count(threads);
  o.method = method == kAutoMethodId ? Method{} : parse_python_method(method);
  {
    nb::gil_scoped_release unlocked;
    std::shared_lock read(layouts_mutex(a));
    if (method == kAutoMethodId) o.method = choose_method(a, WideIsa::Auto).method;
    check_method(a, o.method);
  }
  const size_t n = rays6.shape(0), f = a.triangle_count;
  same_rows(
      "cast_rays", n,
      {out_t.shape(0), out_geom.shape(0), out_prim.shape(0), out_uv.shape(0), out_normal.shape(0)});
  if (geometry_of_prim.shape(0) != f || face_normals.shape(0) != f)
    throw nb::value_error("cast_rays: geometry_of_prim and face_normals need one row per triangle");
  const uint32_t* geom_of = geometry_of_prim.data();
  const uint32_t* first_of = first_prim_of_geometry.data();
  const size_t g = first_prim_of_geometry.shape(0);
  // The tables are checked where a hit reads them (not all F rows on every call).
  bool tables_disagree = false;
  const float* r6 = rays6.data();
  const float* normals = face_normals.data();
  std::vector<Ray> rays;
  std::vector<Hit> hits;
  in_chunks(a, n, [&](size_t first, size_t count) {
    rays.resize(count);
    hits.resize(count);
    for (size_t i = 0; i < count; ++i) {
      const float* r = r6 + 6 * (first + i);
      rays[i] = Ray{{r[0], r[1], r[2]}, tnear, {r[3], r[4], r[5]}, tfar};
    }
    o.first_index = first;
    trace(a, rays, hits, o);
    for (size_t i = 0; i < count; ++i) {
      const Hit& h = hits[i];
      const size_t k = first + i;
      if (!h.is_hit()) {
        out_t.data()[k] = INFINITY;
        out_geom.data()[k] = out_prim.data()[k] = kInvalidPrim;
        out_uv.data()[2 * k] = out_uv.data()[2 * k + 1] = 0.f;
        for (int c = 0; c < 3; ++c) out_normal.data()[3 * k + c] = 0.f;
        continue;
      }
      const uint32_t geom = h.prim < f ? geom_of[h.prim] : uint32_t(g);
      if (geom >= g || first_of[geom] > h.prim) {
        tables_disagree = true;
        continue;
      }
      out_t.data()[k] = h.t;
      out_geom.data()[k] = geom;
      out_prim.data()[k] = h.prim - first_of[geom];
      out_uv.data()[2 * k] = h.u;
      out_uv.data()[2 * k + 1] = h.v;
      for (int c = 0; c < 3; ++c) out_normal.data()[3 * k + c] = normals[3 * size_t(h.prim) + c];
    }
  });
  if (tables_disagree)
    throw nb::value_error("cast_rays: geometry_of_prim and first_prim_of_geometry disagree");
}

}  // namespace

void bind_query(nb::module_& m) {
  m.def("closest_points_into", &closest_points_into, nb::arg("accel"),
        nb::arg("points").noconvert(), nb::arg("out_points").noconvert(),
        nb::arg("out_prim").noconvert(), nb::arg("out_uv").noconvert(), nb::arg("method"),
        nb::arg("threads"),
        "The closest point of the mesh to each point (N, 3) float32: out_points (N, 3), out_prim "
        "(N,) uint32 (scene triangle index; 0xFFFFFFFF for an empty scene), out_uv (N, 2) (u "
        "weights the second corner, v the third). method: auto, closest-stack or closest-trail. "
        "ValueError naming the first NaN, infinite or out-of-range point. Releases the GIL.");
  m.def("count_hits_into", &count_hits_into, nb::arg("accel"), nb::arg("rays").noconvert(),
        nb::arg("out").noconvert(), nb::arg("threads"),
        "The number of distinct triangles each ray (N, 8) float32 hits with t in [tmin, tmax], "
        "into out (N,) uint32. Rays that cannot be traced count 0. Releases the GIL.");
  m.def("list_hits", &list_hits_of, nb::arg("accel"), nb::arg("rays").noconvert(),
        nb::arg("threads"),
        "Every hit of each ray (N, 8) float32: (counts (N,) uint32, prim (M,) uint32, t, u, v "
        "(M,) float32), ray by ray, each ray's sorted by t then prim, each triangle once.");
  m.def("cast_open3d_into", &cast_open3d_into, nb::arg("accel"), nb::arg("rays6").noconvert(),
        nb::arg("tnear"), nb::arg("tfar"), nb::arg("mode"), nb::arg("method"), nb::arg("threads"),
        nb::arg("geometry_of_prim").noconvert(), nb::arg("first_prim_of_geometry").noconvert(),
        nb::arg("face_normals").noconvert(), nb::arg("out_t").noconvert(),
        nb::arg("out_geom").noconvert(), nb::arg("out_prim").noconvert(),
        nb::arg("out_uv").noconvert(), nb::arg("out_normal").noconvert(),
        "Open3D's cast_rays / test_occlusions in one pass: rays (N, 6) float32 (origin, "
        "direction) over [tnear, tfar]; mode closest or any. Misses: t inf, ids 0xFFFFFFFF, uv "
        "and normal 0; out_prim is local to its geometry. Rays that cannot be traced are misses.");
}

}  // namespace raycode::python
