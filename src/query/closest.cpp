#include <fmt/format.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <utility>

#include "raycode/core/error.hpp"
#include "raycode/query.hpp"
#include "raycode/trace.hpp"
#include "raycode/traverse/closest_leaf.hpp"
#include "raycode/traverse/closest_stack.hpp"
#include "raycode/traverse/closest_trail.hpp"
#include "raycode/traverse/closest_wide.hpp"
#include "trace/parallel.hpp"

namespace raycode {
namespace {

bool has_layout(const Accel& a, ClosestMethod m) {
  return a.host_views()[closest_layout(m)].count != 0;
}

template <ClosestMethod M, class CountKind>
void closest_point(const Accel& a, const LayoutViews& views, Vec3f p, ClosestPoint& out,
                   Counters<CountKind>& ctr) {
  out = ClosestPoint{};
  if (point_problem(p)) return;
  float best_d2 = INFINITY;
  if constexpr (M == ClosestMethod::Wide4 || M == ClosestMethod::Wide8) {
    constexpr uint32_t N = M == ClosestMethod::Wide4 ? 4 : 8;
    const WideView<N> wv = view<closest_layout(M)>(views);
    WideClosestPointLeaf<CountKind> leaf{wv.blocks, wv.block_count, p, &out, &ctr};
    traverse_closest_wide<N>(wv, p, best_d2, leaf, ctr);
  } else {
    ClosestPointLeaf<CountKind> leaf{
        a.ref_tris.data(), a.ref_prims.data(), uint32_t(a.ref_tris.size()), p, &out, &ctr};
    if constexpr (M == ClosestMethod::Stack)
      traverse_closest_stack(view<Layout::Bvh32>(views), p, best_d2, leaf, ctr);
    else
      traverse_closest_trail(view<Layout::RaycodeGeo>(views), p, best_d2, leaf, ctr);
  }
}

// The box of the whole tree from method M's layout (empty for an empty tree).
template <ClosestMethod M>
Box3f root_box(const LayoutViews& views) {
  Box3f root;
  if constexpr (M == ClosestMethod::Wide4 || M == ClosestMethod::Wide8) {
    const auto v = view<closest_layout(M)>(views);
    if (v.node_count)
      for (uint32_t s = 0; s < v.nodes[0].child_count; ++s) root.extend(v.nodes[0].box(s));
  } else {
    const auto v = view<closest_layout(M)>(views);
    if (v.node_count) root = v.nodes[0].box;
  }
  return root;
}

// Spreads the low 10 bits of x to every third bit (the Morton code's interleave).
uint32_t spread_bits(uint32_t x) {
  x &= 0x3FFu;
  x = (x | (x << 16)) & 0x030000FFu;
  x = (x | (x << 8)) & 0x0300F00Fu;
  x = (x | (x << 4)) & 0x030C30C3u;
  x = (x | (x << 2)) & 0x09249249u;
  return x;
}

// The order the points are answered in: along a Morton curve over the scene's box, so that
// successive queries walk the same nodes and triangles (a batch of scattered points otherwise
// misses the caches at nearly every node). Each answer depends on its point alone, so the order
// changes only the time. Small batches keep their own order.
constexpr size_t kMortonMinPoints = 4096;
std::vector<uint32_t> query_order(const Box3f& box, std::span<const Vec3f> points,
                                  uint32_t threads) {
  std::vector<uint32_t> order;
  if (points.size() < kMortonMinPoints || box.is_empty() || points.size() > UINT32_MAX)
    return order;
  const Vec3f ext = box.extent();
  const Vec3f scale{ext.x > 0 ? 1023.f / ext.x : 0.f, ext.y > 0 ? 1023.f / ext.y : 0.f,
                    ext.z > 0 ? 1023.f / ext.z : 0.f};
  std::vector<std::pair<uint32_t, uint32_t>> keyed(points.size());
  parallel_over(points.size(), threads, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      const Vec3f q = (min(max(points[i], box.lo), box.hi) - box.lo) * scale;  // NaN: kept as is
      auto cell = [](float c) { return c >= 0.f && c <= 1023.f ? uint32_t(c) : 0u; };
      keyed[i] = {
          spread_bits(cell(q.x)) | (spread_bits(cell(q.y)) << 1) | (spread_bits(cell(q.z)) << 2),
          uint32_t(i)};
    }
  });
  tbb::parallel_sort(keyed.begin(), keyed.end());
  order.resize(keyed.size());
  for (size_t k = 0; k < keyed.size(); ++k) order[k] = keyed[k].second;
  return order;
}

template <ClosestMethod M>
void closest_method(const Accel& a, std::span<const Vec3f> points, std::span<ClosestPoint> out,
                    uint32_t threads, std::vector<RayCounters>* counters) {
  const LayoutViews views = a.host_views();
  const std::vector<uint32_t> order = query_order(root_box<M>(views), points, threads);
  auto index = [&](size_t k) { return order.empty() ? k : size_t(order[k]); };
  if (counters) {
    counters->assign(points.size(), RayCounters{});
    parallel_over(points.size(), threads, [&](size_t b, size_t e) {
      for (size_t k = b; k < e; ++k) {
        const size_t i = index(k);
        Counters<Counting> ctr;
        closest_point<M>(a, views, points[i], out[i], ctr);
        (*counters)[i] = ctr.c;
      }
    });
  } else {
    parallel_over(points.size(), threads, [&](size_t b, size_t e) {
      Counters<Plain> ctr;
      for (size_t k = b; k < e; ++k) {
        const size_t i = index(k);
        closest_point<M>(a, views, points[i], out[i], ctr);
      }
    });
  }
}

}  // namespace

const char* point_problem(Vec3f p) {
  if (!is_finite(p)) return "is NaN or infinite";
  if (!within_coordinate_limit(p)) return "has a coordinate beyond ±2^61 (2.3e18)";
  return nullptr;
}

void check_points(std::span<const Vec3f> points) {
  for (size_t i = 0; i < points.size(); ++i)
    if (const char* why = point_problem(points[i]))
      throw Error(fmt::format("point {}: {}", i, why));
}

ClosestMethod parse_closest_method(std::string_view id) {
  std::string valid;
  for (uint32_t i = 0; i < kClosestMethodCount; ++i) {
    const ClosestMethod m = ClosestMethod(i);
    if (id == closest_method_id(m)) return m;
    valid += fmt::format("{}{}", i ? ", " : "", closest_method_id(m));
  }
  throw Error(fmt::format("unknown closest-point method '{}' (valid: auto, {})", id, valid));
}

ClosestMethod choose_closest_method(const Accel& accel) {
  // closest-stack is the faster on the CPU (docs/queries.md, bench/results/closest-20261218).
  for (ClosestMethod m :
       {ClosestMethod::Stack, ClosestMethod::Wide8, ClosestMethod::Wide4, ClosestMethod::Trail})
    if (has_layout(accel, m)) return m;
  return ClosestMethod::Stack;
}

ClosestMethod parse_closest_method_or_auto(const Accel& accel, std::string_view id) {
  if (id == kAutoMethodId) return choose_closest_method(accel);
  return parse_closest_method(id);
}

void check_closest_method(const Accel& accel, ClosestMethod m) {
  if (uint32_t(m) >= kClosestMethodCount)
    throw Error(fmt::format("unknown closest-point method {} (valid: 0..{})", uint32_t(m),
                            kClosestMethodCount - 1));
  if (accel.tree.empty() || has_layout(accel, m)) return;
  const std::string_view layout = layout_id(closest_layout(m));
  throw Error(fmt::format(
      "closest-point method '{}' is unavailable: the accel has no {} layout (build it with a "
      "method that traverses {} among its methods, e.g. {})",
      closest_method_id(m), layout, layout,
      m == ClosestMethod::Stack   ? "stack-dist"
      : m == ClosestMethod::Trail ? "dist-trail"
      : m == ClosestMethod::Wide4 ? "wide4-stack"
                                  : "wide8-stack"));
}

void closest_points(const Accel& accel, std::span<const Vec3f> points, std::span<ClosestPoint> out,
                    const ClosestOptions& options, std::vector<RayCounters>* counters) {
  if (out.size() != points.size()) throw Error("closest_points: out and points differ in length");
  check_closest_method(accel, options.method);
  check_thread_count(options.threads);
  switch (options.method) {
#define RAYCODE_CLOSEST_CASE(name, ...)                                                 \
  case ClosestMethod::name:                                                             \
    closest_method<ClosestMethod::name>(accel, points, out, options.threads, counters); \
    break;
    RAYCODE_CLOSEST_METHODS(RAYCODE_CLOSEST_CASE)
#undef RAYCODE_CLOSEST_CASE
  }
}

}  // namespace raycode
