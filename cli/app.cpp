#include "app.hpp"

#include <fmt/format.h>

#include <cstdio>

namespace raycode::cli {

CliApp::CliApp()
    : app("raycode: BVH ray tracing with per-node ray codes (stackless traversal)", "raycode") {
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all", "Help for every subcommand");
  commands = {add_info_command(app),  add_rays_command(app),   add_trace_command(app),
              add_bench_command(app), add_render_command(app), add_report_command(app),
              add_query_command(app)};
}

const Command* parse_command_line(CliApp& cli, int argc, const char* const* argv, int& exit_code) {
  exit_code = 1;
  // CLI11 would report an unknown first word as a missing subcommand; name it instead.
  if (argc > 1 && argv[1][0] != '-') {
    bool known = false;
    for (const auto& c : cli.commands) known = known || c.app->check_name(argv[1]);
    if (!known) {
      std::string names;
      for (const auto& c : cli.commands) names += (names.empty() ? "" : ", ") + c.app->get_name();
      print_error(fmt::format("unknown subcommand '{}' (valid: {})", argv[1], names));
      return nullptr;
    }
  }
  try {
    cli.app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    exit_code = cli.app.exit(e);
    return nullptr;
  } catch (const CLI::CallForAllHelp& e) {
    exit_code = cli.app.exit(e);
    return nullptr;
  } catch (const CLI::CallForVersion& e) {
    exit_code = cli.app.exit(e);
    return nullptr;
  } catch (const CLI::ParseError& e) {
    // Exit 1 like every other error (README), not CLI11's per-kind codes (104-114).
    print_error(fmt::format("{} (run with --help for usage)", e.what()));
    exit_code = 1;
    return nullptr;
  }
  for (const auto& c : cli.commands)
    if (c.app->parsed()) return &c;
  print_error("no subcommand given (info, rays, trace, bench, render, report, query)");
  return nullptr;
}

void print_error(const std::string& message) {
  // One line: newlines inside a message (e.g. from a library) become spaces.
  std::string m = message;
  for (char& c : m)
    if (c == '\n' || c == '\r') c = ' ';
  std::fprintf(stderr, "raycode: error: %s\n", m.c_str());
}

}  // namespace raycode::cli
