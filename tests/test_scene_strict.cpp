// Scene files are read in one way or refused (issue 20, class 2): what assimp would repair, drop
// or remap in silence is one clear error, and the formats raycode cannot check are refused by
// name unless $RAYCODE_ALLOW_FORMATS lets them through.
#include <cmath>
#include <cstring>

#include "scene_files.hpp"
#include "support.hpp"

namespace raycode {
namespace {

namespace fs = std::filesystem;
using test::expect_error;
using test::write_file;

const std::string kTri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";

struct Files {
  fs::path dir;
  explicit Files(const std::string& name) : dir(test::temp_dir(name)) {}
  std::function<void()> load(const std::string& f, const std::string& bytes) const {
    write_file(dir / f, bytes);
    const std::string p = (dir / f).string();
    return [p] { load_scene(p); };
  }
  Scene ok(const std::string& f, const std::string& bytes) const {
    write_file(dir / f, bytes);
    return load_scene((dir / f).string());
  }
};

TEST(SceneStrict, ObjByteOrderMarkIsRefusedNotDroppedWithItsLine) {
  const Files f("strict-bom");
  // assimp dropped the first line with the BOM, so "f 1 2 3" named other vertices.
  expect_error(f.load("bom.obj", "\xEF\xBB\xBFv 9 9 9\n" + kTri + "f 1 2 3\n"), {"bom.obj", "line 1", "byte-order mark"},
               "BOM");
  test::write_gzip(f.dir / "bom.obj.gz", "\xEF\xBB\xBF" + kTri + "f 1 2 3\n");
  expect_error([&] { load_scene((f.dir / "bom.obj.gz").string()); }, {"byte-order mark"}, "BOM, gzip");
}

TEST(SceneStrict, ObjNumbersAreWholeDecimals) {
  const Files f("strict-numbers");
  expect_error(f.load("hex.obj", "v 0x1p0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"), {"hex.obj", "line 1", "'0x1p0'", "decimal"},
               "hex float (assimp: 0)");
  expect_error(f.load("dots.obj", "v 0 0 0\nv 1.5.5 0 0\nv 0 1 0\nf 1 2 3\n"), {"line 2", "'1.5.5'"},
               "1.5.5 (assimp: 1.5)");
  expect_error(f.load("comma.obj", "v 0 0 0\nv 1,5 0 0\nv 0 1 0\nf 1 2 3\n"), {"'1,5'"}, "decimal comma");
  expect_error(f.load("nan.obj", "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"), {"'nan'"}, "nan");
  expect_error(f.load("e.obj", "v 1e 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"), {"'1e'"}, "exponent without digits");
  // What the grammar allows loads, bit for bit as strtof reads it.
  expect_error(f.load("point.obj", "v .5 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"), {"'.5'"}, "no digit before the point");
  const Scene s = f.ok("good.obj", "v -0 +0 0.5\nv 1.e1 2E-1 -3.25\nv 0 1 0\nf 1 2 3\n");
  ASSERT_EQ(s.triangles.size(), 1u);
  EXPECT_TRUE(std::signbit(s.triangles[0].v0.x));
  EXPECT_EQ(s.triangles[0].v0.z, 0.5f);
  EXPECT_EQ(s.triangles[0].v1.x, 10.0f);
  EXPECT_EQ(s.triangles[0].v1.z, -3.25f);
}

TEST(SceneStrict, ObjVerticesSayWhatIsWrong) {
  const Files f("strict-vertex");
  // assimp said "vertex index out of range" for this.
  expect_error(f.load("two.obj", "v 1 2\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"), {"two.obj", "line 1", "a vertex has 2 numbers"},
               "2-number vertex");
  expect_error(f.load("five.obj", "v 1 2 3 4 5\n" + kTri + "f 1 2 3\n"), {"5 numbers"}, "5-number vertex");
  expect_error(f.load("w.obj", "v 1 2 3 2\n" + kTri + "f 2 3 4\n"), {"weight"}, "w != 1");
  EXPECT_EQ(f.ok("rgb.obj", "v 0 0 0 1 0 0\nv 1 0 0 1 0 0\nv 0 1 0 1 0 0\nf 1 2 3\n").triangles.size(), 1u);
}

TEST(SceneStrict, ObjMalformedFacesAreErrorsNotDroppedFaces) {
  const Files f("strict-faces");
  for (const char* bad : {"f 1 2 3x", "f 1/ 2 3", "f 1//2/3 2 3", "f a b c", "f 1 2 3/1", "f 1/1/ 2 3", "f 1 2 +3"})
    expect_error(f.load("bad.obj", kTri + bad + "\n"), {"bad.obj", "line 4"}, bad);
  expect_error(f.load("short.obj", kTri + "f 1 2\n"), {"a face has 2 vertices"}, "two-vertex face");
  expect_error(f.load("zero.obj", kTri + "f 0 1 2\n"), {"index 0"}, "index 0");
  expect_error(f.load("oob.obj", kTri + "f 1 2 4\n"), {"line 4", "vertex index 4 out of range: 3 defined"}, "index 4 of 3");
  expect_error(f.load("neg.obj", kTri + "f -1 -2 -4\n"), {"vertex index -4 out of range"}, "index -4 of 3");
  expect_error(f.load("fwd.obj", "f 1 2 3\n" + kTri), {"line 1", "0 defined so far"}, "a face before its vertices");
  expect_error(f.load("vt.obj", kTri + "vt 0 0\nf 1/2 2/1 3/1\n"), {"texture coordinate index 2"}, "vt out of range");
  expect_error(f.load("vn.obj", kTri + "f 1//1 2//1 3//1\n"), {"normal index 1 out of range"}, "vn out of range");
  expect_error(f.load("hello.obj", "hello\n" + kTri + "f 1 2 3\n"), {"statement 'hello'"}, "unknown statement");
  expect_error(f.load("curv.obj", kTri + "curv 0 1 1 2\n"), {"statement 'curv'"}, "free-form geometry");
  expect_error(f.load("cont.obj", "v 0 0 \\\n0\n" + kTri + "f 1 2 3\n"), {"continuation"}, "line continuation");
  expect_error(f.load("nul.obj", kTri + "f 1 2 3\n" + std::string(1, '\0')), {"garbage"}, "NUL byte");
  // assimp ends a line at a lone carriage return: only "\r\n" (or "\r" at the end) is a line end.
  expect_error(f.load("cr.obj", kTri + "g a\rf 1 2 3\n"), {"line 4", "control byte 0x0d"}, "lone CR");
  EXPECT_EQ(f.ok("crlf.obj", kTri + "f 1 2 3\r").triangles.size(), 1u);
  expect_error(f.load("comment.obj", "# \x01\n" + kTri + "f 1 2 3\n"), {"line 1", "control byte 0x01"}, "control byte in a comment");
  // The forms the spec has, negative (relative) indices, comments, CRLF and names all load.
  const Scene s = f.ok("good.obj", "# c\r\nmtllib none.mtl\r\no a\r\ng b c\r\ns off\r\nusemtl m\r\n" + kTri +
                                       "vt 0 0\nvn 0 0 1\nf 1/1/1 2/1/1 3/1/1\nf -3//1 -2//1 -1//1\nf 1/1 2/1 3/1\n"
                                       "l 1 2\np 1\n\n  \t\n");
  EXPECT_EQ(s.triangles.size(), 3u);
}

TEST(SceneStrict, PlyDuplicatedOrListTypedCoordinatesAreErrors) {
  const Files f("strict-ply");
  const std::string tail = "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  expect_error(f.load("dup.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                 "property float z\nproperty float x\n" + tail + "0 0 0 5\n1 0 0 5\n0 1 0 5\n3 0 1 2\n"),
               {"dup.ply", "'vertex'", "property 'x' twice"}, "duplicated property (assimp: the last)");
  expect_error(f.load("list.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty list uchar float x\n"
                                  "property float y\nproperty float z\n" + tail + "1 0 0 0\n1 1 0 0\n1 0 1 0\n3 0 1 2\n"),
               {"list.ply", "'x' is a list"}, "list-typed coordinate (assimp: 0)");
  expect_error(f.load("noz.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n" + tail +
                                     "0 0\n1 0\n0 1\n3 0 1 2\n"),
               {"no property 'z'"}, "vertex without z (assimp: 0)");
}

TEST(SceneStrict, GltfStridesBuffersAndJsonAreChecked) {
  const Files f("strict-gltf");
  EXPECT_EQ(f.ok("ok.gltf", test::gltf_triangle()).triangles.size(), 1u);
  // A stride shorter than the 12-byte VEC3 read overlapping bytes.
  expect_error(f.load("stride.gltf", test::gltf_triangle(R"([{"buffer":0,"byteLength":36,"byteStride":4},)"
                                                         R"({"buffer":0,"byteOffset":36,"byteLength":6}])")),
               {"stride.gltf", "accessor 0", "byteStride 4, shorter than its element of 12 bytes"}, "short stride");
  expect_error(f.load("json.gltf", test::gltf_triangle().substr(0, 80)), {"json.gltf", "glTF JSON error"},
               "JSON error (assimp: No suitable reader found)");
  expect_error(f.load("view.gltf", test::gltf_triangle(R"([{"buffer":0,"byteLength":4000000000},{"buffer":0,"byteLength":6}])")),
               {"bufferView 0", "outside buffer 0"}, "view past its buffer");
  expect_error(f.load("count.gltf", test::gltf_triangle(R"([{"buffer":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":6}])",
                                                        "", 1000000000)),
               {"accessor 0", "do not fit"}, "accessor past its view");
  expect_error(f.load("v1.gltf", R"({"asset":{"version":"1.0"}})"), {"2.0"}, "glTF 1");
  expect_error(f.load("ext.gltf", test::gltf_triangle(R"([{"buffer":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":6}])",
                                                      R"(,"extensionsRequired":["KHR_draco_mesh_compression"])")),
               {"requires extensions"}, "required extension");
}

std::string glb(const std::string& json, const std::string& bin, uint32_t claimed_bin = 0) {
  std::string j = json;
  while (j.size() % 4) j += ' ';
  std::string b = bin;
  while (b.size() % 4) b += '\0';
  auto u32 = [](uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
  const uint32_t total = uint32_t(12 + 8 + j.size() + 8 + b.size());
  return "glTF" + u32(2) + u32(total) + u32(uint32_t(j.size())) + "JSON" + j + u32(claimed_bin ? claimed_bin : uint32_t(b.size())) +
         std::string("BIN\0", 4) + b;
}

TEST(SceneStrict, GlbSizesAreCheckedBeforeAnythingIsAllocated) {
  const Files f("strict-glb");
  const float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  const std::string bin(reinterpret_cast<const char*>(pos), sizeof pos);
  auto json = [](const std::string& buffer_len, const std::string& count) {
    return R"({"asset":{"version":"2.0"},"nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}],"scene":0,)"
           R"("meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],"buffers":[{"byteLength":)" + buffer_len +
           R"(}],"bufferViews":[{"buffer":0,"byteLength":36}],"accessors":[{"bufferView":0,"componentType":5126,"count":)" +
           count + R"(,"type":"VEC3"}]})";
  };
  EXPECT_EQ(f.ok("ok.glb", glb(json("36", "3"), bin)).triangles.size(), 1u);
  // The 864-byte GLB of the issue allocated 4.1 GB: a buffer claiming more than the file holds.
  expect_error(f.load("huge.glb", glb(json("4100000000", "3"), bin)), {"huge.glb", "buffer 0 claims 4100000000 bytes"},
               "buffer larger than the BIN chunk");
  expect_error(f.load("cut.glb", glb(json("36", "3"), bin).substr(0, 100)), {"cut.glb", "GLB header says"}, "cut GLB");
  expect_error(f.load("bin.glb", glb(json("36", "3"), bin, 4000)), {"BIN chunk is cut off"}, "BIN chunk longer than the file");
}

TEST(SceneStrict, StlIsExactlyBinaryOrAsciiByTheGrammar) {
  const Files f("strict-stl");
  const std::string ascii = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
                            "endloop\nendfacet\nendsolid t\n";
  EXPECT_EQ(f.ok("a.stl", ascii).triangles.size(), 1u);
  std::string b(80, ' ');
  const uint32_t n = 1;
  b.append(reinterpret_cast<const char*>(&n), 4);
  const float v[12] = {0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0};
  b.append(reinterpret_cast<const char*>(v), 48);
  b.append(2, '\0');
  EXPECT_EQ(f.ok("b.stl", b).triangles.size(), 1u);
  expect_error(f.load("short.stl", b.substr(0, 120)), {"short.stl", "neither binary STL"}, "cut binary STL");
  std::string hex = ascii;
  hex.replace(hex.find("vertex 1 0 0"), 12, "vertex 0x1 0 0");
  expect_error(f.load("hex.stl", hex), {"line 5", "'0x1'"}, "hex float in ASCII STL");
  std::string four = ascii;
  four.insert(four.find("endloop"), "vertex 1 1 0\n");
  expect_error(f.load("four.stl", four), {"expected 'endloop'"}, "four vertices");
}

TEST(SceneStrict, UncheckedFormatsAreRefusedByNameUnlessAllowed) {
  const Files f("strict-formats");
  // OFF, AC3D and ASE remapped out-of-range and negative indices to other vertices; NFF
  // tessellates and allocates what a few bytes ask for.
  const std::string off = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n";
  for (const char* name : {"m.off", "m.ac", "m.ase", "m.nff", "m.fbx", "m.3ds", "m.dae"})
    expect_error(f.load(name, off), {name, "is not a format raycode reads exactly", "RAYCODE_ALLOW_FORMATS="}, name);
  test::write_gzip(f.dir / "z.nff.gz", "tess 100000\ns 0 0 0 1\n");
  expect_error([&] { load_scene((f.dir / "z.nff.gz").string()); }, {".nff is not a format"}, "NFF in gzip");
  // Allowed by name: assimp reads it, unchecked (here its remapped index still loads).
  const test::ScopedEnv allow("RAYCODE_ALLOW_FORMATS", "ply,off");
  EXPECT_EQ(f.ok("ok.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n").triangles.size(), 1u);
  expect_error(f.load("still.ac", off), {"still.ac", "not a format"}, "not on the list");
}

}  // namespace
}  // namespace raycode
