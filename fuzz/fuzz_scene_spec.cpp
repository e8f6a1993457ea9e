// The procedural scene spec "proc:NAME[:SIZE]" (load_scene): every spec is a scene or a
// raycode::Error, and a scene is non-empty, finite, named by its spec and the same on every call.
// Generating is linear in SIZE, so specs that would generate more than kFuzzSize triangles are
// left out (sizes past kMaxProceduralSize stay in: they must fail at once); file specs are
// fuzz_mesh_obj's and fuzz_mesh_ply's.
#include <algorithm>
#include <cstring>

#include "fuzz_support.hpp"
#include "raycode/core/error.hpp"
#include "raycode/scene.hpp"

namespace {

constexpr uint64_t kFuzzSize = 3000;

// Whether the spec names a generator and a size it would spend long on (no SIZE: the default).
bool too_slow(const std::string& spec) {
  const std::string rest = spec.substr(5);
  const size_t colon = rest.find(':');
  const std::vector<std::string> names = raycode::procedural_scene_names();
  if (std::find(names.begin(), names.end(), rest.substr(0, colon)) == names.end()) return false;
  if (colon == std::string::npos) return true;
  uint64_t v = 0;
  for (char c : rest.substr(colon + 1)) {
    if (c < '0' || c > '9') return false;
    v = std::min<uint64_t>(v * 10 + uint64_t(c - '0'), uint64_t(1) << 40);
  }
  return v > kFuzzSize && v <= raycode::kMaxProceduralSize;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace raycode;
  const std::string spec(fuzz::as_text(data, size));
  if (spec.rfind("proc:", 0) != 0 || too_slow(spec)) return 0;
  Scene s;
  try {
    s = load_scene(spec);
  } catch (const Error&) {
    return 0;
  }
  if (s.name != spec) fuzz::fail(fmt::format("'{}' loads as '{}'", spec, s.name));
  if (s.triangles.empty()) fuzz::fail(fmt::format("'{}' has no triangles", spec));
  check_scene(s);  // throws (uncaught: a crash) on a NaN or infinite vertex
  const Scene again = load_scene(spec);
  if (again.triangles.size() != s.triangles.size() ||
      std::memcmp(again.triangles.data(), s.triangles.data(),
                  s.triangles.size() * sizeof(Triangle)) != 0)
    fuzz::fail(fmt::format("'{}' differs between two loads", spec));
  return 0;
}
