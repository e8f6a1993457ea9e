// Embree 3 as the comparison peer (bench, the CLI's bench and report, the agreement tests).
#include "peer/embree_peer.hpp"

#include <embree3/rtcore.h>
#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "raycode/core/error.hpp"

namespace raycode::peer {
namespace {

// Embree reports errors through a callback; keep the first message and throw after the call.
void on_error(void* user, RTCError code, const char* str) {
  auto* msg = static_cast<std::string*>(user);
  if (msg->empty()) *msg = fmt::format("embree error {}: {}", int(code), str ? str : "");
}

// The device's bytes in use, from its memory monitor.
bool on_memory(void* user, ssize_t bytes, bool /*post*/) {
  *static_cast<int64_t*>(user) += int64_t(bytes);
  return true;
}

}  // namespace

struct EmbreeScene::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::string error;
  double build_ms = 0;
  int64_t in_use = 0;      // bytes the device holds now (memory monitor)
  uint64_t bvh_bytes = 0;  // held after the scene build, less what the geometry held before it

  void check(const char* what) {
    if (!error.empty()) throw Error(fmt::format("{}: {}", what, error));
  }
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

const char* embree_build_id(EmbreeBuild b) {
  switch (b) {
    case EmbreeBuild::Default: return "default";
    case EmbreeBuild::High: return "high";
    case EmbreeBuild::Robust: return "robust";
  }
  return "?";
}

EmbreeScene::EmbreeScene(const Scene& scene, EmbreeBuild build) : impl_(std::make_unique<Impl>()) {
  const bool robust = build == EmbreeBuild::Robust;
  const bool high = build != EmbreeBuild::Default;
  Impl& m = *impl_;
  m.device = rtcNewDevice(nullptr);
  if (!m.device) throw Error(fmt::format("embree: cannot create a device (error {})", int(rtcGetDeviceError(nullptr))));
  rtcSetDeviceErrorFunction(m.device, on_error, &m.error);
  rtcSetDeviceMemoryMonitorFunction(m.device, on_memory, &m.in_use);
  const auto t0 = std::chrono::steady_clock::now();
  m.scene = rtcNewScene(m.device);
  if (robust) rtcSetSceneFlags(m.scene, RTC_SCENE_FLAG_ROBUST);
  if (high) rtcSetSceneBuildQuality(m.scene, RTC_BUILD_QUALITY_HIGH);
  const size_t n = scene.triangles.size();
  if (n > 0) {
    // One triangle geometry (geomID 0): primID = raycode's prim id (load order).
    RTCGeometry geom = rtcNewGeometry(m.device, RTC_GEOMETRY_TYPE_TRIANGLE);
    if (high) rtcSetGeometryBuildQuality(geom, RTC_BUILD_QUALITY_HIGH);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0,
                                                          RTC_FORMAT_FLOAT3, 3 * sizeof(float), 3 * n));
    auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0,
                                                               RTC_FORMAT_UINT3, 3 * sizeof(unsigned), n));
    m.check("embree: geometry buffers");
    for (size_t i = 0; i < n; ++i) {
      const Triangle& t = scene.triangles[i];
      const Vec3f p[3] = {t.v0, t.v1, t.v2};
      for (int k = 0; k < 3; ++k) {
        v[9 * i + 3 * k + 0] = p[k].x;
        v[9 * i + 3 * k + 1] = p[k].y;
        v[9 * i + 3 * k + 2] = p[k].z;
        idx[3 * i + k] = unsigned(3 * i + k);
      }
    }
    rtcCommitGeometry(geom);
    rtcAttachGeometryByID(m.scene, geom, 0);
    rtcReleaseGeometry(geom);
  }
  const int64_t before = m.in_use;
  rtcCommitScene(m.scene);
  m.bvh_bytes = uint64_t(std::max<int64_t>(0, m.in_use - before));
  m.build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  m.check("embree: scene build");
}

EmbreeScene::~EmbreeScene() = default;

uint64_t EmbreeScene::bvh_bytes() const { return impl_->bvh_bytes; }

double EmbreeScene::build_ms() const { return impl_->build_ms; }

void EmbreeScene::trace(std::span<const Ray> rays, std::span<Hit> hits, bool any_hit,
                        unsigned threads) const {
  if (rays.size() != hits.size()) throw Error("embree: hits and rays differ in length");
  RTCScene scene = impl_->scene;
  auto body = [&](size_t b, size_t e) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    for (size_t i = b; i < e; ++i) {
      const Ray& r = rays[i];
      Hit& h = hits[i];
      h = Hit{};
      RTCRayHit rh;
      rh.ray.org_x = r.org.x;
      rh.ray.org_y = r.org.y;
      rh.ray.org_z = r.org.z;
      rh.ray.tnear = r.tmin;
      rh.ray.dir_x = r.dir.x;
      rh.ray.dir_y = r.dir.y;
      rh.ray.dir_z = r.dir.z;
      rh.ray.time = 0.f;
      rh.ray.tfar = r.tmax;
      rh.ray.mask = unsigned(-1);
      rh.ray.id = 0;
      rh.ray.flags = 0;
      if (any_hit) {
        rtcOccluded1(scene, &ctx, &rh.ray);
        if (rh.ray.tfar == -INFINITY) h = {r.tmin, 0u, 0.f, 0.f};  // occluded: no t, no prim
        continue;
      }
      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(scene, &ctx, &rh);
      if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID) h = {rh.ray.tfar, rh.hit.primID, rh.hit.u, rh.hit.v};
    }
  };
  if (threads == 1 || rays.size() < 64) {
    body(0, rays.size());
    return;
  }
  auto run = [&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, rays.size(), 256),
                      [&](const tbb::blocked_range<size_t>& r) { body(r.begin(), r.end()); });
  };
  if (threads == 0) run();
  else tbb::task_arena(int(threads)).execute(run);
}

}  // namespace raycode::peer
