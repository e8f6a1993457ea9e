#pragma once
// Shared by the libFuzzer harnesses of fuzz/: a scratch folder for the readers that take a path,
// and the one way a harness reports a broken invariant (an abort, which libFuzzer counts as a
// crash and saves the input of).
#include <fmt/format.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <string_view>

#include "raycode/file_io.hpp"

namespace raycode::fuzz {

inline std::string_view as_text(const uint8_t* data, size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// A folder of this process's own, removed at exit: in /dev/shm where there is one (a file per
// input on a disk-backed /tmp costs milliseconds, far more than the parsing), else in $TMPDIR.
inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    std::error_code ec;
    const std::filesystem::path base =
        std::filesystem::is_directory("/dev/shm", ec) && access("/dev/shm", W_OK) == 0
            ? std::filesystem::path("/dev/shm")
            : std::filesystem::temp_directory_path();
    std::filesystem::path d = base / fmt::format("raycode-fuzz-{}", getpid());
    std::filesystem::create_directories(d);
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(scratch_dir(), ec);
    });
    return d;
  }();
  return dir;
}

// The bytes as the file `name` in the scratch folder (replaced whole each time).
inline std::filesystem::path scratch_file(const std::string& name, std::string_view bytes) {
  const std::filesystem::path p = scratch_dir() / name;
  write_file_atomic(p, {bytes});
  return p;
}

[[noreturn]] inline void fail(const std::string& why) {
  std::fprintf(stderr, "fuzz invariant broken: %s\n", why.c_str());
  std::abort();
}

}  // namespace raycode::fuzz
