// Spatial-split BVH builder (Stich, Friedrich, Dietrich, "Spatial Splits in Bounding Volume
// Hierarchies", HPG 2009) on the shared top-down driver; see build/sbvh.hpp. The split choice:
// the binned SAH object split, or a spatial split (build/sbvh/spatial_split.hpp) where the
// object split's children overlap and the node has room for more references, whichever is
// cheaper; a leaf when that is cheaper still.
#include "raycode/build/sbvh.hpp"

#include <fmt/format.h>

#include <cmath>

#include "build/sbvh/spatial_split.hpp"
#include "build/top_down.hpp"
#include "raycode/core/error.hpp"

namespace raycode {
namespace {

struct SbvhSplitter {
  const SbvhConfig& cfg;
  float alpha_area = 0.f;

  void start(const BuildNode& root) { alpha_area = cfg.alpha * root.box.area(); }

  // Fewer bins in small nodes (as build_sah does): the fixed cost of clearing and sweeping the
  // bins dominates the nodes of a few dozen references, which are most nodes, while the SAH
  // cost hardly changes.
  uint32_t object_bins(uint32_t n) const { return std::min(cfg.sah.bins, 4 + n / 8); }
  uint32_t spatial_bins(uint32_t n) const { return std::min(cfg.spatial_bins, 4 + n / 16); }

  SplitDecision decide(BuildContext& ctx, const BuildNode& node, BuildNode& lower,
                       BuildNode& upper, int& axis) const {
    const SahCosts& costs = cfg.sah.costs;
    const uint32_t n = node.size();
    const float area = node.box.area();
    const CentroidMap map(node.cbox, object_bins(n));
    ObjectSplit object;
    if (map.any_usable()) object = ctx.find_object_split(node, map, costs);
    const float object_cost =
        object.valid() ? costs.traversal * area + object.cost : INFINITY;
    SpatialSplit spatial;
    // Not in nodes of two references: there the object split already gives one reference per
    // child, and a spatial split can only add references.
    if (node.room() > 0 && n > 2) {
      // Spatial splits only where the object split's children overlap noticeably (Stich et al.
      // §4.3).
      const float overlap =
          object.valid() ? intersection(object.lower_box, object.upper_box).area() : INFINITY;
      if (overlap > alpha_area) {
        const SpatialSplit s = find_spatial_split(ctx, node, spatial_bins(n), costs);
        if (s.valid() && s.cost < object_cost &&
            uint64_t(s.nl) + s.nr <= uint64_t(node.cap) - node.begin)
          spatial = s;
      }
    }
    const float best_cost = spatial.valid() ? spatial.cost : object_cost;
    const float leaf_cost = costs.intersection * float(n) * area;
    if (n <= ctx.config().max_leaf_refs && (best_cost == INFINITY || leaf_cost <= best_cost))
      return SplitDecision::Leaf;
    if (spatial.valid()) {
      axis = spatial.axis;
      if (perform_spatial_split(ctx, node, spatial, lower, upper)) return SplitDecision::Split;
      // The spatial split degenerated; the references are whole again.
    }
    if (!object.valid()) return SplitDecision::Fallback;
    axis = object.axis;
    return ctx.partition(node, map, object.axis, object.pos, lower, upper)
               ? SplitDecision::Split
               : SplitDecision::Fallback;
  }
};

}  // namespace

BinaryTree build_sbvh(std::span<const Triangle> triangles, const SbvhConfig& config) {
  check_sah_config("sbvh", config.sah);
  if (config.spatial_bins < 2 || config.spatial_bins > kMaxSahBins)
    throw Error(fmt::format("sbvh: spatial_bins must be between 2 and {} (got {})", kMaxSahBins,
                            config.spatial_bins));
  if (!(config.ref_budget >= 1.f) || !std::isfinite(config.ref_budget))
    throw Error(
        fmt::format("sbvh: ref_budget must be a finite number >= 1 (got {})", config.ref_budget));
  if (!(config.alpha >= 0.f)) throw Error(fmt::format("sbvh: alpha must be >= 0 (got {})", config.alpha));
  const TopDownConfig driver{.name = "sbvh",
                             .min_leaf_refs = config.sah.min_leaf_refs,
                             .max_leaf_refs = config.sah.max_leaf_refs,
                             .ref_budget = config.ref_budget,
                             .keep_ref_boxes = true};
  SbvhSplitter splitter{config};
  return build_top_down(triangles, driver, config.sah.threads, splitter);
}

}  // namespace raycode
