// The command line of `raycode` (cli/app.hpp) on arbitrary argument lists, one argument per line
// of the input: parsing gives a subcommand, or help or an error with an exit code, never a crash;
// the subcommand is not run. The values a parsed subcommand got then go through the parsers its
// run step applies to them (cli/common.hpp: vectors, thread counts and lists, method lists; the
// builder, mode and ray-kind ids), whose results must be in range.
// Run with -close_fd_mask=3: the help and error lines of every input would flood the terminal.
#include <cmath>
#include <functional>
#include <map>

#include "app.hpp"
#include "fuzz_support.hpp"
#include "raycode/core/error.hpp"
#include "raycode/raygen.hpp"
#include "raycode/trace.hpp"

namespace {

using namespace raycode;

constexpr size_t kMaxArgs = 64;

void vec3(const std::string& v) {
  const Vec3f p = cli::parse_vec3(v, "--dir");
  if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
    fuzz::fail("parse_vec3: not finite");
}
void thread_count(const std::string& v) {
  if (cli::parse_thread_count(v, "--threads") > kMaxThreads)
    fuzz::fail("parse_thread_count: over the limit");
}
void threads_list(const std::string& v) {
  const std::vector<uint32_t> list = cli::parse_threads_list(v);
  if (list.empty()) fuzz::fail("parse_threads_list: an empty list");
  for (uint32_t t : list)
    if (t > kMaxThreads) fuzz::fail("parse_threads_list: over the limit");
}
void methods(const std::string& v) {
  if (cli::parse_cli_methods(v).empty()) fuzz::fail("parse_cli_methods: an empty list");
}
void builder(const std::string& v) {
  if (v != "all") parse_builder(v);  // info's "all" = every builder
}
void kinds(const std::string& v) {
  for (const std::string& k : cli::split_commas(v)) parse_ray_kind(k);
}

// The option values each run_* parses after the command line (cli/cmd_*.cpp).
const std::map<std::string, std::function<void(const std::string&)>> kValueParsers = {
    {"--dir", vec3},
    {"--origin", vec3},
    {"--light", vec3},
    {"--eye", vec3},
    {"--at", vec3},
    {"--up", vec3},
    {"--threads", thread_count},
    {"--threads-list", threads_list},
    {"--method", methods},
    {"--methods", methods},
    {"--builder", builder},
    {"--mode", [](const std::string& v) { parse_hit_mode(v); }},
    {"--kind", [](const std::string& v) { parse_ray_kind(v); }},
    {"--kinds", kinds}};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::vector<std::string> args = {"raycode"};
  const std::string_view text = fuzz::as_text(data, size);
  for (size_t start = 0; start <= text.size() && args.size() <= kMaxArgs;) {
    const size_t end = std::min(text.find('\n', start), text.size());
    args.emplace_back(text.substr(start, end - start));
    start = end + 1;
  }
  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());
  // One app for every input: parse() starts by clearing the previous parse (CLI::App::clear), and
  // building the app costs twenty parses under the sanitizers. The bound values it keeps from
  // earlier inputs are read only by the run step, which never runs here.
  static cli::CliApp app;
  int exit_code = -1;
  const cli::Command* command =
      cli::parse_command_line(app, int(argv.size()), argv.data(), exit_code);
  if (!command) {
    if (exit_code < 0) fuzz::fail("parse_command_line: neither a command nor an exit code");
    return 0;
  }
  for (const CLI::Option* o : command->app->get_options()) {
    const auto parser = kValueParsers.find(o->get_name());
    if (parser == kValueParsers.end()) continue;
    for (const std::string& v : o->results()) {
      try {
        parser->second(v);
      } catch (const Error&) {
      }
    }
  }
  return 0;
}
