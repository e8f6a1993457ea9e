#pragma once
// The raycode command line as main() runs it, in two steps: parse (no work, no files) and run the
// chosen subcommand. The fuzz harness (fuzz/fuzz_cli.cpp) runs only the first.
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "common.hpp"

namespace raycode::cli {

// The app with its subcommands (info, rays, trace, bench, render, report, query).
struct CliApp {
  CliApp();
  CliApp(const CliApp&) = delete;
  CliApp& operator=(const CliApp&) = delete;

  CLI::App app;
  std::vector<Command> commands;
};

// Parses argv: the chosen subcommand, or nullptr when the run ends here with `exit_code` (help
// printed, or a parse error reported by print_error). Throws only what the option callbacks do.
const Command* parse_command_line(CliApp& cli, int argc, const char* const* argv, int& exit_code);

// "raycode: error: MESSAGE" as one line on stderr (newlines inside become spaces).
void print_error(const std::string& message);

}  // namespace raycode::cli
