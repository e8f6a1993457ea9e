// Binned SAH builder (Wald 2007) on the shared top-down driver: the split is the cheapest
// centroid-binned object split, or a leaf when that is cheaper.
#include "raycode/build/sah.hpp"

#include "build/top_down.hpp"

namespace raycode {
namespace {

struct SahSplitter {
  const SahConfig& cfg;

  void start(const BuildNode&) {}

  SplitDecision decide(BuildContext& ctx, const BuildNode& node, BuildNode& lower,
                       BuildNode& upper, int& axis) const {
    const uint32_t n = node.size();
    // Fewer bins for small nodes (as Embree does, 4 + n/20): there the fixed cost of the bins
    // and the sweep dominates, and the SAH cost does not suffer.
    const CentroidMap map(node.cbox, std::min(cfg.bins, 4 + n / 20));
    if (!map.any_usable()) return SplitDecision::Fallback;
    const ObjectSplit split = ctx.find_object_split(node, map, cfg.costs);
    if (!split.valid()) return SplitDecision::Fallback;
    const float area = node.box.area();
    const float leaf_cost = cfg.costs.intersection * float(n) * area;
    if (n <= ctx.config().max_leaf_refs && leaf_cost <= cfg.costs.traversal * area + split.cost)
      return SplitDecision::Leaf;
    axis = split.axis;
    return ctx.partition(node, map, split.axis, split.pos, lower, upper) ? SplitDecision::Split
                                                                           : SplitDecision::Fallback;
  }
};

}  // namespace

BinaryTree build_sah(std::span<const Triangle> triangles, const SahConfig& config) {
  check_sah_config("sah", config);
  const TopDownConfig driver{.name = "sah",
                             .min_leaf_refs = config.min_leaf_refs,
                             .max_leaf_refs = config.max_leaf_refs};
  SahSplitter splitter{config};
  return build_top_down(triangles, driver, config.threads, splitter);
}

}  // namespace raycode
