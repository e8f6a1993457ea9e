// raycode: the command-line tool: info, rays, trace, bench.
// Every error ends as one line "raycode: error: <message>" on stderr and exit code 1
// (CLI11's own exit code for command-line parse errors); never a crash.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <csignal>
#include <cstdio>
#include <exception>
#include <new>

#include "common.hpp"
#include "raycode/core/error.hpp"

namespace {

void print_error(const std::string& message) {
  // One line: newlines inside a message (e.g. from a library) become spaces.
  std::string m = message;
  for (char& c : m)
    if (c == '\n' || c == '\r') c = ' ';
  std::fprintf(stderr, "raycode: error: %s\n", m.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  // A write past `ulimit -f` then fails with EFBIG and is reported, instead of killing the process.
  std::signal(SIGXFSZ, SIG_IGN);
  CLI::App app{"raycode: BVH ray tracing with per-node ray codes (stackless traversal)", "raycode"};
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all", "Help for every subcommand");
  std::vector<raycode::cli::Command> commands;
  try {
    commands = {raycode::cli::add_info_command(app), raycode::cli::add_rays_command(app),
                raycode::cli::add_trace_command(app), raycode::cli::add_bench_command(app)};
    // CLI11 would report an unknown first word as a missing subcommand; name it instead.
    if (argc > 1 && argv[1][0] != '-') {
      bool known = false;
      for (const auto& c : commands) known = known || c.app->check_name(argv[1]);
      if (!known) {
        std::string names;
        for (const auto& c : commands) names += (names.empty() ? "" : ", ") + c.app->get_name();
        print_error(fmt::format("unknown subcommand '{}' (valid: {})", argv[1], names));
        return 1;
      }
    }
    try {
      app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
      return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
      return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
      return app.exit(e);
    } catch (const CLI::ParseError& e) {
      print_error(fmt::format("{} (run with --help for usage)", e.what()));
      return e.get_exit_code() != 0 ? e.get_exit_code() : 1;
    }
    for (const auto& c : commands)
      if (c.app->parsed()) return c.run();
    print_error("no subcommand given (info, rays, trace, bench)");
    return 1;
  } catch (const raycode::Error& e) {
    print_error(e.what());
  } catch (const std::bad_alloc&) {
    print_error("out of memory");
  } catch (const std::exception& e) {
    print_error(e.what());
  } catch (...) {
    print_error("unknown failure");
  }
  return 1;
}
