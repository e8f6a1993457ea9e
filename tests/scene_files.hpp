#pragma once
// Helpers of the scene-file tests (test_scene_strict, test_scene_limits, test_scene_differential):
// writing files, the expected one-line errors, an environment variable set for one scope.
#include <gtest/gtest.h>
#include <zlib.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <optional>
#include <string>
#include <vector>

#include "raycode/core/error.hpp"
#include "raycode/scene.hpp"

namespace raycode::test {

inline void write_file(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary);
  out.write(bytes.data(), std::streamsize(bytes.size()));
}

inline std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline void write_gzip(const std::filesystem::path& p, const std::string& bytes) {
  gzFile f = gzopen(p.string().c_str(), "wb");
  ASSERT_NE(f, nullptr);
  ASSERT_EQ(gzwrite(f, bytes.data(), unsigned(bytes.size())), int(bytes.size()));
  ASSERT_EQ(gzclose(f), Z_OK);
}

// `f` throws raycode::Error whose one-line message contains every one of `words`.
inline void expect_error(const std::function<void()>& f, const std::vector<std::string>& words,
                         const std::string& what) {
  try {
    f();
    ADD_FAILURE() << what << ": no error";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.find('\n'), std::string::npos) << what << ": message is not one line: " << m;
    for (const std::string& w : words)
      EXPECT_NE(m.find(w), std::string::npos) << what << ": '" << w << "' not in: " << m;
  } catch (const std::exception& e) {
    ADD_FAILURE() << what << ": not a raycode::Error: " << e.what();
  }
}

// Sets an environment variable for the life of the object, then restores it.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::string& value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    ::setenv(name, value.c_str(), 1);
  }
  ~ScopedEnv() {
    if (old_) ::setenv(name_, old_->c_str(), 1);
    else ::unsetenv(name_);
  }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  const char* name_;
  std::optional<std::string> old_;
};

inline std::string base64(const std::string& in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < in.size(); i += 3) {
    uint32_t v = uint32_t(uint8_t(in[i])) << 16;
    if (i + 1 < in.size()) v |= uint32_t(uint8_t(in[i + 1])) << 8;
    if (i + 2 < in.size()) v |= uint8_t(in[i + 2]);
    out += k[v >> 18 & 63];
    out += k[v >> 12 & 63];
    out += i + 1 < in.size() ? k[v >> 6 & 63] : '=';
    out += i + 2 < in.size() ? k[v & 63] : '=';
  }
  return out;
}

// A glTF of one triangle (positions 0..2 of a unit right triangle, 16-bit indices) whose JSON
// pieces a test may replace: `views` (the bufferViews array) and `extra` (more top-level members).
inline std::string gltf_triangle(const std::string& views =
                                     R"([{"buffer":0,"byteOffset":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":6}])",
                                 const std::string& extra = "", uint64_t count = 3) {
  const float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  const uint16_t idx[3] = {0, 1, 2};
  std::string buf(reinterpret_cast<const char*>(pos), sizeof pos);
  buf.append(reinterpret_cast<const char*>(idx), sizeof idx);
  buf.append(2, '\0');
  return R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],)"
         R"("meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1}]}],)"
         R"("buffers":[{"byteLength":44,"uri":"data:application/octet-stream;base64,)" + base64(buf) +
         R"("}],"bufferViews":)" + views + R"(,"accessors":[{"bufferView":0,"componentType":5126,"count":)" +
         std::to_string(count) + R"(,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},)"
         R"({"bufferView":1,"componentType":5123,"count":3,"type":"SCALAR"}])" + extra + "}";
}

inline uint64_t triangles_hash(const std::vector<Triangle>& t) {
  uint64_t h = 0xcbf29ce484222325ull;
  const unsigned char* p = reinterpret_cast<const unsigned char*>(t.data());
  for (size_t i = 0; i < t.size() * sizeof(Triangle); ++i) h = (h ^ p[i]) * 0x100000001b3ull;
  return h;
}

}  // namespace raycode::test
