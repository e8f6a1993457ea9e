// All hits along rays and their count: the ray methods' own traversals (stack-dist,
// wide4-stack, wide8-stack) with the all-hits leaf callbacks of traverse/all_hits_leaf.hpp.
#include <fmt/format.h>

#include <algorithm>
#include <mutex>
#include <utility>

#include "raycode/core/error.hpp"
#include "raycode/query.hpp"
#include "raycode/trace.hpp"
#include "raycode/traverse/all_hits_leaf.hpp"
#include "raycode/traverse/stack_dist.hpp"
#include "raycode/traverse/wide_ops.hpp"
#include "raycode/traverse/wide_stack.hpp"
#include "trace/parallel.hpp"

namespace raycode {
namespace {

// One ray's hits as the leaf callbacks report them (a reference at a time).
struct HitBuffer {
  std::vector<Hit> hits;
  void add(const Hit& h) { hits.push_back(h); }
};
struct HitCounter {
  uint32_t n = 0;
  void add(const Hit&) { ++n; }
};

// Every hit of ray r into sink.
template <Method M, class Sink>
void all_hits(const TraceViews& v, const Ray& r, Sink& sink) {
  if (ray_problem(r)) return;
  Counters<Plain> ctr;
  float tmax = r.tmax;
  const BoxRay br = make_box_ray(r);
  const WatertightRay wr = make_watertight_ray(r);
  if constexpr (wide_width(M) != 0) {
    constexpr uint32_t N = wide_width(M);
    const WideView<N> wv = view<layout_of(M)>(v.layouts);
    using Ops = ScalarWideOps;
    WideAllHitsLeaf<Plain, Sink, typename Ops::Triangles> leaf{
        wv.blocks, wv.block_count, typename Ops::Triangles(wr), r.tmin, &sink, &ctr};
    const typename Ops::template Boxes<N> boxes(br);
    traverse_wide_stack<N, ClosestHit>(wv, boxes, br, r.tmin, tmax, leaf, ctr);
  } else {
    AllHitsLeaf<Plain, Sink> leaf{v.ref_tris, v.ref_prims, v.ref_count, wr, r.tmin, &sink, &ctr};
    traverse_stack_dist<ClosestHit>(view<Layout::Bvh32>(v.layouts), br, r.tmin, tmax, leaf, ctr);
  }
}

// Sorts by t then prim and drops the repeats of a triangle held in several leaves (the same
// triangle gives the same t, so its repeats are adjacent).
void sort_unique(std::vector<Hit>& hits) {
  auto key = [](const Hit& h) { return std::pair(h.t, h.prim); };
  std::sort(hits.begin(), hits.end(), [&](const Hit& a, const Hit& b) { return key(a) < key(b); });
  hits.erase(std::unique(hits.begin(), hits.end(),
                         [&](const Hit& a, const Hit& b) { return key(a) == key(b); }),
             hits.end());
}

void check_hits_method(const Accel& a, Method m) {
  if (!all_hits_method(m))
    throw Error(fmt::format(
        "method '{}' has no all-hits query (valid: auto, stack-dist, wide4-stack, wide8-stack)",
        method_id(m)));
  check_method(a, m);
}

template <class F>
void dispatch_hits(Method m, F&& f) {
  switch (m) {
    case Method::Wide8Stack:
      f(MethodTag<Method::Wide8Stack>{});
      return;
    case Method::Wide4Stack:
      f(MethodTag<Method::Wide4Stack>{});
      return;
    default:
      f(MethodTag<Method::StackDist>{});
      return;
  }
}

}  // namespace

bool all_hits_method(Method m) {
  return m == Method::StackDist || m == Method::Wide4Stack || m == Method::Wide8Stack;
}

Method choose_hits_method(const Accel& accel) {
  const LayoutViews views = accel.host_views();
  for (Method m : {Method::Wide8Stack, Method::Wide4Stack, Method::StackDist})
    if (views[layout_of(m)].count != 0) return m;
  return Method::StackDist;
}

void count_hits(const Accel& accel, std::span<const Ray> rays, std::span<uint32_t> counts,
                const HitsOptions& options) {
  if (counts.size() != rays.size()) throw Error("count_hits: counts and rays differ in length");
  check_hits_method(accel, options.method);
  check_thread_count(options.threads);
  const TraceViews v = make_trace_views(accel);
  dispatch_hits(options.method, [&](auto tag) {
    constexpr Method M = decltype(tag)::value;
    // A spatial-split build holds a triangle in several leaves, and the wide traversals may
    // reach a leaf block more than once: those dedupe; stack-dist over the others counts
    // directly.
    const bool repeats = accel.builder == Builder::Sbvh || wide_width(M) != 0;
    parallel_over(rays.size(), options.threads, [&](size_t b, size_t e) {
      HitBuffer buf;
      for (size_t i = b; i < e; ++i) {
        if (repeats) {
          buf.hits.clear();
          all_hits<M>(v, rays[i], buf);
          sort_unique(buf.hits);
          counts[i] = uint32_t(buf.hits.size());
        } else {
          HitCounter c;
          all_hits<M>(v, rays[i], c);
          counts[i] = c.n;
        }
      }
    });
  });
}

HitList list_hits(const Accel& accel, std::span<const Ray> rays, const HitsOptions& options) {
  check_hits_method(accel, options.method);
  check_thread_count(options.threads);
  const TraceViews v = make_trace_views(accel);
  HitList out;
  out.counts.assign(rays.size(), 0);
  // Each block of rays keeps its hits apart; they are joined in ray order at the end.
  std::mutex mutex;
  std::vector<std::pair<size_t, std::vector<Hit>>> blocks;
  dispatch_hits(options.method, [&](auto tag) {
    constexpr Method M = decltype(tag)::value;
    parallel_over(rays.size(), options.threads, [&](size_t b, size_t e) {
      std::vector<Hit> mine;
      HitBuffer buf;
      for (size_t i = b; i < e; ++i) {
        buf.hits.clear();
        all_hits<M>(v, rays[i], buf);
        sort_unique(buf.hits);
        out.counts[i] = uint32_t(buf.hits.size());
        mine.insert(mine.end(), buf.hits.begin(), buf.hits.end());
      }
      const std::lock_guard lock(mutex);
      blocks.emplace_back(b, std::move(mine));
    });
  });
  std::sort(blocks.begin(), blocks.end(),
            [](const auto& x, const auto& y) { return x.first < y.first; });
  size_t total = 0;
  for (const auto& blk : blocks) total += blk.second.size();
  out.hits.reserve(total);
  for (const auto& blk : blocks)
    out.hits.insert(out.hits.end(), blk.second.begin(), blk.second.end());
  return out;
}

}  // namespace raycode
