#pragma once
// Host-only file helpers shared by the scene cache, the .npy files and the CLI's outputs.
#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <string_view>

namespace raycode {

// The size of an input file that must be a regular file (symlinks followed). Throws Error
// "FILE: cannot open: WHY", WHY one of "no such file", "symbolic link loop", "not a regular file" (a FIFO or a
// device would block or never end), or the system's reason.
uint64_t check_input_file(const std::filesystem::path& path);

// Throws Error unless a file at `path` could be created or replaced by write_file_atomic: its
// folder exists and is writable and `path` is not a folder. For checking outputs up front.
void check_output_path(const std::filesystem::path& path);

// A file written to a temporary name in the target's folder and renamed into place by commit(),
// so the target is either the old file or the complete new one, never a cut-off write. The
// temporary file is removed when the object dies uncommitted (an error after it was written).
class PendingFile {
 public:
  // Writes the pieces one after another; throws Error (and leaves nothing behind) on failure.
  PendingFile(std::filesystem::path path, std::initializer_list<std::string_view> pieces);
  PendingFile(PendingFile&& o) noexcept;
  PendingFile& operator=(PendingFile&&) = delete;
  PendingFile(const PendingFile&) = delete;
  ~PendingFile();
  void commit();

 private:
  std::filesystem::path path_, tmp_;
};

inline void write_file_atomic(const std::filesystem::path& path, std::initializer_list<std::string_view> pieces) {
  PendingFile(path, pieces).commit();
}

}  // namespace raycode
