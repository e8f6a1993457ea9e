// The scene layer: file loaders (through assimp, gzip), bad-input errors and the binary cache.
// (Procedural and shared benchmark scenes: test_scene_procedural.cpp.)
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <zlib.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <functional>

#include "raycode/core/error.hpp"
#include "raycode/geom/watertight.hpp"
#include "raycode/scene.hpp"
#include "scene_files.hpp"
#include "support.hpp"

namespace raycode {
namespace {

namespace fs = std::filesystem;
using test::base64;
using test::expect_error;
using test::read_file;
using test::write_file;
using test::write_gzip;

uint64_t scene_hash(const Scene& s) { return test::triangles_hash(s.triangles); }


bool same_vertices(const Triangle& t, Vec3f a, Vec3f b, Vec3f c) { return t.v0 == a && t.v1 == b && t.v2 == c; }

bool is_one_of(Vec3f v, const std::vector<Vec3f>& set) {
  for (Vec3f s : set)
    if (v == s) return true;
  return false;
}

// A glTF 2.0 file with one triangle (0,0,0) (1,0,0) (0,1,0) in an embedded base64 buffer,
// under a node translated by (10, 20, 30).
std::string tiny_gltf() {
  const float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  const uint16_t idx[3] = {0, 1, 2};
  std::string buf(reinterpret_cast<const char*>(pos), sizeof pos);
  buf.append(reinterpret_cast<const char*>(idx), sizeof idx);
  buf.append(2, '\0');  // pad to 4 bytes
  return R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],
"nodes":[{"mesh":0,"translation":[10,20,30]}],
"meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1,"mode":4}]}],
"buffers":[{"byteLength":44,"uri":"data:application/octet-stream;base64,)" +
         base64(buf) + R"("}],
"bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":6}],
"accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},
{"bufferView":1,"componentType":5123,"count":3,"type":"SCALAR"}]})";
}

// ---- loaders ----------------------------------------------------------------------------

TEST(SceneFiles, ObjQuadTriangulatesInFileOrder) {
  const fs::path dir = test::temp_dir("scene-obj");
  write_file(dir / "a.obj",
             "# a triangle, a quad, a triangle\n"
             "v 0 0 0\nv 1 0 0\nv 0 1 0\n"
             "v 0 0 5\nv 2 0 5\nv 2 3 5\nv 0 3 5\n"
             "v 7 7 7\nv 8 7 7\nv 7 8 7\n"
             "f 1 2 3\nf 4 5 6 7\nf 8 9 10\n");
  const Scene s = load_scene((dir / "a.obj").string());
  EXPECT_EQ(s.name, (dir / "a.obj").string());
  ASSERT_EQ(s.triangles.size(), 4u);
  EXPECT_TRUE(same_vertices(s.triangles[0], {0, 0, 0}, {1, 0, 0}, {0, 1, 0}));
  EXPECT_TRUE(same_vertices(s.triangles[3], {7, 7, 7}, {8, 7, 7}, {7, 8, 7}));
  // The quad became triangles 1 and 2: made of its corners and covering its area (6).
  const std::vector<Vec3f> quad = {{0, 0, 5}, {2, 0, 5}, {2, 3, 5}, {0, 3, 5}};
  for (int i : {1, 2})
    for (Vec3f v : {s.triangles[i].v0, s.triangles[i].v1, s.triangles[i].v2}) EXPECT_TRUE(is_one_of(v, quad));
  EXPECT_FLOAT_EQ(s.triangles[1].area() + s.triangles[2].area(), 6.f);
  const Box3f b = s.bounds();
  EXPECT_TRUE(b.lo == Vec3f(0, 0, 0) && b.hi == Vec3f(8, 8, 7));
}

TEST(SceneFiles, ObjWithMissingMaterialLibraryLoads) {
  const fs::path dir = test::temp_dir("scene-mtl");
  write_file(dir / "m.obj", "mtllib nowhere.mtl\nusemtl stone\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  EXPECT_EQ(load_scene((dir / "m.obj").string()).triangles.size(), 1u);
  write_gzip(dir / "m.obj.gz", read_file(dir / "m.obj"));
  EXPECT_EQ(load_scene((dir / "m.obj.gz").string()).triangles.size(), 1u);
}

const char* kPlyHeader =
    "element vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
    "element face 2\nproperty list uchar int vertex_indices\nend_header\n";

void check_ply_scene(const Scene& s) {
  ASSERT_EQ(s.triangles.size(), 3u);  // a triangle, then a quad as two
  EXPECT_TRUE(same_vertices(s.triangles[0], {0, 0, 0}, {1.5f, 0, 0}, {0, 2, 0}));
  EXPECT_FLOAT_EQ(s.triangles[1].area() + s.triangles[2].area(), 3.f);
}

TEST(SceneFiles, PlyAscii) {
  const fs::path dir = test::temp_dir("scene-ply");
  write_file(dir / "a.ply", std::string("ply\nformat ascii 1.0\n") + kPlyHeader +
                                "0 0 0\n1.5 0 0\n0 2 0\n1.5 2 0\n3 0 1 2\n4 0 1 3 2\n");
  check_ply_scene(load_scene((dir / "a.ply").string()));
}

TEST(SceneFiles, PlyBinary) {
  const fs::path dir = test::temp_dir("scene-plyb");
  std::string s = std::string("ply\nformat binary_little_endian 1.0\n") + kPlyHeader;
  const float v[12] = {0, 0, 0, 1.5f, 0, 0, 0, 2, 0, 1.5f, 2, 0};
  s.append(reinterpret_cast<const char*>(v), sizeof v);
  auto face = [&](std::vector<int32_t> ids) {
    s += char(ids.size());
    s.append(reinterpret_cast<const char*>(ids.data()), ids.size() * 4);
  };
  face({0, 1, 2});
  face({0, 1, 3, 2});
  write_file(dir / "b.ply", s);
  check_ply_scene(load_scene((dir / "b.ply").string()));
  // The same file cut short is an error, not a smaller scene.
  write_file(dir / "cut.ply", s.substr(0, s.size() - 9));
  expect_error([&] { load_scene((dir / "cut.ply").string()); }, {"cut.ply"}, "truncated binary PLY");
}

TEST(SceneFiles, GltfEmbeddedBufferWithNodeTransform) {
  const fs::path dir = test::temp_dir("scene-gltf");
  write_file(dir / "t.gltf", tiny_gltf());
  write_gzip(dir / "t.gltf.gz", tiny_gltf());
  for (const char* f : {"t.gltf", "t.gltf.gz"}) {
    const Scene s = load_scene((dir / f).string());
    ASSERT_EQ(s.triangles.size(), 1u) << f;
    EXPECT_TRUE(same_vertices(s.triangles[0], {10, 20, 30}, {11, 20, 30}, {10, 21, 30})) << f;
  }
}

TEST(SceneFiles, GzipGivesTheSameTrianglesAsThePlainFile) {
  const fs::path dir = test::temp_dir("scene-gz");
  const std::string obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.25 0.5 2\nf 1 2 3 4\nf 1 2 5\n";
  write_file(dir / "q.obj", obj);
  write_gzip(dir / "q.obj.gz", obj);
  const Scene a = load_scene((dir / "q.obj").string()), b = load_scene((dir / "q.obj.gz").string());
  ASSERT_EQ(a.triangles.size(), 3u);
  EXPECT_EQ(scene_hash(a), scene_hash(b));
}

// ---- bad input ----------------------------------------------------------------------------

TEST(SceneErrors, BadFilesGiveOneLineErrorsNamingTheProblem) {
  const fs::path dir = test::temp_dir("scene-bad");
  auto load = [&](const std::string& f) { return [&dir, f] { load_scene((dir / f).string()); }; };
  expect_error(load("missing.obj"), {"missing.obj", "no such file"}, "missing");
  write_file(dir / "empty.obj", "");
  expect_error(load("empty.obj"), {"empty.obj", "empty"}, "empty");
  std::string junk;
  uint32_t x = 12345;
  for (int i = 0; i < 4096; ++i) junk += char((x = x * 1664525u + 1013904223u) >> 24);
  for (const char* f : {"junk.obj", "junk.ply", "junk.gltf", "junk.glb", "junk.fbx"}) {
    write_file(dir / f, junk);
    expect_error(load(f), {f}, std::string("garbage ") + f);
  }
  write_file(dir / "junk.obj", junk);
  expect_error(load("junk.obj"), {"garbage"}, "garbage obj");
  write_file(dir / "junk.ply", junk);
  expect_error(load("junk.ply"), {"junk.ply", "not a PLY file"}, "garbage ply");
  // A gzip stream cut short, and a ".gz" that is not gzip at all.
  std::string big;
  for (int i = 0; i < 2000; ++i) big += "v " + std::to_string(i) + " 1 2\n";
  write_gzip(dir / "whole.obj.gz", big);
  const std::string gz = read_file(dir / "whole.obj.gz");
  write_file(dir / "cut.obj.gz", gz.substr(0, gz.size() / 2));
  expect_error(load("cut.obj.gz"), {"cut.obj.gz", "truncated"}, "truncated gz");
  write_file(dir / "plain.obj.gz", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  expect_error(load("plain.obj.gz"), {"plain.obj.gz", "gzip"}, "not gzip");
  write_gzip(dir / "nothing.obj.gz", "");
  expect_error(load("nothing.obj.gz"), {"nothing.obj.gz", "empty"}, "empty gz");
  // Non-finite vertices: the first bad triangle is named.
  write_file(dir / "nan.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv nan 1 0\nf 1 2 3\nf 1 2 4\n");
  expect_error(load("nan.obj"), {"nan.obj", "line 4", "'nan' is not a decimal number"}, "NaN vertex");
  write_file(dir / "inf.obj", "v 0 0 0\nv 1 0 0\nv 0 inf 0\nf 1 2 3\n");
  expect_error(load("inf.obj"), {"inf.obj", "line 3", "'inf' is not a decimal number"}, "inf vertex");
  // Only points and lines: nothing to trace.
  write_file(dir / "lines.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\np 1\nl 1 2\nl 2 3 1\n");
  expect_error(load("lines.obj"), {"no triangles in", "lines.obj"}, "points and lines");
  write_file(dir / "text.obj", "hello\nthis is not a mesh\n");
  expect_error(load("text.obj"), {"text.obj", "line 1", "statement 'hello'"}, "text without geometry");
  write_file(dir / "oob.obj", "v 0 0 0\nv 1 0 0\nf 1 2 9\n");
  expect_error(load("oob.obj"), {"oob.obj"}, "face index out of range");
  fs::create_directories(dir / "folder.obj");
  expect_error(load("folder.obj"), {"folder.obj", "not a regular file"}, "a folder");
  expect_error([] { load_scene(""); }, {"empty scene"}, "empty spec");
}

TEST(SceneErrors, CheckSceneNamesTheFirstBadTriangle) {
  Scene s = make_procedural_scene("soup", 100);
  EXPECT_NO_THROW(check_scene(s));
  s.triangles[42].v1.y = INFINITY;
  s.triangles[57].v0.x = NAN;
  expect_error([&] { check_scene(s); }, {"triangle 42"}, "check_scene");
}

// ---- binary cache -------------------------------------------------------------------------

TEST(SceneCache, RoundTripIsBitExact) {
  const fs::path dir = test::temp_dir("scene-bin");
  Scene s = make_procedural_scene("soup", 1000);
  s.triangles[3].v0.x = -0.f;  // bits, not values, must survive
  write_scene_binary(s, dir / "s.rcscene");
  const Scene r = read_scene_binary(dir / "s.rcscene");
  ASSERT_EQ(r.triangles.size(), s.triangles.size());
  EXPECT_EQ(std::memcmp(r.triangles.data(), s.triangles.data(), s.triangles.size() * sizeof(Triangle)), 0);
  EXPECT_EQ(read_file(dir / "s.rcscene").substr(0, 8), "RCSCENE1");
  // An empty scene is a valid file too.
  write_scene_binary(Scene{}, dir / "e.rcscene");
  EXPECT_TRUE(read_scene_binary(dir / "e.rcscene").triangles.empty());
  // No temporary files are left behind.
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 2);
}

TEST(SceneCache, DamagedFilesAreRejected) {
  const fs::path dir = test::temp_dir("scene-bin-bad");
  write_scene_binary(make_procedural_scene("soup", 500), dir / "good.rcscene");
  const std::string good = read_file(dir / "good.rcscene");
  std::string flipped = good;
  flipped[good.size() / 2] ^= 0x10;
  write_file(dir / "flipped.rcscene", flipped);
  expect_error([&] { read_scene_binary(dir / "flipped.rcscene"); }, {"flipped.rcscene", "checksum"}, "corrupted");
  write_file(dir / "cut.rcscene", good.substr(0, good.size() - 36));
  expect_error([&] { read_scene_binary(dir / "cut.rcscene"); }, {"cut.rcscene", "truncated"}, "truncated");
  write_file(dir / "head.rcscene", good.substr(0, 20));
  expect_error([&] { read_scene_binary(dir / "head.rcscene"); }, {"truncated"}, "header only");
  std::string magic = good;
  magic[0] = 'X';
  write_file(dir / "magic.rcscene", magic);
  expect_error([&] { read_scene_binary(dir / "magic.rcscene"); }, {"magic"}, "bad magic");
  expect_error([&] { read_scene_binary(dir / "none.rcscene"); }, {"none.rcscene"}, "missing");
}

TEST(SceneCache, LoadSceneUsesAndRefreshesTheCache) {
  const fs::path dir = test::temp_dir("scene-cache");
  const fs::path cache = dir / "cache";
  const std::string obj = (dir / "m.obj").string();
  write_file(obj, "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n");
  const Scene a = load_scene(obj, cache);
  auto cache_files = [&] {
    std::vector<fs::path> v;
    for (const auto& e : fs::directory_iterator(cache)) v.push_back(e.path());
    return v;
  };
  ASSERT_EQ(cache_files().size(), 1u);
  const fs::path entry = cache_files()[0];
  EXPECT_EQ(read_scene_binary(entry).triangles.size(), 2u);
  // A cache hit gives the same triangles and name (the spec, not the cache file).
  const Scene b = load_scene(obj, cache);
  EXPECT_EQ(b.name, obj);
  EXPECT_EQ(scene_hash(a), scene_hash(b));
  // A valid entry of no source (or of another file) is not this file's: it is rebuilt, never
  // served (test_scene_limits.cpp swaps entries between files).
  write_scene_binary(make_procedural_scene("soup", 7), entry);
  EXPECT_EQ(load_scene(obj, cache).triangles.size(), 2u);
  // A damaged entry is rebuilt from the source.
  write_file(entry, "RCSCENE1 but nothing valid after it");
  EXPECT_EQ(scene_hash(load_scene(obj, cache)), scene_hash(a));
  EXPECT_NO_THROW(read_scene_binary(entry));
  // A changed source (another size) gets another key: never the stale triangles.
  write_file(obj, "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\n");
  EXPECT_EQ(load_scene(obj, cache).triangles.size(), 1u);
  EXPECT_EQ(cache_files().size(), 2u);
  // Errors are the loader's, cache or not.
  expect_error([&] { load_scene((dir / "gone.obj").string(), cache); }, {"gone.obj", "no such file"}, "missing");
}

TEST(SceneErrors, HostileFilesFailInsteadOfHanging) {
  const fs::path dir = test::temp_dir("scene-hostile");
  auto load = [&](const std::string& f) { return [&dir, f] { load_scene((dir / f).string()); }; };
  // assimp's PLY reader loops forever on a header without end_header.
  const std::string no_end = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                             "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                             "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  write_file(dir / "noend.ply", no_end);
  expect_error(load("noend.ply"), {"noend.ply", "end_header"}, "PLY without end_header");
  write_gzip(dir / "noend.ply.gz", no_end);
  expect_error(load("noend.ply.gz"), {"noend.ply.gz", "end_header"}, "gzipped PLY without end_header");
  write_file(dir / "noend_binary.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 3\n");
  expect_error(load("noend_binary.ply"), {"end_header"}, "binary PLY without end_header");
  // Referenced files that are FIFOs would block the import: refused like the scene itself.
  ASSERT_EQ(::mkfifo((dir / "fifo").c_str(), 0600), 0);
  write_file(dir / "m.obj", "mtllib fifo\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  expect_error(load("m.obj"), {"m.obj", "fifo", "not a regular file"}, "mtllib naming a FIFO");
  write_file(dir / "g.gltf",
             R"({"asset":{"version":"2.0"},"buffers":[{"uri":"fifo","byteLength":36}],)"
             R"("bufferViews":[{"buffer":0,"byteLength":36}],"accessors":[{"bufferView":0,"componentType":5126,)"
             R"("count":3,"type":"VEC3","max":[1,1,0],"min":[0,0,0]}],"meshes":[{"primitives":[{"attributes":)"
             R"({"POSITION":0}}]}],"nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}],"scene":0})");
  expect_error(load("g.gltf"), {"g.gltf", "fifo", "not a regular file"}, "glTF buffer uri naming a FIFO");
  // A missing material library is still only a missing material.
  write_file(dir / "nomtl.obj", "mtllib absent.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  EXPECT_EQ(load_scene((dir / "nomtl.obj").string()).triangles.size(), 1u);
  // A symlink loop is reported as one, not as a missing file.
  fs::create_symlink(dir / "loopb.obj", dir / "loopa.obj");
  fs::create_symlink(dir / "loopa.obj", dir / "loopb.obj");
  expect_error(load("loopa.obj"), {"loopa.obj", "symbolic link loop"}, "symlink loop");
  const fs::path cache = dir / "cache";
  expect_error([&] { load_scene((dir / "loopa.obj").string(), cache); }, {"symbolic link loop"}, "loop, cached");
}

// PLY headers are checked against the grammar before assimp sees them: it loops forever on some
// lines it does not know and sizes its arrays by the element counts.
TEST(SceneErrors, PlyHeadersFollowTheGrammar) {
  const fs::path dir = test::temp_dir("scene-ply-header");
  auto load = [&](const std::string& f) { return [&dir, f] { load_scene((dir / f).string()); }; };
  // fuzz_mesh_ply's input that hung assimp: "property" run into binary bytes.
  write_file(dir / "hang.ply",
             read_file(fs::path(RAYCODE_SOURCE_DIR) /
                       "fuzz/corpus/fuzz_mesh_ply/regress_timeout_garbage_property"));
  expect_error(load("hang.ply"),
               {"hang.ply", "malformed PLY header, line 6", "not a PLY header keyword"},
               "fuzzer's hanging header");
  const std::string body = "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  auto ply = [&](const std::string& lines) {
    return "ply\nformat ascii 1.0\n" + lines +
           "element face 1\nproperty list uchar int vertex_indices\nend_header\n" + body;
  };
  const std::string xyz = "property float x\nproperty float y\nproperty float z\n";
  write_file(dir / "type.ply",
             ply("element vertex 3\nproperty float x\nproperty real y\nproperty float z\n"));
  expect_error(load("type.ply"), {"type.ply", "line 5", "property TYPE NAME"},
               "unknown property type");
  write_file(dir / "count.ply", ply("element vertex 4000000000\n" + xyz));
  expect_error(load("count.ply"), {"count.ply", "line 3", "element count exceeds"},
               "element count past the file");
  write_file(dir / "word.ply", ply("element vertex 3\n" + xyz + "colour red\n"));
  expect_error(load("word.ply"), {"word.ply", "line 7", "not a PLY header keyword"},
               "unknown keyword");
  write_file(dir / "format.ply",
             "ply\nformat ascii\nelement vertex 3\n" + xyz + "end_header\n" + body);
  expect_error(load("format.ply"), {"format.ply", "line 2", "format"}, "format without version");
  // What the grammar allows still loads: comments (even naming end_header), obj_info, CRLF lines.
  std::string ok =
      "ply\r\nformat ascii 1.0\r\ncomment no end_header here\r\nobj_info x\r\nelement vertex "
      "3\r\n" +
      xyz + "element face 1\r\nproperty list uint8 int32 vertex_indices\r\nend_header\r\n" + body;
  write_file(dir / "ok.ply", ok);
  EXPECT_EQ(load_scene((dir / "ok.ply").string()).triangles.size(), 1u);
}

// fuzz_mesh_ply's input that aborted in aiProcess_Triangulate (an assimp assertion): a binary PLY
// whose last face, a quad, is cut short leaves a mesh that claims polygons it does not have.
TEST(SceneErrors, CutBinaryPlyFaceIsAnErrorNotAnAbort) {
  const fs::path dir = test::temp_dir("scene-ply-cut-face");
  write_file(dir / "cut.ply",
             read_file(fs::path(RAYCODE_SOURCE_DIR) /
                       "fuzz/corpus/fuzz_mesh_ply/regress_assert_triangulate_cut_face"));
  expect_error([&] { load_scene((dir / "cut.ply").string()); },
               {"cut.ply", "claims polygons it does not have"}, "cut quad");
}

// fuzz_mesh_ply's input that made assimp allocate 11 GB: an ASCII body shorter than its header
// declares, so that assimp read its last line again for the faces and took 9999999999 for a list
// count. The body is walked as the header declares it before assimp reads anything.
TEST(SceneErrors, PlyBodyMustHoldWhatTheHeaderDeclares) {
  const fs::path dir = test::temp_dir("scene-ply-body");
  auto load = [&](const std::string& f) { return [&dir, f] { load_scene((dir / f).string()); }; };
  write_file(dir / "oom.ply", read_file(fs::path(RAYCODE_SOURCE_DIR) /
                                        "fuzz/corpus/fuzz_mesh_ply/regress_ascii_list_count.ply"));
  write_gzip(dir / "oom.ply.gz", read_file(dir / "oom.ply"));
  for (const char* f : {"oom.ply", "oom.ply.gz"})
    expect_error(
        load(f),
        {f, "PLY element 'vertex' instance 0 of 8", "line 10", "'0J1'", "not a float value"}, f);

  const std::string head =
      "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const std::string ascii = "ply\nformat ascii 1.0\n" + head;
  const std::string verts = "0 0 0\n1 0 0\n0 1 0\n";
  // ASCII: the list count against what is left on its line, then the instances against the body.
  write_file(dir / "count.ply", ascii + verts + "9999999999 0 1 2\n" + std::string(64, ' ') + "\n");
  expect_error(load("count.ply"),
               {"count.ply", "element 'face' instance 0 of 1", "line 13", "'vertex_indices'",
                "counts 9999999999 items", "3 values left"},
               "ASCII list count past its line");
  write_file(dir / "cut.ply", ascii + "0 0 0\n1 0 0\n");
  expect_error(load("cut.ply"), {"cut.ply", "element 'vertex' instance 2 of 3", "truncated"},
               "ASCII body cut before the last vertex");
  write_file(dir / "nofaces.ply", ascii + verts);
  expect_error(load("nofaces.ply"), {"nofaces.ply", "element 'face' instance 0 of 1", "truncated"},
               "ASCII body without its face");
  write_file(dir / "short.ply", ascii + "0 0 0\n1 0\n0 1 0\n3 0 1 2\n");
  expect_error(load("short.ply"),
               {"short.ply", "element 'vertex' instance 1 of 3", "line 11", "fewer values"},
               "ASCII vertex with a value missing");
  write_file(dir / "long.ply", ascii + verts + "3 0 1 2 7\n");
  expect_error(load("long.ply"), {"long.ply", "element 'face' instance 0", "more values"},
               "ASCII face with a value too many");
  write_file(dir / "neg.ply",
             "ply\nformat ascii 1.0\n" + head.substr(0, head.find("element face")) +
                 "element face 1\nproperty list int int vertex_indices\nend_header\n" + verts +
                 "-1 0 1 2\n");
  expect_error(load("neg.ply"), {"neg.ply", "element 'face' instance 0", "negative count"},
               "negative ASCII list count");
  write_file(dir / "float.ply", ascii + verts + "3 0 1.0 2\n");
  expect_error(load("float.ply"), {"float.ply", "'1.0'", "not a int value"},
               "ASCII index that is not an integer");

  // Binary, both byte orders: a list count past the bytes left, and a body cut short.
  for (const char* order : {"binary_little_endian", "binary_big_endian"}) {
    const bool be = std::string(order) == "binary_big_endian";
    auto put32 = [&](std::string& s, uint32_t v) {
      for (int k = 0; k < 4; ++k) s += char(be ? v >> (24 - 8 * k) : v >> (8 * k));
    };
    std::string s = "ply\nformat " + std::string(order) + " 1.0\n" + head;
    for (const uint32_t bits : {0u, 0u, 0u, 0x3f800000u, 0u, 0u, 0u, 0x3f800000u, 0u})
      put32(s, bits);
    const size_t faces = s.size();
    s += char(3);
    for (const uint32_t id : {0u, 1u, 2u}) put32(s, id);
    write_file(dir / "ok.ply", s);
    EXPECT_EQ(load_scene((dir / "ok.ply").string()).triangles.size(), 1u) << order;
    std::string big = s;
    big[faces] = char(200);
    write_file(dir / "big.ply", big);
    expect_error(load("big.ply"),
                 {"big.ply", "element 'face' instance 0 of 1", "'vertex_indices'",
                  "counts 200 items of 4 bytes", "12 bytes left"},
                 std::string(order) + " list count past the file");
    write_file(dir / "cut.ply", s.substr(0, faces - 2));
    expect_error(load("cut.ply"), {"cut.ply", "element 'vertex' instance 2 of 3", "truncated"},
                 std::string(order) + " cut in a vertex");
    write_file(dir / "cutlist.ply", s.substr(0, s.size() - 1));
    expect_error(load("cutlist.ply"),
                 {"cutlist.ply", "element 'face' instance 0 of 1", "counts 3 items"},
                 std::string(order) + " cut in the face's list");
  }

  // A lone carriage return in a header line, where assimp ends the line (it hung on such a file).
  write_file(dir / "cr.ply",
             "ply\nformat ascii 1.0\ncomment a\relement vertex 9\n" + head + verts + "3 0 1 2\n");
  expect_error(load("cr.ply"), {"cr.ply", "line 3", "carriage return"}, "lone CR in the header");
  // assimp reads a "Ply" magic too (fuzz_mesh_ply: it hung on such a file), so it is checked.
  write_file(dir / "magic.ply", "Ply\nformat ascii 1.0\n" + head + "0 0 0\n");
  expect_error(load("magic.ply"), {"magic.ply", "line 1", "not 'ply'"}, "Ply magic");
  // assimp also takes any file with a "ply" token in its first 200 bytes for PLY (fuzz_mesh_ply:
  // it hung on regress_timeout_stray_magic), so a .ply file must start with the magic.
  write_file(dir / "stray.ply", std::string("\0?uply\nply\nformat ascii 1.0\n", 28) + head + "0 0 0\n");
  expect_error(load("stray.ply"), {"stray.ply", "not a PLY file"}, "stray magic");
  // assimp's header parser hangs on an empty header line (regress_timeout_empty_header_line).
  write_file(dir / "blank.ply", "ply\nformat ascii 1.0\ncomment x\n\nobj_info y\nend_header\n");
  expect_error(load("blank.ply"), {"blank.ply", "line 4", "an empty line"}, "empty header line");
  write_file(dir / "none.ply", "ply\nformat ascii 1.0\nend_header\n");
  expect_error(load("none.ply"), {"none.ply", "declares no element"}, "no element");
  // And what the walk allows still loads: CRLF lines, tabs, signs, exponents, a trailing blank
  // line.
  write_file(dir / "ok.ply", "ply\r\nformat ascii 1.0\r\n" + head +
                                 "0\t0 -0\r\n1e0 +0 0\r\n0 1.0 .0\r\n3 0 1 2\r\n\r\n");
  EXPECT_EQ(load_scene((dir / "ok.ply").string()).triangles.size(), 1u);
}

TEST(SceneCache, EmptyEntriesAndUnwritableCachesFallBackToTheFile) {
  const fs::path dir = test::temp_dir("scene-cache-hostile");
  const fs::path cache = dir / "cache";
  const std::string obj = (dir / "m.obj").string();
  write_file(obj, "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n");
  ASSERT_EQ(load_scene(obj, cache).triangles.size(), 2u);
  std::vector<fs::path> entries;
  for (const auto& e : fs::directory_iterator(cache)) entries.push_back(e.path());
  ASSERT_EQ(entries.size(), 1u);
  // A valid 80-byte entry with no triangles: a file scene never has none, so it is rebuilt.
  write_scene_binary(Scene{}, entries[0]);
  ASSERT_EQ(fs::file_size(entries[0]), 80u);
  EXPECT_EQ(load_scene(obj, cache).triangles.size(), 2u);
  EXPECT_EQ(read_scene_binary(entries[0]).triangles.size(), 2u);
  // A cache folder that cannot be made: the parsed scene, and a warning.
  write_file(dir / "plain", "x");
  testing::internal::CaptureStderr();
  Scene s;
  EXPECT_NO_THROW(s = load_scene(obj, dir / "plain" / "cache"));
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(s.triangles.size(), 2u);
  EXPECT_NE(err.find("raycode: warning: scene cache not written"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
}

}  // namespace
}  // namespace raycode
