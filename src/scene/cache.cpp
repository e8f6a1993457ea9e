// raycode's binary triangle file, used as the load cache of file scenes.
//
// Layout (little endian, 64-byte header, then the payload):
//   0  char[8]  magic "RCSCENE1"
//   8  uint32   version (kVersion)
//  12  uint32   bytes per triangle (36: nine floats v0 v1 v2)
//  16  uint64   triangle count n
//  24  uint64   checksum of the payload: fnv1a64() below
//  32  uint64   source: size in bytes    } SceneSource: the file the triangles were read from,
//  40  int64    source: mtime (ns)       } all zero for a scene of no file; load_scene uses an
//  48  uint64   source: content hash     } entry only when all four match the file as it is
//  56  uint64   source: path hash        } now, so a swapped or stale entry is rebuilt
//  64  n × 36 bytes of float triangles, exactly as raycode::Triangle in memory
// Reading checks magic, version, the file size against n and the checksum, so a truncated
// or corrupted file is an Error, never a wrong scene. Writing goes to a temporary file in the
// same folder and is renamed into place, so readers never see a half-written file.
#include <bit>
#include <cstdio>
#include <cstring>
#include <fmt/format.h>
#include <fstream>
#include <vector>

#include "raycode/core/error.hpp"
#include "raycode/file_io.hpp"
#include "scene_detail.hpp"

namespace raycode {
namespace {

namespace fs = std::filesystem;
static_assert(std::endian::native == std::endian::little, "the cache format is little endian");

constexpr char kMagic[8] = {'R', 'C', 'S', 'C', 'E', 'N', 'E', '1'};
constexpr uint32_t kVersion = 2;

struct Header {
  char magic[8];
  uint32_t version;
  uint32_t triangle_bytes;
  uint64_t count;
  uint64_t checksum;
  SceneSource source;
};
static_assert(sizeof(SceneSource) == 32 && sizeof(Header) == 64);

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

void write_scene_binary(const Scene& scene, const fs::path& path, const SceneSource& source) {
  Header h{};
  h.source = source;
  std::memcpy(h.magic, kMagic, 8);
  h.version = kVersion;
  h.triangle_bytes = sizeof(Triangle);
  h.count = scene.triangles.size();
  const size_t payload = scene.triangles.size() * sizeof(Triangle);
  h.checksum = detail::fnv1a64(scene.triangles.data(), payload);

  write_file_atomic(path, {std::string_view(reinterpret_cast<const char*>(&h), sizeof h),
                           std::string_view(reinterpret_cast<const char*>(scene.triangles.data()), payload)});
}

Scene read_scene_binary(const fs::path& path, SceneSource* source) {
  const std::string name = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(fmt::format("{}: cannot open: {}", name, std::strerror(errno)));
  in.seekg(0, std::ios::end);
  const uint64_t file_bytes = uint64_t(in.tellg());
  in.seekg(0);
  Header h{};
  if (file_bytes < sizeof h) throw Error(fmt::format("{}: truncated scene file (no complete header)", name));
  in.read(reinterpret_cast<char*>(&h), sizeof h);
  if (!in) throw Error(fmt::format("{}: cannot read the header", name));
  if (std::memcmp(h.magic, kMagic, 8) != 0) throw Error(fmt::format("{}: not a raycode scene file (bad magic)", name));
  if (h.version != kVersion || h.triangle_bytes != sizeof(Triangle))
    throw Error(fmt::format("{}: unsupported scene file version {}", name, h.version));
  const uint64_t payload = file_bytes - sizeof h;
  if (h.count > payload / sizeof(Triangle) || payload != h.count * sizeof(Triangle))
    throw Error(fmt::format("{}: truncated or oversized scene file ({} triangles need {} bytes, found {})", name,
                            h.count, h.count * sizeof(Triangle), payload));
  Scene s;
  s.name = name;
  s.triangles.resize(size_t(h.count));
  in.read(reinterpret_cast<char*>(s.triangles.data()), std::streamsize(payload));
  if (!in) throw Error(fmt::format("{}: read failed", name));
  if (detail::fnv1a64(s.triangles.data(), size_t(payload)) != h.checksum)
    throw Error(fmt::format("{}: corrupted scene file (checksum mismatch)", name));
  if (source) *source = h.source;
  return s;
}

}  // namespace raycode
