#pragma once
// Helpers shared by the subcommands of the raycode CLI.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdint>
#include <functional>
#include <new>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "raycode/accel.hpp"
#include "raycode/core/error.hpp"
#include "raycode/file_io.hpp"
#include "raycode/method.hpp"
#include "raycode/raygen.hpp"
#include "raycode/scene.hpp"
#include "raycode/stats.hpp"
#include "raycode/trace.hpp"
#include "raycode/warp_model.hpp"

namespace raycode::cli {

// A subcommand: its CLI11 app and what runs when it was chosen (returns the exit code).
struct Command {
  CLI::App* app;
  std::function<int()> run;
};

Command add_info_command(CLI::App& app);
Command add_rays_command(CLI::App& app);
Command add_trace_command(CLI::App& app);
Command add_bench_command(CLI::App& app);
Command add_render_command(CLI::App& app);
Command add_report_command(CLI::App& app);
Command add_query_command(CLI::App& app);

// The one way options take numbers and file names: bound through these, a value is checked as
// the command line is parsed, and a bad one is a parse error naming the option (one line,
// exit 1) before any work. The parse_* functions are the checks themselves (Error on failure).
// The most timed repeats an option takes (--repeat).
inline constexpr uint32_t kMaxRepeats = 100000;
// An option whose value `set` checks and stores, throwing Error for a bad one.
CLI::Option* add_checked_option(CLI::App* sub, const std::string& name,
                                std::function<void(const std::string&)> set,
                                const std::string& help);
// Whole numbers: decimal digits only, in [lo, hi] ("-1", "2^64", "1e23", "1.5" are refused).
uint64_t parse_count(const std::string& text, const std::string& option, uint64_t lo, uint64_t hi);
void add_count_option(CLI::App* sub, const std::string& name, uint32_t& value,
                      const std::string& help, uint64_t lo = 0, uint64_t hi = UINT32_MAX);
void add_count_option(CLI::App* sub, const std::string& name, uint64_t& value,
                      const std::string& help, uint64_t lo = 0, uint64_t hi = UINT64_MAX);
// Finite numbers strictly between lo and hi.
float parse_real(const std::string& text, const std::string& option, float lo, float hi);
void add_real_option(CLI::App* sub, const std::string& name, float& value, const std::string& help,
                     float lo, float hi);
// A file name (or a scene spec): given, it must not be empty.
CLI::Option* add_file_option(CLI::App* sub, const std::string& name, std::string& value,
                             const std::string& help);
// The input file of a scene spec, or none for proc:NAME (for check_outputs).
std::vector<NamedFile> scene_inputs(const std::string& spec, const std::string& option);

// "x,y,z" → Vec3f; throws Error naming the option on anything else.
Vec3f parse_vec3(const std::string& text, const std::string& option);

// The camera options of rays, bench, render and report: --eye, --at, --up ("x,y,z") and --fov.
struct CameraOptions {
  std::string eye, at, up;
  float fov = 65.f;
  // Adds the four options; `whose` starts their help ("Camera", "Picture camera").
  void add_to(CLI::App* sub, const std::string& whose = "Camera");
  bool given() const { return !eye.empty() || !at.empty() || !up.empty(); }
  // default_camera(bounds) with the given parts in its place; Error naming a malformed option.
  // With an empty box it only checks the options (before any long work).
  Camera camera(const Box3f& bounds) const;
};
// The CLI's method lists: "all" = every method that runs on `device` except brute (O(N) per ray:
// name it to run it), otherwise comma-separated ids (parse_method's errors; a GPU-only method
// named for the CPU is check_method's error), where "auto" is choose_method(isa, device)'s
// method (raycode/trace.hpp). from_auto, when given, gets per method whether "auto" named it.
std::vector<Method> parse_cli_methods(const std::string& list, Device device = Device::Cpu,
                                      WideIsa isa = WideIsa::Auto,
                                      std::vector<bool>* from_auto = nullptr);
// The stats of a method that "auto" named: "method_requested": "auto" beside the chosen one.
void mark_auto(RunStats& s, bool from_auto);
// A thread count (0 = all cores) of at most kMaxThreads; throws Error naming the option. A count
// above this machine's cores is capped at them with a one-line note on stderr: more threads
// than cores only oversubscribe them (oneTBB warns and runs many times slower).
uint32_t parse_thread_count(const std::string& text, const std::string& option);
// --isa of trace and bench: the wide methods' instruction set (WideIsa); an unknown one or one
// this CPU lacks is an Error before any work.
void add_wide_isa_option(CLI::App* sub, std::string& isa);
WideIsa parse_cli_wide_isa(const std::string& text);
// Comma-separated positive thread counts; "all" = 0 (all cores). Capped like
// parse_thread_count (one note for the list); a count that capping repeats is kept once.
std::vector<uint32_t> parse_threads_list(const std::string& list);
std::vector<std::string> split_commas(const std::string& list);

// Runs f; a std::bad_alloc in it (in any of its threads: TBB passes a task's exception on to
// the caller) becomes Error "out of memory: <what>".
template <class F>
auto out_of_memory_is_error(const std::string& what, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const std::bad_alloc&) {
    throw Error("out of memory: " + what);
  }
}

// load_scene and build_accel with a progress line for slow ones, out of memory as an Error.
// build_accel_cli makes the layouts of `methods` only (BuildOptions::methods).
Scene load_scene_cli(const std::string& spec);
Accel build_accel_cli(const Scene& scene, Builder builder, const std::vector<Method>& methods,
                      bool with_epo = false);

// Runs f once as a warm-up, then `repeats` times; the best wall time in seconds. Out of memory
// is Error "out of memory: <label>".
double best_seconds(uint32_t repeats, const std::function<void()>& f, const std::string& label);

// The warp model's figures of one method and ray set (raycode/warp_model.hpp) as JSON: its
// sums, ratios and stack figures, with the warp order.
nlohmann::json warp_model_json(const WarpModelStats& s, const WarpOrder& order);

// The columns of method m's row (method_info) as one JSON object: family, layout, width, order,
// state, state_bytes, stackless, runs. What results.json's "method_info" and `raycode info
// --json`'s "methods" hold (the latter with "id" added).
nlohmann::json method_info_json(Method m);

// The text and a newline, replacing the file whole (file_io.hpp).
void write_json_file(const std::string& path, const std::string& text);
PendingFile prepare_json_file(const std::string& path, const std::string& text);

}  // namespace raycode::cli
