#pragma once
// Embree 3 as the comparison peer: the same triangles, rtcIntersect1 / rtcOccluded1 per ray.
#include <memory>
#include <span>

#include "raycode/geom/ray.hpp"
#include "raycode/scene.hpp"

namespace raycode::peer {

// How Embree builds the scene. Default is what a user gets without asking (no scene flags,
// RTC_BUILD_QUALITY_MEDIUM); High asks for RTC_BUILD_QUALITY_HIGH (Embree's SBVH-style build with
// spatial splits) and no scene flags. raycode's speed is compared with the faster of those two
// (issue 19). Robust adds RTC_SCENE_FLAG_ROBUST to High (the agreement tests' peer: watertight,
// like raycode's triangle test), which makes Embree slower.
enum class EmbreeBuild { Default, High, Robust };
// Every build, in the order bench writes their rows.
inline constexpr EmbreeBuild kEmbreeBuilds[] = {EmbreeBuild::Default, EmbreeBuild::High,
                                                EmbreeBuild::Robust};
// "default", "high", "robust".
const char* embree_build_id(EmbreeBuild b);

class EmbreeScene {
 public:
  explicit EmbreeScene(const Scene& scene, EmbreeBuild build = EmbreeBuild::Robust);
  ~EmbreeScene();
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;

  double build_ms() const;
  // Bytes Embree holds for the acceleration structure (its BVH and leaf triangles): what its
  // device allocated during the scene build and still holds after it (a memory monitor), the
  // geometry's own vertex and index buffers not counted.
  uint64_t bvh_bytes() const;
  // rtcIntersect1 (closest) or rtcOccluded1 (any: t and prim left as a miss unless occluded;
  // an occluded ray gets t = tmin, prim = 0).
  // threads: 0 = all cores; tbb::parallel_for over rays, one call per ray.
  void trace(std::span<const Ray> rays, std::span<Hit> hits, bool any_hit, unsigned threads) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace raycode::peer
