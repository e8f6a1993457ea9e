// File scenes: the strict checks of format_checks.hpp on the file's bytes, then assimp on those
// same bytes, with gzip handled here (zlib) so that every format can also come compressed:
// x.obj.gz is inflated into memory (at most $RAYCODE_MAX_INFLATED_BYTES) and handed to assimp
// with the inner extension ("obj") as the format hint.
#include <zlib.h>

#include <algorithm>
#include <assimp/DefaultIOSystem.h>
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <fmt/format.h>
#include <fstream>
#include <optional>
#include <string_view>
#include <system_error>

#include "raycode/core/error.hpp"
#include "raycode/file_io.hpp"
#include "scene_detail.hpp"
#include "scene/format_checks.hpp"
#include "scene/ply_check.hpp"

namespace raycode::detail {

std::string one_line(std::string s) {
  for (char& c : s)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = ' ';
  if (s.size() > 240) s = s.substr(0, 240) + "...";
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s.empty() ? std::string("unknown error") : s;
}

namespace {

namespace fs = std::filesystem;

// Lower-case extension without the dot ("obj"), "" when none.
std::string extension_of(const fs::path& p) {
  std::string e = p.extension().string();
  if (!e.empty() && e[0] == '.') e.erase(0, 1);
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return e;
}

// zlib's message without the file name it puts in front.
std::string gz_message(gzFile f, const std::string& name, int* code) {
  std::string m = one_line(gzerror(f, code));
  if (m.rfind(name + ": ", 0) == 0) m.erase(0, name.size() + 2);
  return m;
}

std::vector<char> read_gzip(const fs::path& path, uint64_t max_bytes) {
  const std::string name = path.string();
  gzFile f = gzopen(name.c_str(), "rb");
  if (!f) throw Error(fmt::format("{}: cannot open: {}", name, std::strerror(errno)));
  std::vector<char> out;
  const size_t chunk = size_t(1) << 22;
  for (;;) {
    const size_t at = out.size();
    if (at > max_bytes) {
      gzclose_r(f);
      throw Error(fmt::format("{}: inflates to more than {} bytes ($RAYCODE_MAX_INFLATED_BYTES)", name, max_bytes));
    }
    // One byte past the limit is read, so that a stream of exactly the limit is accepted.
    const size_t want = size_t(std::min<uint64_t>(chunk, max_bytes + 1 - at));
    // Doubling, but never past the limit: the buffer holds at most max_bytes + 1.
    if (at + want > out.capacity())
      out.reserve(size_t(std::min<uint64_t>(std::max<uint64_t>(2 * out.capacity(), at + want), max_bytes + 1)));
    out.resize(at + want);
    const int n = gzread(f, out.data() + at, unsigned(want));
    if (n < 0) {
      int code = 0;
      const std::string msg = gz_message(f, name, &code);
      gzclose_r(f);
      // zlib says "unexpected end of file" for a cut-off stream, "incorrect data check" for
      // a CRC mismatch, "invalid ..." for corrupted deflate data.
      throw Error(fmt::format("{}: truncated or corrupted gzip data ({})", name, msg));
    }
    out.resize(at + size_t(n));
    if (n == 0) break;
  }
  // gzread copies a file that is not gzip at all through unchanged ("transparent" mode).
  const bool direct = gzdirect(f) != 0;
  int code = Z_OK;
  const std::string msg = gz_message(f, name, &code);
  const int rc = gzclose_r(f);
  if (code != Z_OK) throw Error(fmt::format("{}: truncated or corrupted gzip data ({})", name, msg));
  if (direct) throw Error(fmt::format("{}: not gzip data despite the .gz name", name));
  if (rc != Z_OK)
    throw Error(fmt::format("{}: truncated or corrupted gzip data ({})", name,
                            rc == Z_BUF_ERROR ? "unexpected end of file" : "zlib error " + std::to_string(rc)));
  if (out.empty()) throw Error(fmt::format("{}: empty file (nothing inside the gzip stream)", name));
  return out;
}

// assimp opens the files a scene refers to (OBJ mtllib, glTF buffer uris, ...) by name; a FIFO
// or device there would block the import or never end. This IO system refuses every file that
// is not regular and remembers the first, so the load fails naming it.
class RegularFilesOnly : public Assimp::DefaultIOSystem {
 public:
  bool Exists(const char* file) const override { return allowed(file) && DefaultIOSystem::Exists(file); }
  Assimp::IOStream* Open(const char* file, const char* mode) override {
    return allowed(file) ? DefaultIOSystem::Open(file, mode) : nullptr;
  }
  const std::string& refused() const { return refused_; }

 private:
  bool allowed(const char* file) const {
    std::error_code ec;
    const fs::file_status st = fs::status(file, ec);
    if (!fs::exists(st) || fs::is_regular_file(st)) return true;  // missing: assimp says so
    if (refused_.empty()) refused_ = file;
    return false;
  }
  mutable std::string refused_;
};

bool is_identity(const aiMatrix4x4& m) {
  const float id[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  const float* p = &m.a1;
  for (int i = 0; i < 16; ++i)
    if (p[i] != id[i]) return false;
  return true;
}

struct Walker {
  const aiScene* scene;
  const std::string& name;
  std::vector<Triangle>& out;

  void node(const aiNode* nd, const aiMatrix4x4& parent, int depth) {
    if (depth > 1000) throw Error(fmt::format("{}: node hierarchy too deep", name));
    const aiMatrix4x4 xf = parent * nd->mTransformation;
    const bool identity = is_identity(xf);
    for (unsigned k = 0; k < nd->mNumMeshes; ++k) {
      const unsigned mi = nd->mMeshes[k];
      if (mi >= scene->mNumMeshes) throw Error(fmt::format("{}: node refers to a missing mesh", name));
      mesh(scene->mMeshes[mi], xf, identity);
    }
    for (unsigned c = 0; c < nd->mNumChildren; ++c) node(nd->mChildren[c], xf, depth + 1);
  }

  void mesh(const aiMesh* m, const aiMatrix4x4& xf, bool identity) {
    if (!m->mVertices) return;
    // Identity transforms are skipped so that vertices keep their exact bits (-0 included).
    auto vert = [&](unsigned i) {
      if (i >= m->mNumVertices) throw Error(fmt::format("{}: face index {} out of range", name, i));
      const aiVector3D v = identity ? m->mVertices[i] : xf * m->mVertices[i];
      return Vec3f{v.x, v.y, v.z};
    };
    for (unsigned f = 0; f < m->mNumFaces; ++f) {
      const aiFace& face = m->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines are dropped
      out.push_back({vert(face.mIndices[0]), vert(face.mIndices[1]), vert(face.mIndices[2])});
    }
  }
};

// Triangulate only: no vertex joining or mesh splitting/sorting, so faces keep file order.
constexpr unsigned kPostProcess = aiProcess_Triangulate;

void validate_raw(const aiScene* scene, const std::string& name) {
  if (scene->mNumMeshes && !scene->mMeshes) throw Error(fmt::format("{}: broken mesh list", name));
  for (unsigned mi = 0; mi < scene->mNumMeshes; ++mi) {
    const aiMesh* m = scene->mMeshes[mi];
    if (!m) throw Error(fmt::format("{}: broken mesh list", name));
    if ((m->mNumVertices && !m->mVertices) || (m->mNumFaces && !m->mFaces))
      throw Error(fmt::format("{}: mesh {} has no vertex or face data (truncated file?)", name, mi));
    bool polygons = false, all_triangles = true;
    for (unsigned f = 0; f < m->mNumFaces; ++f) {
      const aiFace& face = m->mFaces[f];
      polygons = polygons || face.mNumIndices > 3;
      all_triangles = all_triangles && face.mNumIndices == 3;
      if (face.mNumIndices && !face.mIndices)
        throw Error(fmt::format("{}: face {} has no indices (truncated file?)", name, f));
      for (unsigned k = 0; k < face.mNumIndices; ++k)
        if (face.mIndices[k] >= m->mNumVertices)
          throw Error(fmt::format("{}: face {} refers to vertex {} of {} (truncated or corrupted file?)", name, f,
                                  face.mIndices[k], m->mNumVertices));
    }
    // aiProcess_Triangulate aborts (an assertion) on a mesh that claims polygons and has none, as
    // a binary PLY whose last face is cut short can give.
    const bool claims =
        (m->mPrimitiveTypes & aiPrimitiveType_POLYGON) || (!m->mPrimitiveTypes && !all_triangles);
    if (claims && !polygons)
      throw Error(fmt::format(
          "{}: mesh {} claims polygons it does not have (truncated or corrupted file?)", name, mi));
  }
}

// The whole file, read once: the checks and assimp see the same bytes.
std::vector<char> read_whole(const fs::path& path, uint64_t size) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(fmt::format("{}: cannot read: {}", path.string(), std::strerror(errno)));
  std::vector<char> bytes(static_cast<size_t>(size));
  in.read(bytes.data(), std::streamsize(bytes.size()));
  bytes.resize(size_t(in.gcount()));
  return bytes;
}

// The check of format_checks.hpp for ext on the file's bytes.
void check_bytes(const std::string& name, const std::vector<char>& bytes, const std::string& ext,
                 const fs::path& dir, const LoadLimits& limits) {
  if (bytes.empty()) throw Error(fmt::format("{}: empty file", name));
  if (ext == "obj") check_obj(name, bytes.data(), bytes.size(), limits);
  else if (ext == "stl") check_stl(name, bytes.data(), bytes.size(), limits);
  else if (ext == "gltf" || ext == "glb") check_gltf(name, bytes.data(), bytes.size(), ext == "glb", dir, limits);
  else if (const auto ply = check_ply_header(name, bytes.data(), bytes.size(), bytes.size(), ext))
    check_ply_body(name, bytes.data(), bytes.size(), *ply, limits);
}

}  // namespace

Scene load_file_mesh(const fs::path& path) {
  const std::string name = path.string();
  const uint64_t size = check_input_file(path);
  if (size == 0) throw Error(fmt::format("{}: empty file", name));

  const bool gz = extension_of(path) == "gz";
  const std::string ext = extension_of(gz ? path.stem() : path);
  if (ext.empty())
    throw Error(fmt::format("{}: no file extension to tell the format (.obj, .ply, .gltf, ...)", name));
  const bool checked = check_format_allowed(name, ext);
  const LoadLimits limits = load_limits();

  Assimp::Importer importer;  // no DefaultLogger is created, so assimp stays silent
  importer.SetPropertyBool(AI_CONFIG_IMPORT_NO_SKELETON_MESHES, true);
  auto* io = new RegularFilesOnly;  // owned by the importer
  importer.SetIOHandler(io);
  auto check_refused = [&] {
    if (!io->refused().empty())
      throw Error(fmt::format("{}: refers to {}, which is not a regular file", name, io->refused()));
  };
  const unsigned flags = 0;  // post-processing comes after validate_raw()
  const aiScene* scene = nullptr;
  if (gz || (checked && ext != "gltf" && ext != "obj")) {
    const std::vector<char> bytes = gz ? read_gzip(path, limits.max_inflated) : read_whole(path, size);
    if (checked) check_bytes(name, bytes, ext, path.parent_path(), limits);
    scene = importer.ReadFileFromMemory(bytes.data(), bytes.size(), flags, ext.c_str());
  } else {
    // A .gltf names its buffers and an .obj its material libraries relative to its own folder, so
    // assimp opens these by name (and, like the files they name, they must not change meanwhile).
    if (checked) check_bytes(name, read_whole(path, size), ext, path.parent_path(), limits);
    scene = importer.ReadFile(name, flags);
  }
  check_refused();
  if (!scene) throw Error(fmt::format("{}: cannot parse as .{}: {}", name, ext, one_line(importer.GetErrorString())));
  // Importers can hand back broken meshes from broken files (a cut-off binary PLY gives
  // out-of-range indices that crash aiProcess_Triangulate), so the raw import is checked
  // before any post-processing runs.
  validate_raw(scene, name);
  scene = importer.ApplyPostProcessing(kPostProcess);
  if (!scene) throw Error(fmt::format("{}: cannot parse as .{}: {}", name, ext, one_line(importer.GetErrorString())));
  Scene out;
  out.name = name;
  if (scene->mRootNode) Walker{scene, name, out.triangles}.node(scene->mRootNode, aiMatrix4x4(), 0);
  if (out.triangles.empty()) throw Error(fmt::format("no triangles in {}", name));
  // The indexed mesh: assimp gives an OBJ's shared vertices once per face corner, a PLY's or a
  // glTF's once per mesh, so corners are joined where bit-identical (the file's own sharing,
  // across meshes too); a vertex no face uses is not kept.
  index_scene(out);
  return out;
}

}  // namespace raycode::detail
