// The folder of `raycode report` changes as a whole (docs/report.md, "What it writes"): the run
// writes a staging folder beside DIR, and commit() swaps the two in one rename, so DIR holds the
// old report or the new one, never new pictures beside an old page.
#include <fcntl.h>
#include <fmt/format.h>
#include <limits.h>
#include <signal.h>
#include <stdio.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <string_view>

#include "raycode/core/error.hpp"
#include "raycode/file_io.hpp"
#include "report.hpp"

namespace raycode::cli {

namespace fs = std::filesystem;

namespace {

// What the report and its page write; every other entry of DIR is the user's and is kept.
constexpr std::string_view kReportEntries[] = {"results.json", "index.html", "findings.json", "img",
                                               "plots"};

bool is_report_entry(const std::string& name) {
  return std::find(std::begin(kReportEntries), std::end(kReportEntries), name) !=
         std::end(kReportEntries);
}

// The PID of a staging folder of `dir` (temporary_sibling's NAME.tmp-PID-N), or 0.
long staging_pid(const std::string& entry, const std::string& dir_name) {
  const size_t at = entry.rfind(".tmp-");
  // The name before the suffix is dir_name, or its start when cut to fit NAME_MAX.
  const bool cut = at < dir_name.size() && entry.size() == NAME_MAX;
  if (at == std::string::npos || (at != dir_name.size() && !cut) ||
      dir_name.compare(0, at, entry, 0, at) != 0)
    return 0;
  const std::string rest = entry.substr(at + 5);
  const size_t dash = rest.find('-');
  if (dash == std::string::npos || dash == 0 ||
      rest.find_first_not_of("0123456789-") != std::string::npos)
    return 0;
  return std::strtol(rest.substr(0, dash).c_str(), nullptr, 10);
}

// Staging folders of runs that ended without cleaning up (killed, interrupted: the signal
// handlers remove only files) are removed by the next run on the same DIR.
void remove_dead_staging(const fs::path& dir) {
  std::error_code ec;
  const std::string name = dir.filename().string();
  for (const fs::directory_entry& e : fs::directory_iterator(dir.parent_path(), ec)) {
    const long pid = staging_pid(e.path().filename().string(), name);
    if (pid <= 0 || !e.is_directory(ec)) continue;
    if (::kill(pid_t(pid), 0) == 0 || errno != ESRCH) continue;  // alive, or not ours to judge
    fs::remove_all(e.path(), ec);
  }
}

}  // namespace

std::string file_stem(const std::string& name) {
  std::string s = name;
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
  return s;
}

ReportFolder::ReportFolder(const std::string& out) : named_(out) {
  std::error_code ec;
  const fs::path given = fs::absolute(out, ec).lexically_normal();
  if (ec || given.filename().empty()) throw Error(fmt::format("--out {}: not a folder name", out));
  if (fs::exists(given, ec)) {
    if (!fs::is_directory(given, ec)) throw Error(fmt::format("--out {}: not a folder", out));
    dir_ = fs::canonical(given, ec);  // a link to a folder: the folder is what changes
    if (ec) throw Error(fmt::format("--out {}: {}", out, ec.message()));
    // The swap replaces the folder: refuse one that holds other things than a report.
    const bool report = fs::exists(dir_ / "results.json", ec);
    if (!report && !fs::is_empty(dir_, ec))
      throw Error(fmt::format(
          "--out {}: a folder that is neither empty nor a report (no results.json): give a new "
          "or empty folder",
          out));
    existed_ = true;
  } else {
    dir_ = given;
    fs::create_directories(dir_.parent_path(), ec);
    if (ec) throw Error(fmt::format("--out {}: cannot create the folder: {}", out, ec.message()));
  }
  // The staging folder and the swap are made in DIR's parent.
  if (::access(dir_.parent_path().c_str(), W_OK | X_OK) != 0)
    throw Error(fmt::format("--out {}: cannot write in {}: {}", out, dir_.parent_path().string(),
                            std::strerror(errno)));
  remove_dead_staging(dir_);
}

void ReportFolder::check_input(const std::string& file) const {
  std::error_code ec;
  const fs::path p = fs::weakly_canonical(file, ec);
  if (ec || !existed_) return;
  const fs::path rel = p.lexically_relative(dir_);
  if (!rel.empty() && *rel.begin() != ".." && is_report_entry(rel.begin()->string()))
    throw Error(
        fmt::format("--scene {}: it lies in the report that --out {} replaces", file, named_));
}

void ReportFolder::start() {
  std::error_code ec;
  staging_ = temporary_sibling(dir_);
  fs::create_directories(staging_ / "img", ec);
  if (ec) {
    staging_.clear();
    throw Error(fmt::format("--out {}: cannot create the folder: {}", named_, ec.message()));
  }
}

ReportFolder::~ReportFolder() {
  std::error_code ec;
  if (!staging_.empty()) fs::remove_all(staging_, ec);
}

void ReportFolder::commit() {
  std::error_code ec;
  if (existed_ && fs::is_directory(dir_, ec)) {
    // The user's files in DIR go along into the new folder.
    for (const fs::directory_entry& e : fs::directory_iterator(dir_, ec)) {
      const std::string name = e.path().filename().string();
      if (is_report_entry(name) || fs::exists(staging_ / name)) continue;
      fs::rename(e.path(), staging_ / name, ec);
      if (ec) throw Error(fmt::format("--out {}: cannot keep {}: {}", named_, name, ec.message()));
    }
    if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, dir_.c_str(), RENAME_EXCHANGE) != 0) {
      // A file system without the atomic exchange: two renames, with a moment of no DIR.
      const fs::path old = temporary_sibling(dir_);
      fs::rename(dir_, old, ec);
      if (!ec) fs::rename(staging_, dir_, ec);
      if (ec)
        throw Error(
            fmt::format("--out {}: cannot put the report in place: {}", named_, ec.message()));
      staging_ = old;
    }
    // staging_ now holds the old report, removed by the destructor.
    return;
  }
  fs::rename(staging_, dir_, ec);
  if (ec)
    throw Error(fmt::format("--out {}: cannot put the report in place: {}", named_, ec.message()));
  staging_.clear();
}

}  // namespace raycode::cli
