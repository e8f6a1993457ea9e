// Bounded work per input byte (issue 20, class 3) and cache entries that name their source
// (class 6): a few bytes cannot ask for gigabytes or hours, the limits are documented
// environment variables, and a cache entry is used only for the file it was made from.
#include <sys/time.h>

#include <chrono>
#include <cmath>
#include <fmt/format.h>

#include "scene_files.hpp"
#include "support.hpp"

namespace raycode {
namespace {

namespace fs = std::filesystem;
using test::expect_error;
using test::ScopedEnv;
using test::write_file;

double seconds_of(const std::function<void()>& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::function<void()> loader(const fs::path& p) {
  const std::string s = p.string();
  return [s] { load_scene(s); };
}

TEST(SceneLimits, TinyNffFilesAreRefusedBeforeTheyTessellate) {
  const fs::path dir = test::temp_dir("limits-nff");
  // 30 bytes asking for 10^8 polygon vertices (past 60 s at 5 GB) and 17 bytes of tessellation
  // (5.2 M triangles): NFF is not read at all unless allowed.
  write_file(dir / "poly.nff", "p 100000000\n0 0 0\n1 0 0\n0 1 0\n");
  write_file(dir / "tess.nff", "tess 2000\ns 0 0 0 1\n");
  for (const char* f : {"poly.nff", "tess.nff"}) {
    const double s = seconds_of([&] { expect_error(loader(dir / f), {f, ".nff is not a format"}, f); });
    EXPECT_LT(s, 1.0) << f;
  }
}

TEST(SceneLimits, ObjPolygonsAndGroupsAreBounded) {
  const fs::path dir = test::temp_dir("limits-obj");
  auto polygon = [](size_t n) {
    std::string s;
    for (size_t i = 0; i < n; ++i)
      s += fmt::format("v {} {} 0\n", std::cos(6.283185307 * double(i) / double(n)), std::sin(6.283185307 * double(i) / double(n)));
    s += "f";
    for (size_t i = 1; i <= n; ++i) s += " " + std::to_string(i);
    return s + "\n";
  };
  // One face of 30,000 vertices took assimp's O(n²) ear clipping 13 s.
  write_file(dir / "big.obj", polygon(30'000));
  double s = seconds_of([&] {
    expect_error(loader(dir / "big.obj"), {"big.obj", "30000 vertices", "RAYCODE_MAX_FACE_VERTICES"}, "30,000-gon");
  });
  EXPECT_LT(s, 2.0);
  // A polygon at the limit loads, triangulated.
  write_file(dir / "ok.obj", polygon(1024));
  Scene sc;
  s = seconds_of([&] { sc = load_scene((dir / "ok.obj").string()); });
  EXPECT_EQ(sc.triangles.size(), 1022u);
  EXPECT_LT(s, 5.0);
  {
    const ScopedEnv lift("RAYCODE_MAX_FACE_VERTICES", "2000");
    write_file(dir / "mid.obj", polygon(1500));
    EXPECT_EQ(load_scene((dir / "mid.obj").string()).triangles.size(), 1498u);
  }
  // 100,000 one-face objects took 43 s.
  std::string many = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  for (int i = 0; i < 100'000; ++i) many += "o x" + std::to_string(i) + "\nf 1 2 3\n";
  write_file(dir / "many.obj", many);
  s = seconds_of([&] { expect_error(loader(dir / "many.obj"), {"line 20004", "RAYCODE_MAX_GROUPS"}, "100,000 objects"); });
  EXPECT_LT(s, 2.0);
}

TEST(SceneLimits, TrianglesAndInflatedBytesAreBoundedAndOverridable) {
  const fs::path dir = test::temp_dir("limits-count");
  write_file(dir / "two.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3 4\n");
  {
    const ScopedEnv low("RAYCODE_MAX_TRIANGLES", "1");
    expect_error(loader(dir / "two.obj"), {"two.obj", "more than 1 triangles", "RAYCODE_MAX_TRIANGLES"}, "OBJ count");
    write_file(dir / "two.ply", "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
                                "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n4 0 1 2 3\n");
    expect_error(loader(dir / "two.ply"), {"two.ply", "RAYCODE_MAX_TRIANGLES"}, "PLY count");
  }
  for (const char* bad : {"0", "-1", "12x", "99999999999999999999999"}) {
    const ScopedEnv env("RAYCODE_MAX_TRIANGLES", bad);
    expect_error(loader(dir / "two.obj"), {"$RAYCODE_MAX_TRIANGLES", "positive integer"}, bad);
  }
  // A gzip stream inflating past the limit stops there (an 8 MB file inflated to 8 GiB).
  const std::string body = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n" + std::string(100'000, '\n');
  test::write_gzip(dir / "bomb.obj.gz", body);
  {
    const ScopedEnv low("RAYCODE_MAX_INFLATED_BYTES", "50000");
    const double s = seconds_of([&] {
      expect_error(loader(dir / "bomb.obj.gz"), {"bomb.obj.gz", "inflates to more than 50000 bytes"}, "gzip bomb");
    });
    EXPECT_LT(s, 1.0);
  }
  {
    const ScopedEnv exact("RAYCODE_MAX_INFLATED_BYTES", std::to_string(body.size()));
    EXPECT_EQ(load_scene((dir / "bomb.obj.gz").string()).triangles.size(), 1u);
  }
}

// The cache entry holds its source's identity: another file's entry, or this file's before it
// changed (even with the same size and mtime), is rebuilt, never served.
TEST(SceneLimits, CacheEntriesNameTheirSource) {
  const fs::path dir = test::temp_dir("cache-identity");
  const fs::path cache = dir / "cache";
  write_file(dir / "a.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  write_file(dir / "b.obj", "v 0 0 0\nv 2 0 0\nv 0 2 0\nf 1 2 3\n");
  const Scene a = load_scene((dir / "a.obj").string(), cache);
  const Scene b = load_scene((dir / "b.obj").string(), cache);
  std::vector<fs::path> entries;
  for (const auto& e : fs::directory_iterator(cache)) entries.push_back(e.path());
  ASSERT_EQ(entries.size(), 2u);
  SceneSource src;
  const Scene ea = read_scene_binary(entries[0], &src);
  EXPECT_NE(src.content_hash, 0u);
  EXPECT_EQ(src.bytes, fs::file_size(dir / "a.obj"));
  // Swap the two entries: each names the other's source, so both are rebuilt.
  const std::string e0 = test::read_file(entries[0]), e1 = test::read_file(entries[1]);
  write_file(entries[0], e1);
  write_file(entries[1], e0);
  EXPECT_EQ(test::triangles_hash(load_scene((dir / "a.obj").string(), cache).triangles), test::triangles_hash(a.triangles));
  EXPECT_EQ(test::triangles_hash(load_scene((dir / "b.obj").string(), cache).triangles), test::triangles_hash(b.triangles));
  // An entry written without a source (write_scene_binary's default) is not any file's.
  for (const fs::path& e : entries) write_scene_binary(make_procedural_scene("soup", 7), e);
  EXPECT_EQ(load_scene((dir / "a.obj").string(), cache).triangles.size(), 1u);
  // Same size, same mtime, other bytes: the content hash tells.
  const auto mtime = fs::last_write_time(dir / "a.obj");
  write_file(dir / "a.obj", "v 0 0 0\nv 3 0 0\nv 0 3 0\nf 1 2 3\n");
  fs::last_write_time(dir / "a.obj", mtime);
  const Scene a2 = load_scene((dir / "a.obj").string(), cache);
  EXPECT_EQ(a2.triangles[0].v1.x, 3.0f);
  EXPECT_EQ(load_scene((dir / "a.obj").string(), cache).triangles[0].v1.x, 3.0f);
}

}  // namespace
}  // namespace raycode
