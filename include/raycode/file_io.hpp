#pragma once
// Host-only file helpers shared by the scene cache, the .npy files and the CLI's outputs.
//
// Outputs (PendingFile, check_output_path) follow symbolic links to their target, so a link is
// never replaced and its target is what gets written. The target is then one of:
//  - a regular file, or none yet: written under a temporary name in the target's folder and
//    renamed over it, so it holds the old content or the complete new one, never a cut-off write;
//  - a character device or FIFO (/dev/null, /dev/stdout, a named pipe): written straight
//    through when committed, never replaced (a FIFO blocks until a reader opens it);
//  - anything else (a folder, a block device, a socket): refused.
#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

namespace raycode {

// The size of an input file that must be a regular file (symlinks followed). Throws Error
// "FILE: cannot open: WHY", WHY one of "no such file", "symbolic link loop", "not a regular file"
// (a FIFO or a device would block or never end), or the system's reason.
uint64_t check_input_file(const std::filesystem::path& path);

// Throws Error unless PendingFile could write `path` (see the top of this file): its target's
// folder exists and is writable and the target's name fits NAME_MAX, or the target is a
// character device or FIFO open for writing. For checking outputs before the work starts.
void check_output_path(const std::filesystem::path& path);

// A file that a command names, with the option that named it ("--out", "scene").
struct NamedFile {
  std::string option;
  std::filesystem::path path;
};

// check_output_path for every output, then Error unless every output is a file apart from every
// input and every other output. Files are compared by identity once links are followed (st_dev
// and st_ino, or the folder's identity and the name for a file not there yet), so hard links,
// symlinks and other spellings of one file are caught. Outputs that are devices or FIFOs may
// coincide (--out /dev/null --stats /dev/null); inputs that are not there are left to the
// reader's error.
void check_outputs(const std::vector<NamedFile>& outputs, const std::vector<NamedFile>& inputs);

// The name of a temporary file for `target` in the same folder: the target's name (cut to fit
// NAME_MAX) with ".tmp-PID-N", N counting the process's temporary names.
std::filesystem::path temporary_sibling(const std::filesystem::path& target);

// Installs handlers of SIGINT, SIGTERM and SIGHUP that delete the temporary files of every
// PendingFile not yet committed, then end the process by the signal's default action. For
// programs (the CLI); a library must leave the signals to its host (Python's Ctrl-C).
void remove_temporary_files_on_signals();

// A file written under a temporary name and renamed into place by commit() (or, for a device or
// FIFO, kept in memory and written through by commit()), so that a failure before commit()
// leaves the old file. The temporary file is removed when the object dies uncommitted, and by
// the handlers of remove_temporary_files_on_signals.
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
  std::filesystem::path path_;    // as named, for messages
  std::filesystem::path target_;  // where it goes once links are followed
  std::filesystem::path tmp_;     // empty once committed or for a stream
  int slot_ = -1;                 // the signal handlers' entry of tmp_, or -1
  bool stream_ = false;
  std::string bytes_;  // a stream's content until commit()
};

inline void write_file_atomic(const std::filesystem::path& path,
                              std::initializer_list<std::string_view> pieces) {
  PendingFile(path, pieces).commit();
}

}  // namespace raycode
