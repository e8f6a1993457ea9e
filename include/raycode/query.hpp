#pragma once
// Point and all-hits queries over an accel (docs/queries.md): the closest point on the mesh to
// each query point, every hit along each ray, and the number of hits. Batch calls over arrays,
// one thread or all cores with oneTBB, as trace(). Host only.
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "raycode/accel.hpp"
#include "raycode/geom/ray.hpp"
#include "raycode/query/closest_method.hpp"
#include "raycode/traverse/closest_leaf.hpp"
#include "raycode/traverse/tags.hpp"

namespace raycode {

// "closest-stack", "closest-trail" (RAYCODE_CLOSEST_METHODS); Error naming the valid ids.
ClosestMethod parse_closest_method(std::string_view id);
// What "auto" picks on this accel: the faster method (docs/queries.md) when its layout is
// there, else the other whose layout is; closest-stack for an empty tree or when neither is.
ClosestMethod choose_closest_method(const Accel& accel);
// parse_closest_method, plus "auto" → choose_closest_method(accel).
ClosestMethod parse_closest_method_or_auto(const Accel& accel, std::string_view id);

struct ClosestOptions {
  ClosestMethod method = ClosestMethod::Stack;
  uint32_t threads = 0;  // 0 = all cores, else at most kMaxThreads
};

// The one rule for a usable query point: finite, within ±kMaxCoordinate. Returns what is wrong,
// or nullptr.
const char* point_problem(Vec3f p);
// Throws Error naming the first point point_problem rejects: "point <index>: <problem>".
void check_points(std::span<const Vec3f> points);

// Throws Error when the accel lacks the layout of method m while its tree is not empty
// ("closest-point method 'closest-trail' is unavailable: the accel has no raycode-geo layout
// (build it with raycode-geo among its methods)").
void check_closest_method(const Accel& accel, ClosestMethod m);

// The closest point of the mesh to points[i] into out[i]; an empty scene, and a point that
// fails point_problem, give ClosestPoint{} (prim kInvalidPrim). Every method gives the same
// answer (ties: the smaller prim). counters, when non-null, receives the per-point counters of
// the counting build (node_visits, box_tests, tri_tests = triangles tested, parent_steps,
// box_beyond = boxes culled as beyond the radius).
void closest_points(const Accel& accel, std::span<const Vec3f> points, std::span<ClosestPoint> out,
                    const ClosestOptions& options, std::vector<RayCounters>* counters = nullptr);

// The all-hits queries traverse with a ray method's traversal and an all-hits leaf callback:
// stack-dist (the standard layout), wide4-stack or wide8-stack (scalar lane code).
struct HitsOptions {
  Method method = Method::StackDist;
  uint32_t threads = 0;
};
// Whether the all-hits queries run over method m's traversal.
bool all_hits_method(Method m);
// The method the all-hits queries use on this accel by default: wide8-stack, wide4-stack or
// stack-dist, the first whose layout it holds (stack-dist for an empty tree).
Method choose_hits_method(const Accel& accel);

// The number of distinct triangles each ray hits with t in [tmin, tmax] (a triangle an SBVH
// holds in several leaves counts once). Rays that fail ray_problem count 0. Throws Error for a
// method that is no all-hits method or whose layout is missing.
void count_hits(const Accel& accel, std::span<const Ray> rays, std::span<uint32_t> counts,
                const HitsOptions& options);

// Every hit of each ray: counts[i] hits of ray i, its hits following those of ray i − 1 in
// `hits`, each ray's sorted by t then prim, each triangle once.
struct HitList {
  std::vector<uint32_t> counts;
  std::vector<Hit> hits;
};
HitList list_hits(const Accel& accel, std::span<const Ray> rays, const HitsOptions& options);

}  // namespace raycode
