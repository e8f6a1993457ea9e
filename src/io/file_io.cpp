#include "raycode/file_io.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <system_error>

#include "raycode/core/error.hpp"

namespace raycode {

namespace fs = std::filesystem;

uint64_t check_input_file(const fs::path& path) {
  const std::string name = path.string();
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec == std::errc::too_many_symbolic_link_levels)
    throw Error(fmt::format("{}: cannot open: symbolic link loop", name));
  if (ec == std::errc::permission_denied) throw Error(fmt::format("{}: cannot open: {}", name, ec.message()));
  if (!fs::exists(st)) throw Error(fmt::format("{}: cannot open: no such file", name));
  if (ec) throw Error(fmt::format("{}: cannot open: {}", name, ec.message()));
  if (!fs::is_regular_file(st)) throw Error(fmt::format("{}: cannot open: not a regular file", name));
  const uintmax_t size = fs::file_size(path, ec);
  if (ec) throw Error(fmt::format("{}: cannot read: {}", name, ec.message()));
  return uint64_t(size);
}

void check_output_path(const fs::path& path) {
  const std::string name = path.string();
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw Error(fmt::format("{}: cannot write: is a folder", name));
  const fs::path dir = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  if (!fs::is_directory(dir, ec)) throw Error(fmt::format("{}: cannot write: no folder {}", name, dir.string()));
  // The temporary file and the rename both need write access to the folder.
  if (::access(dir.c_str(), W_OK | X_OK) != 0)
    throw Error(fmt::format("{}: cannot write: {}", name, std::strerror(errno)));
}

PendingFile::PendingFile(fs::path path, std::initializer_list<std::string_view> pieces) : path_(std::move(path)) {
  static std::atomic<uint64_t> counter{0};
  tmp_ = path_;
  tmp_ += fmt::format(".tmp-{}-{}", ::getpid(), counter++);
  // stdio rather than a stream: fclose reports the errors of the last buffered write.
  std::FILE* f = std::fopen(tmp_.c_str(), "wb");
  if (!f) {
    const std::string why = std::strerror(errno);
    tmp_.clear();
    throw Error(fmt::format("{}: cannot write: {}", path_.string(), why));
  }
  bool ok = true;
  // An empty piece may have a null data(), which fwrite must not be given.
  for (std::string_view p : pieces)
    ok = ok && (p.empty() || std::fwrite(p.data(), 1, p.size(), f) == p.size());
  const int err = ok ? 0 : errno;
  ok = (std::fclose(f) == 0) && ok;
  if (!ok) {
    const int e = err ? err : errno;
    std::error_code ec;
    fs::remove(tmp_, ec);
    tmp_.clear();
    throw Error(fmt::format("{}: write failed: {}", path_.string(), e ? std::strerror(e) : "unknown error"));
  }
}

PendingFile::PendingFile(PendingFile&& o) noexcept : path_(std::move(o.path_)), tmp_(std::move(o.tmp_)) {
  o.tmp_.clear();
}

PendingFile::~PendingFile() {
  if (tmp_.empty()) return;
  std::error_code ec;
  fs::remove(tmp_, ec);
}

void PendingFile::commit() {
  if (tmp_.empty()) return;
  std::error_code ec;
  fs::rename(tmp_, path_, ec);
  if (ec) throw Error(fmt::format("{}: cannot rename into place: {}", path_.string(), ec.message()));
  tmp_.clear();
}

}  // namespace raycode
