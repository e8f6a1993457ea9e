#include "raycode/file_io.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <limits.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <optional>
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
  if (ec == std::errc::permission_denied)
    throw Error(fmt::format("{}: cannot open: {}", name, ec.message()));
  if (!fs::exists(st)) throw Error(fmt::format("{}: cannot open: no such file", name));
  if (ec) throw Error(fmt::format("{}: cannot open: {}", name, ec.message()));
  if (!fs::is_regular_file(st))
    throw Error(fmt::format("{}: cannot open: not a regular file", name));
  const uintmax_t size = fs::file_size(path, ec);
  if (ec) throw Error(fmt::format("{}: cannot read: {}", name, ec.message()));
  return uint64_t(size);
}

namespace {

// ---- the temporary files the signal handlers delete --------------------------------------
// Each slot holds a strdup'ed path or null. Whoever exchanges a path out of its slot owns it:
// release_temporary frees it, the handler unlinks it and never frees (the process is ending),
// so neither touches memory the other has let go. Lock-free atomics are async-signal-safe.
constexpr int kSlots = 1024;
std::atomic<char*> g_temporary[kSlots];

int register_temporary(const fs::path& p) {
  char* s = ::strdup(p.c_str());
  if (!s) return -1;
  for (int i = 0; i < kSlots; ++i) {
    char* expected = nullptr;
    if (g_temporary[i].compare_exchange_strong(expected, s)) return i;
  }
  std::free(s);  // more pending files than slots: this one is only removed by its destructor
  return -1;
}

void release_temporary(int slot) {
  if (slot < 0) return;
  std::free(g_temporary[slot].exchange(nullptr));
}

extern "C" void remove_temporaries_and_die(int sig) {
  for (auto& slot : g_temporary)
    if (char* p = slot.exchange(nullptr)) ::unlink(p);
  std::signal(sig, SIG_DFL);
  std::raise(sig);  // delivered once the handler returns: the default action, the right status
}

// ---- where an output goes -----------------------------------------------------------------
enum class TargetKind { Absent, Regular, Stream };
struct Target {
  fs::path path;  // symlinks followed; for a stream the path as named (the kernel follows it)
  TargetKind kind;
  mode_t mode = 0;  // a regular file's permissions, kept by the file that replaces it
};

[[noreturn]] void cannot_write(const fs::path& named, const std::string& why) {
  throw Error(fmt::format("{}: cannot write: {}", named.string(), why));
}

// Follows the symlinks of `named` to what they name; Error for what PendingFile must not write.
Target resolve_output(const fs::path& named) {
  if (named.empty()) cannot_write(named, "empty file name");
  struct stat st {};
  if (::stat(named.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode)) cannot_write(named, "is a folder");
    if (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode)) return {named, TargetKind::Stream};
    if (!S_ISREG(st.st_mode)) cannot_write(named, "not a regular file, character device or FIFO");
    std::error_code ec;
    fs::path real = fs::canonical(named, ec);
    if (ec) cannot_write(named, ec.message());
    return {real, TargetKind::Regular, mode_t(st.st_mode & 0777)};
  }
  if (errno == ELOOP) cannot_write(named, "symbolic link loop");
  if (errno != ENOENT) cannot_write(named, std::strerror(errno));
  // Absent, or a dangling link: the file is created where the last link points.
  fs::path p = named;
  for (int hops = 0;; ++hops) {
    if (::lstat(p.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) break;
    if (hops == 40) cannot_write(named, "symbolic link loop");
    std::error_code ec;
    const fs::path to = fs::read_symlink(p, ec);
    if (ec) cannot_write(named, ec.message());
    p = to.is_absolute() ? to : p.parent_path() / to;
  }
  return {p, TargetKind::Absent};
}

fs::path folder_of(const fs::path& p) {
  return p.parent_path().empty() ? fs::path(".") : p.parent_path();
}

// A regular or new target: its folder must take a temporary file and the rename.
void check_target_folder(const fs::path& named, const Target& t) {
  if (t.path.filename().string().size() > NAME_MAX)
    cannot_write(named, fmt::format("file name too long (more than {} bytes)", NAME_MAX));
  const fs::path dir = folder_of(t.path);
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) cannot_write(named, fmt::format("no folder {}", dir.string()));
  if (::access(dir.c_str(), W_OK | X_OK) != 0) cannot_write(named, std::strerror(errno));
}

struct Identity {
  dev_t dev;
  ino_t ino;
  std::string name;  // for a file not there yet, with its folder's dev and ino
  bool operator==(const Identity&) const = default;
};

std::optional<Identity> identity_of(const fs::path& p) {
  struct stat st {};
  if (::stat(p.c_str(), &st) == 0) return Identity{st.st_dev, st.st_ino, {}};
  const Target t = resolve_output(p);
  if (::stat(folder_of(t.path).c_str(), &st) != 0) return std::nullopt;
  return Identity{st.st_dev, st.st_ino, t.path.filename().string()};
}

bool is_stream(const fs::path& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0 && (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode));
}

// Writes all of `data` to fd; false with errno on failure.
bool write_all(int fd, std::string_view data) {
  while (!data.empty()) {
    const ssize_t n = ::write(fd, data.data(), data.size());
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      if (n == 0) errno = EIO;
      return false;
    }
    data.remove_prefix(size_t(n));
  }
  return true;
}

}  // namespace

void check_output_path(const fs::path& path) {
  const Target t = resolve_output(path);
  if (t.kind == TargetKind::Stream) {
    if (::access(path.c_str(), W_OK) != 0) cannot_write(path, std::strerror(errno));
    return;
  }
  check_target_folder(path, t);
}

void check_outputs(const std::vector<NamedFile>& outputs, const std::vector<NamedFile>& inputs) {
  std::vector<std::optional<Identity>> out_ids;
  for (const NamedFile& o : outputs) {
    if (o.path.empty()) throw Error(fmt::format("{}: the file name is empty", o.option));
    check_output_path(o.path);
    out_ids.push_back(identity_of(o.path));
  }
  for (size_t i = 0; i < outputs.size(); ++i) {
    if (!out_ids[i]) continue;
    for (const NamedFile& in : inputs) {
      struct stat st {};
      if (::stat(in.path.c_str(), &st) != 0) continue;
      if (*out_ids[i] == Identity{st.st_dev, st.st_ino, {}})
        throw Error(fmt::format("{} {} is the input {} {}: an output must not replace an input",
                                outputs[i].option, outputs[i].path.string(), in.option,
                                in.path.string()));
    }
    if (is_stream(outputs[i].path)) continue;
    for (size_t j = 0; j < i; ++j)
      if (out_ids[j] && *out_ids[j] == *out_ids[i])
        throw Error(fmt::format("{} {} and {} {} are the same file: give each output its own name",
                                outputs[j].option, outputs[j].path.string(), outputs[i].option,
                                outputs[i].path.string()));
  }
}

fs::path temporary_sibling(const fs::path& target) {
  static std::atomic<uint64_t> counter{0};
  const std::string suffix = fmt::format(".tmp-{}-{}", ::getpid(), counter++);
  std::string name = target.filename().string();
  if (name.size() + suffix.size() > NAME_MAX) name.resize(NAME_MAX - suffix.size());
  return target.parent_path() / (name + suffix);
}

void remove_temporary_files_on_signals() {
  struct sigaction sa {};
  sa.sa_handler = remove_temporaries_and_die;
  sigemptyset(&sa.sa_mask);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    sigaddset(&sa.sa_mask, sig);  // one handler at a time: a second signal waits for the first
  }
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) ::sigaction(sig, &sa, nullptr);
}

PendingFile::PendingFile(fs::path path, std::initializer_list<std::string_view> pieces)
    : path_(std::move(path)) {
  const Target t = resolve_output(path_);
  target_ = t.path;
  if (t.kind == TargetKind::Stream) {
    stream_ = true;
    for (std::string_view p : pieces) bytes_.append(p);
    return;
  }
  check_target_folder(path_, t);
  tmp_ = temporary_sibling(target_);
  slot_ = register_temporary(tmp_);  // before the file exists: a signal can come at any point
  const int fd = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) {
    const std::string why = std::strerror(errno);
    release_temporary(slot_);
    slot_ = -1;
    tmp_.clear();
    cannot_write(path_, why);
  }
  bool ok = t.kind != TargetKind::Regular || ::fchmod(fd, t.mode) == 0;
  for (std::string_view p : pieces) ok = ok && write_all(fd, p);
  const int err = ok ? 0 : errno;
  ok = (::close(fd) == 0) && ok;
  if (!ok) {
    const int e = err ? err : errno;
    ::unlink(tmp_.c_str());
    release_temporary(slot_);
    slot_ = -1;
    tmp_.clear();
    throw Error(fmt::format("{}: write failed: {}", path_.string(),
                            e ? std::strerror(e) : "unknown error"));
  }
}

PendingFile::PendingFile(PendingFile&& o) noexcept
    : path_(std::move(o.path_)),
      target_(std::move(o.target_)),
      tmp_(std::move(o.tmp_)),
      slot_(o.slot_),
      stream_(o.stream_),
      bytes_(std::move(o.bytes_)) {
  o.tmp_.clear();
  o.slot_ = -1;
  o.stream_ = false;
}

PendingFile::~PendingFile() {
  if (!tmp_.empty()) ::unlink(tmp_.c_str());
  release_temporary(slot_);
}

void PendingFile::commit() {
  if (stream_) {
    stream_ = false;
    const int fd = ::open(path_.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC);
    if (fd < 0) cannot_write(path_, std::strerror(errno));
    bool ok = write_all(fd, bytes_);
    const int err = ok ? 0 : errno;
    ok = (::close(fd) == 0) && ok;
    bytes_.clear();
    if (!ok)
      throw Error(
          fmt::format("{}: write failed: {}", path_.string(), std::strerror(err ? err : errno)));
    return;
  }
  if (tmp_.empty()) return;
  std::error_code ec;
  fs::rename(tmp_, target_, ec);
  if (ec)
    throw Error(fmt::format("{}: cannot rename into place: {}", path_.string(), ec.message()));
  tmp_.clear();
  release_temporary(slot_);
  slot_ = -1;
}

}  // namespace raycode
