#include "child_process.hpp"

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>

#include "raycode/core/error.hpp"

namespace raycode::cli {

std::string shell_quote(const std::string& text) {
  std::string q = "'";
  for (char c : text) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

int run_program(const std::vector<std::string>& argv, bool quiet) {
  if (argv.empty()) throw Error("run_program: no program");
  std::string command = "exec";  // the shell becomes the program: its status is the program's
  for (const std::string& a : argv) command += " " + shell_quote(a);
  if (quiet) command += " >/dev/null 2>&1";
  // What this process wrote must come out before the child's lines.
  std::fflush(stdout);
  std::fflush(stderr);
  const int status = std::system(command.c_str());
  if (status == -1) return 127;
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return 127;
}

}  // namespace raycode::cli
