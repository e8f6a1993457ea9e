// The naive reference builder on the shared top-down driver: it never chooses a split itself,
// so every inner node is the driver's object median on the largest centroid extent.
#include "raycode/build/median.hpp"

#include "build/top_down.hpp"

namespace raycode {
namespace {

struct MedianSplitter {
  void start(const BuildNode&) {}
  SplitDecision decide(BuildContext&, const BuildNode&, BuildNode&, BuildNode&, int&) const {
    return SplitDecision::Fallback;
  }
};

}  // namespace

BinaryTree build_median(std::span<const Triangle> triangles, const MedianConfig& config) {
  const TopDownConfig driver{.name = "median",
                             .min_leaf_refs = config.max_leaf_refs,
                             .max_leaf_refs = config.max_leaf_refs};
  MedianSplitter splitter;
  return build_top_down(triangles, driver, config.threads, splitter);
}

}  // namespace raycode
