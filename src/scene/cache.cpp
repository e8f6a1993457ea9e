// raycode's binary scene format: the load cache of file scenes and the bytes of a pickled
// Scene.
//
// Layout (little endian, 80-byte header, then the payload):
//   0  char[8]  magic "RCSCENE1"
//   8  uint32   version (kVersion)
//  12  uint32   bytes per triangle (36: nine floats v0 v1 v2)
//  16  uint64   triangle count n
//  24  uint64   checksum of the payload: fnv1a64() below
//  32  uint64   source: size in bytes    } SceneSource: the file the triangles were read from,
//  40  int64    source: mtime (ns)       } all zero for a scene of no file; load_scene uses an
//  48  uint64   source: content hash     } entry only when all four match the file as it is
//  56  uint64   source: path hash        } now, so a swapped or stale entry is rebuilt
//  64  uint64   vertex count V (0 unless indexed)
//  72  uint32   flags: 1 = indexed (Scene::indexed())
//  76  uint32   name bytes
//  80  indexed: V × 12 bytes of vertices (three floats), then n × 12 of faces (three uint32);
//      else n × 36 bytes of triangles, exactly as raycode::Triangle in memory;
//      then the name.
// An indexed scene's triangles are vertices[faces], made on reading: the mesh is stored once.
// Reading checks magic, version, the size against the counts, the checksum and every face
// index, so truncated or corrupted bytes are an Error, never a wrong scene. Writing a file goes
// to a temporary file in the same folder and is renamed into place, so readers never see a
// half-written file.
#include <fmt/format.h>

#include <bit>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <vector>

#include "raycode/core/error.hpp"
#include "raycode/file_io.hpp"
#include "scene_detail.hpp"

namespace raycode {
namespace {

namespace fs = std::filesystem;
static_assert(std::endian::native == std::endian::little, "the cache format is little endian");

constexpr char kMagic[8] = {'R', 'C', 'S', 'C', 'E', 'N', 'E', '1'};
constexpr uint32_t kVersion = 3;
constexpr uint32_t kIndexed = 1;

struct Header {
  char magic[8];
  uint32_t version;
  uint32_t triangle_bytes;
  uint64_t count;
  uint64_t checksum;
  SceneSource source;
  uint64_t vertex_count;
  uint32_t flags;
  uint32_t name_bytes;
};
static_assert(sizeof(SceneSource) == 32 && sizeof(Header) == 80);
static_assert(sizeof(Vec3f) == 12 && sizeof(Face) == 12 && sizeof(Triangle) == 36);

template <class T>
std::string_view bytes_of(const std::vector<T>& v) {
  return {reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T)};
}

}  // namespace

namespace detail {

uint64_t fnv1a64(const void* data, size_t bytes, uint64_t h) {
  // Word-wise FNV-1a: the same mixing as the byte-wise hash, eight times fewer multiplies,
  // so checking a cache of a million triangles costs a few milliseconds.
  constexpr uint64_t kPrime = 0x100000001b3ull;
  const unsigned char* p = static_cast<const unsigned char*>(data);
  size_t i = 0;
  for (; i + 8 <= bytes; i += 8) {
    uint64_t w;
    std::memcpy(&w, p + i, 8);
    h = (h ^ w) * kPrime;
  }
  for (; i < bytes; ++i) h = (h ^ p[i]) * kPrime;
  return h;
}

SceneSource source_of(const fs::path& source) {
  const std::string name = source.string();
  std::error_code ec;
  fs::path abs = fs::weakly_canonical(fs::absolute(source), ec);
  if (ec) abs = fs::absolute(source).lexically_normal();
  SceneSource id;
  const std::string s = abs.string();
  id.path_hash = fnv1a64(s.data(), s.size());
  id.mtime_ns = int64_t(fs::last_write_time(source, ec).time_since_epoch().count());
  if (ec) throw Error(fmt::format("{}: cannot stat: {}", name, ec.message()));
  // The content hash is of the bytes as stored (compressed for .gz): reading them costs a few
  // milliseconds per MB, a small part of what parsing them costs.
  std::ifstream in(source, std::ios::binary);
  if (!in) throw Error(fmt::format("{}: cannot open: {}", name, std::strerror(errno)));
  std::vector<char> buf(size_t(1) << 20);
  uint64_t h = 0xcbf29ce484222325ull, bytes = 0;
  while (in) {
    in.read(buf.data(), std::streamsize(buf.size()));
    const size_t n = size_t(in.gcount());
    // Chunks are whole 8-byte words except the last, so this equals one fnv1a64 over the file.
    h = fnv1a64(buf.data(), n, h);
    bytes += n;
  }
  if (in.bad()) throw Error(fmt::format("{}: read failed", name));
  id.bytes = bytes;
  id.content_hash = h;
  return id;
}

fs::path cache_file_for(const fs::path& source, const fs::path& cache_dir) {
  std::error_code ec;
  fs::path abs = fs::weakly_canonical(fs::absolute(source), ec);
  if (ec) abs = fs::absolute(source).lexically_normal();
  const uintmax_t size = fs::file_size(source, ec);
  const int64_t mtime = ec ? 0 : int64_t(fs::last_write_time(source, ec).time_since_epoch().count());
  const std::string s = abs.string();
  uint64_t h = fnv1a64(s.data(), s.size());
  const uint64_t tail[3] = {uint64_t(size), uint64_t(mtime), kVersion};
  h = fnv1a64(tail, sizeof tail, h);
  return cache_dir / fmt::format("{:016x}.rcscene", h);
}

}  // namespace detail

namespace {
// memcpy into a vector's storage, which is null when the vector is empty (memcpy's arguments
// must not be, even for no bytes).
void copy_bytes(void* to, const char* from, size_t bytes) {
  if (bytes != 0) std::memcpy(to, from, bytes);
}
}  // namespace

std::string scene_to_bytes(const Scene& scene, const SceneSource& source) {
  Header h{};
  std::memcpy(h.magic, kMagic, 8);
  h.version = kVersion;
  h.triangle_bytes = sizeof(Triangle);
  h.count = scene.triangles.size();
  h.source = source;
  // One encoding per scene: an empty scene is a soup of no triangles.
  const bool indexed = scene.indexed() && !scene.faces.empty();
  h.flags = indexed ? kIndexed : 0;
  h.vertex_count = indexed ? scene.vertices.size() : 0;
  if (scene.name.size() > UINT32_MAX) throw Error("scene name too long to store");
  h.name_bytes = uint32_t(scene.name.size());
  std::string out(reinterpret_cast<const char*>(&h), sizeof h);
  if (indexed) {
    out += bytes_of(scene.vertices);
    out += bytes_of(scene.faces);
  } else {
    out += bytes_of(scene.triangles);
  }
  out += scene.name;
  const uint64_t checksum = detail::fnv1a64(out.data() + sizeof h, out.size() - sizeof h);
  std::memcpy(out.data() + offsetof(Header, checksum), &checksum, sizeof checksum);
  return out;
}

Scene scene_from_bytes(std::string_view bytes, SceneSource* source) {
  Header h{};
  if (bytes.size() < sizeof h) throw Error("truncated scene data (no complete header)");
  std::memcpy(&h, bytes.data(), sizeof h);
  if (std::memcmp(h.magic, kMagic, 8) != 0) throw Error("not raycode scene data (bad magic)");
  if (h.version != kVersion || h.triangle_bytes != sizeof(Triangle))
    throw Error(fmt::format("unsupported scene data version {} (this raycode reads {})", h.version,
                            kVersion));
  const bool indexed = h.flags == kIndexed;
  if (h.flags & ~kIndexed) throw Error(fmt::format("scene data: unknown flags {:#x}", h.flags));
  if (indexed && h.count == 0) throw Error("scene data: an indexed mesh of no faces");
  // Each count is bounded by the bytes there are before any product is formed, so no
  // multiplication overflows.
  const uint64_t payload = bytes.size() - sizeof h;
  const uint64_t per_face = indexed ? sizeof(Face) : sizeof(Triangle);
  if (h.vertex_count > payload / sizeof(Vec3f) || h.count > payload / per_face ||
      (!indexed && h.vertex_count != 0) ||
      payload != h.vertex_count * sizeof(Vec3f) + h.count * per_face + h.name_bytes)
    throw Error(fmt::format(
        "truncated or oversized scene data ({} triangles, {} vertices and a {}-byte name need "
        "{} bytes, found {})",
        h.count, h.vertex_count, h.name_bytes,
        h.vertex_count * sizeof(Vec3f) + h.count * per_face + h.name_bytes, payload));
  const char* p = bytes.data() + sizeof h;
  if (detail::fnv1a64(p, size_t(payload)) != h.checksum)
    throw Error("corrupted scene data (checksum mismatch)");
  Scene s;
  const size_t n = size_t(h.count);
  if (indexed) {
    s.vertices.resize(size_t(h.vertex_count));
    copy_bytes(s.vertices.data(), p, s.vertices.size() * sizeof(Vec3f));
    p += s.vertices.size() * sizeof(Vec3f);
    s.faces.resize(n);
    copy_bytes(s.faces.data(), p, n * sizeof(Face));
    p += n * sizeof(Face);
    s.triangles.resize(n);
    for (size_t i = 0; i < n; ++i) {
      const Face& f = s.faces[i];
      if (f[0] >= h.vertex_count || f[1] >= h.vertex_count || f[2] >= h.vertex_count)
        throw Error(fmt::format("corrupted scene data (face {} indexes past {} vertices)", i,
                                h.vertex_count));
      s.triangles[i] = {s.vertices[f[0]], s.vertices[f[1]], s.vertices[f[2]]};
    }
  } else {
    s.triangles.resize(n);
    copy_bytes(s.triangles.data(), p, n * sizeof(Triangle));
    p += n * sizeof(Triangle);
  }
  s.name.assign(p, h.name_bytes);
  if (source) *source = h.source;
  return s;
}

void write_scene_binary(const Scene& scene, const fs::path& path, const SceneSource& source) {
  write_file_atomic(path, {std::string_view(scene_to_bytes(scene, source))});
}

Scene read_scene_binary(const fs::path& path, SceneSource* source) {
  const std::string name = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(fmt::format("{}: cannot open: {}", name, std::strerror(errno)));
  const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (in.bad()) throw Error(fmt::format("{}: read failed", name));
  try {
    return scene_from_bytes(bytes, source);  // named as stored (load_scene names it by its spec)
  } catch (const Error& e) {
    throw Error(fmt::format("{}: {}", name, e.what()));
  }
}

}  // namespace raycode
