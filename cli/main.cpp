// raycode: the command-line tool: info, rays, trace, bench, render, report.
// Every error ends as one line "raycode: error: <message>" on stderr and exit code 1, command-line
// parse errors included; never a crash. SIGINT, SIGTERM and SIGHUP remove the temporary files of
// outputs not yet in place before the process ends (file_io.hpp).
#include <csignal>
#include <exception>
#include <new>

#include "app.hpp"
#include "raycode/core/error.hpp"
#include "raycode/file_io.hpp"

int main(int argc, char** argv) {
  using raycode::cli::print_error;
  // A write past `ulimit -f` then fails with EFBIG and is reported, instead of killing the process.
  std::signal(SIGXFSZ, SIG_IGN);
  raycode::remove_temporary_files_on_signals();
  try {
    raycode::cli::CliApp cli;
    int exit_code = 1;
    const raycode::cli::Command* command = parse_command_line(cli, argc, argv, exit_code);
    return command ? command->run() : exit_code;
  } catch (const raycode::Error& e) {
    print_error(e.what());
  } catch (const std::bad_alloc&) {
    print_error(
        "out of memory: an allocation failed (past the memory limit, ulimit -v, or the RAM)");
  } catch (const std::exception& e) {
    print_error(e.what());
  } catch (...) {
    print_error("unknown failure");
  }
  return 1;
}
