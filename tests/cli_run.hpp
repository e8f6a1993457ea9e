#pragma once
// Running the raycode CLI from a test: its exit code, stdout and stderr, and the check that a
// failure is one clear line.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "raycode/npy.hpp"

namespace raycode::test {

struct RunResult {
  int rc = -1;
  std::string out, err;
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Built by appending: GCC 12 warns falsely (-Wrestrict) about "'" + std::string&&.
inline std::string q(const std::filesystem::path& p) {
  std::string s = "'";
  s += p.string();
  s += '\'';
  return s;
}

// Runs the CLI with `args` (already shell-quoted where needed), capturing stdout and stderr in
// files of `dir`; rc is the exit code, or 128 + the signal that ended it. `env`, when given, is
// put before the binary ("env NAME=value ...").
inline RunResult run_cli(const std::string& args, const std::filesystem::path& dir,
                         const std::string& env = "") {
  const std::filesystem::path out = dir / "stdout.txt", err = dir / "stderr.txt";
  const std::string cmd = env + (env.empty() ? "'" : " '") + RAYCODE_CLI_PATH + "' " + args +
                          " >" + q(out) + " 2>" + q(err);
  const int status = std::system(cmd.c_str());
  RunResult r;
  r.rc =
      WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

// Exit non-zero, exactly one line on stderr, starting "raycode: error:" and naming `word`.
inline void expect_clean_failure(const RunResult& r, const std::string& word,
                                 const std::string& what) {
  EXPECT_NE(r.rc, 0) << what;
  EXPECT_LT(r.rc, 128) << what << ": killed by a signal";
  EXPECT_EQ(r.err.rfind("raycode: error: ", 0), 0u) << what << ": " << r.err;
  ASSERT_FALSE(r.err.empty()) << what;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << what << ": more than one line: " << r.err;
  EXPECT_NE(r.err.find(word), std::string::npos) << what << ": '" << word << "' not in: " << r.err;
}

// A rays file of 64 rays that meet the procedural scenes' bounds, in dir (the small input of the
// CLI tests).
inline std::filesystem::path small_rays_file(const std::filesystem::path& dir) {
  const std::filesystem::path rays = dir / "r.npy";
  write_rays_npy(rays, std::vector<Ray>(64, Ray{{0.f, 1.f, -9.f}, 0.f, {0.f, 0.f, 1.f}, INFINITY}));
  return rays;
}

// An OBJ file of one triangle.
inline constexpr const char* kTriangleObj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";

// The bytes of a vector, for comparing files and arrays bit for bit.
template <class T>
std::string raw(const std::vector<T>& v) {
  return std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

}  // namespace raycode::test
