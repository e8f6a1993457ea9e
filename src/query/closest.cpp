#include <fmt/format.h>

#include "raycode/core/error.hpp"
#include "raycode/query.hpp"
#include "raycode/trace.hpp"
#include "raycode/traverse/closest_leaf.hpp"
#include "raycode/traverse/closest_stack.hpp"
#include "raycode/traverse/closest_trail.hpp"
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
  ClosestPointLeaf<CountKind> leaf{
      a.ref_tris.data(), a.ref_prims.data(), uint32_t(a.ref_tris.size()), p, &out, &ctr};
  float best_d2 = INFINITY;
  if constexpr (M == ClosestMethod::Stack)
    traverse_closest_stack(view<Layout::Bvh32>(views), p, best_d2, leaf, ctr);
  else
    traverse_closest_trail(view<Layout::RaycodeGeo>(views), p, best_d2, leaf, ctr);
}

template <ClosestMethod M>
void closest_method(const Accel& a, std::span<const Vec3f> points, std::span<ClosestPoint> out,
                    uint32_t threads, std::vector<RayCounters>* counters) {
  const LayoutViews views = a.host_views();
  if (counters) {
    counters->assign(points.size(), RayCounters{});
    parallel_over(points.size(), threads, [&](size_t b, size_t e) {
      for (size_t i = b; i < e; ++i) {
        Counters<Counting> ctr;
        closest_point<M>(a, views, points[i], out[i], ctr);
        (*counters)[i] = ctr.c;
      }
    });
  } else {
    parallel_over(points.size(), threads, [&](size_t b, size_t e) {
      Counters<Plain> ctr;
      for (size_t i = b; i < e; ++i) closest_point<M>(a, views, points[i], out[i], ctr);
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
  for (ClosestMethod m : {ClosestMethod::Stack, ClosestMethod::Trail})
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
      m == ClosestMethod::Stack ? "stack-dist" : "dist-trail"));
}

void closest_points(const Accel& accel, std::span<const Vec3f> points, std::span<ClosestPoint> out,
                    const ClosestOptions& options, std::vector<RayCounters>* counters) {
  if (out.size() != points.size()) throw Error("closest_points: out and points differ in length");
  check_closest_method(accel, options.method);
  check_thread_count(options.threads);
  if (options.method == ClosestMethod::Stack)
    closest_method<ClosestMethod::Stack>(accel, points, out, options.threads, counters);
  else
    closest_method<ClosestMethod::Trail>(accel, points, out, options.threads, counters);
}

}  // namespace raycode
