#include "common.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>

#include "progress.hpp"
#include "raycode/core/error.hpp"
#include "raycode/stats.hpp"
#include "raycode/trace.hpp"

namespace raycode::cli {

std::vector<std::string> split_commas(const std::string& list) {
  std::vector<std::string> out;
  size_t start = 0;
  for (;;) {
    const size_t end = list.find(',', start);
    out.push_back(list.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (end == std::string::npos) return out;
    start = end + 1;
  }
}

Vec3f parse_vec3(const std::string& text, const std::string& option) {
  const std::vector<std::string> parts = split_commas(text);
  if (parts.size() != 3) throw Error(fmt::format("{}: expected x,y,z, got '{}'", option, text));
  float v[3];
  for (int k = 0; k < 3; ++k) {
    const std::string& p = parts[k];
    char* end = nullptr;
    v[k] = std::strtof(p.c_str(), &end);
    if (p.empty() || end != p.c_str() + p.size() || !std::isfinite(v[k]))
      throw Error(fmt::format("{}: '{}' is not a finite number", option, p));
  }
  return {v[0], v[1], v[2]};
}

std::vector<Method> parse_cli_methods(const std::string& list, Device device, WideIsa isa,
                                      std::vector<bool>* from_auto) {
  std::vector<Method> v;
  std::vector<bool> automatic;
  if (list == "all") {
    v = methods_on(device);
    v.erase(std::remove(v.begin(), v.end(), Method::Brute), v.end());
  } else {
    for (const std::string& id : split_commas(list)) {
      automatic.push_back(id == kAutoMethodId);
      v.push_back(parse_method_or_auto(id, isa, device));
    }
  }
  automatic.resize(v.size(), false);
  if (from_auto) *from_auto = automatic;
  return v;
}

void mark_auto(RunStats& s, bool from_auto) {
  if (from_auto) s.method_requested = std::string(kAutoMethodId);
}

uint64_t parse_count(const std::string& text, const std::string& option, uint64_t lo, uint64_t hi) {
  uint64_t n = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), n);
  // from_chars takes no sign, no space and no exponent, so "-1", "+1" and "1e23" stop here.
  if (text.empty() || ptr != text.data() + text.size() ||
      (ec != std::errc() && ec != std::errc::result_out_of_range))
    throw Error(fmt::format("{}: '{}' is not a whole number", option, text));
  if (ec == std::errc::result_out_of_range || n < lo || n > hi)
    throw Error(fmt::format("{}: {} is out of range ({} to {})", option, text, lo, hi));
  return n;
}

float parse_real(const std::string& text, const std::string& option, float lo, float hi) {
  char* end = nullptr;
  const float v = std::strtof(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(v))
    throw Error(fmt::format("{}: '{}' is not a finite number", option, text));
  if (!(v > lo && v < hi))
    throw Error(fmt::format("{}: {} is out of range (more than {:g}, less than {:g})", option, text,
                            lo, hi));
  return v;
}

CLI::Option* add_checked_option(CLI::App* sub, const std::string& name,
                                std::function<void(const std::string&)> set,
                                const std::string& help) {
  return sub->add_option_function<std::string>(
      name,
      [set = std::move(set)](const std::string& t) {
        // A parse error of CLI11, so that parse_command_line reports it like its own (app.hpp).
        try {
          set(t);
        } catch (const Error& e) {
          throw CLI::ValidationError(e.what());
        }
      },
      help);
}

void add_count_option(CLI::App* sub, const std::string& name, uint32_t& value,
                      const std::string& help, uint64_t lo, uint64_t hi) {
  hi = std::min<uint64_t>(hi, UINT32_MAX);
  add_checked_option(
      sub, name,
      [&value, name, lo, hi](const std::string& t) {
        value = uint32_t(parse_count(t, name, lo, hi));
      },
      help)
      ->type_name("UINT");
}

void add_count_option(CLI::App* sub, const std::string& name, uint64_t& value,
                      const std::string& help, uint64_t lo, uint64_t hi) {
  add_checked_option(
      sub, name,
      [&value, name, lo, hi](const std::string& t) { value = parse_count(t, name, lo, hi); }, help)
      ->type_name("UINT");
}

void add_real_option(CLI::App* sub, const std::string& name, float& value, const std::string& help,
                     float lo, float hi) {
  add_checked_option(
      sub, name,
      [&value, name, lo, hi](const std::string& t) { value = parse_real(t, name, lo, hi); }, help)
      ->type_name("FLOAT");
}

CLI::Option* add_file_option(CLI::App* sub, const std::string& name, std::string& value,
                             const std::string& help) {
  return add_checked_option(
      sub, name,
      [&value, name](const std::string& t) {
        if (t.empty()) throw Error(fmt::format("{}: the name is empty", name));
        value = t;
      },
      help);
}

std::vector<NamedFile> scene_inputs(const std::string& spec, const std::string& option) {
  if (spec.rfind("proc:", 0) == 0) return {};
  return {{option, spec}};
}

// A count of at most kMaxThreads, not yet capped at the cores.
static uint32_t parse_thread_number(const std::string& text, const std::string& option) {
  uint64_t n = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), n);
  if (ptr != text.data() + text.size() ||
      (ec != std::errc() && ec != std::errc::result_out_of_range) || text.empty())
    throw Error(fmt::format("{}: '{}' is not a thread count", option, text));
  if (ec == std::errc::result_out_of_range || n > kMaxThreads)
    throw Error(
        fmt::format("{}: {} threads is more than the maximum of {}", option, text, kMaxThreads));
  return uint32_t(n);
}

static void note_capped(const std::string& option, const std::string& asked, uint32_t cores) {
  std::fprintf(stderr, "raycode: note: %s %s: capped at the %u cores of this machine\n",
               option.c_str(), asked.c_str(), cores);
}

uint32_t parse_thread_count(const std::string& text, const std::string& option) {
  const uint32_t n = parse_thread_number(text, option);
  const uint32_t cores = resolve_threads(0);
  if (n <= cores) return n;
  note_capped(option, text, cores);
  return cores;
}

std::vector<uint32_t> parse_threads_list(const std::string& list) {
  const std::string option = "--threads-list";
  const uint32_t cores = resolve_threads(0);
  std::vector<uint32_t> out;
  bool capped = false;
  for (const std::string& p : split_commas(list)) {
    uint32_t n = 0;
    if (p != "all") {
      if (p.empty() || p.find_first_not_of("0123456789") != std::string::npos ||
          p.find_first_not_of('0') == std::string::npos)
        throw Error(fmt::format("{}: '{}' is not a positive thread count or 'all'", option, p));
      n = parse_thread_number(p, option);
      if (n > cores) {
        n = cores;
        capped = true;
      }
    }
    const auto same = [&](uint32_t t) { return (t ? t : cores) == (n ? n : cores); };
    if (std::none_of(out.begin(), out.end(), same)) out.push_back(n);
  }
  if (capped) note_capped(option, list, cores);
  return out;
}

// File scenes are cached as raycode's binary triangles in $RAYCODE_CACHE, else
// $XDG_CACHE_HOME/raycode, else ~/.cache/raycode; RAYCODE_CACHE=off disables the cache.
static std::filesystem::path scene_cache_dir() {
  if (const char* c = std::getenv("RAYCODE_CACHE")) {
    if (std::string_view(c) == "off") return {};
    return c;
  }
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x)
    return std::filesystem::path(x) / "raycode";
  if (const char* h = std::getenv("HOME"); h && *h)
    return std::filesystem::path(h) / ".cache" / "raycode";
  return {};
}

Scene load_scene_cli(const std::string& spec) {
  Progress p(fmt::format("loading {}", spec));
  return out_of_memory_is_error(fmt::format("loading {}", spec), [&] {
    // The commands trace the triangles alone: no indexed mesh (its time and memory) is made.
    return load_scene(
        spec, spec.rfind("proc:", 0) == 0 ? std::filesystem::path{} : scene_cache_dir(), false);
  });
}

Accel build_accel_cli(const Scene& scene, Builder builder, const std::vector<Method>& methods,
                      bool with_epo) {
  Progress p(fmt::format("building {} BVH", builder_id(builder)));
  BuildOptions o;
  o.with_epo = with_epo;
  o.methods = methods;
  o.cut_at_wide_leaves = wide_methods_only(methods);  // the CLI never adds layouts later
  return out_of_memory_is_error(fmt::format("building the {} BVH of {} triangles",
                                            builder_id(builder), scene.triangles.size()),
                                [&] { return build_accel(scene, builder, o); });
}

double best_seconds(uint32_t repeats, const std::function<void()>& f, const std::string& label) {
  Progress p(label, uint64_t(repeats) + 1);
  return out_of_memory_is_error(label, [&] {
    f();
    p.advance();
    double best = std::numeric_limits<double>::infinity();
    for (uint32_t k = 0; k < std::max(repeats, 1u); ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      f();
      best = std::min(best,
                      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      p.advance();
    }
    return best;
  });
}

nlohmann::json method_info_json(Method m) {
  const MethodInfo i = method_info(m);
  return {{"family", i.family},       {"layout", i.layout}, {"width", i.width},
          {"order", i.order},         {"state", i.state},   {"state_bytes", i.state_bytes},
          {"stackless", i.stackless}, {"runs", i.runs}};
}

nlohmann::json warp_model_json(const WarpModelStats& s, const WarpOrder& order) {
  const WarpTally& t = s.tally;
  nlohmann::json j = {
      {"lanes", kWarpLanes},
      {"order", order.width == 0 ? std::string("launch")
                                 : fmt::format("tiles {}x{}", order.tile_w, order.tile_h)},
      {"rays", t.rays},
      {"warps", t.warps},
      {"lane_steps", t.lane_steps},
      {"warp_steps", t.warp_steps},
      {"sectors", t.sectors},
      {"node_bytes", s.node_bytes},
      {"simd_efficiency", s.simd_efficiency()},
      {"sectors_per_step", s.sectors_per_step()},
      {"sectors_per_lane_step", s.sectors_per_lane_step()},
      {"stack", nullptr}};
  if (s.stack_entry_bytes)
    j["stack"] = {{"entry_bytes", s.stack_entry_bytes},
                  {"pushes_per_ray", s.pushes_per_ray()},
                  {"pops_per_ray", s.pops_per_ray()},
                  {"mean_peak_depth", s.mean_peak_depth()},
                  {"peak_depth", t.peak_depth_max},
                  {"local_bytes_used", s.stack_bytes_used()},
                  {"local_bytes_reserved", s.stack_bytes_reserved()}};
  return j;
}

void CameraOptions::add_to(CLI::App* sub, const std::string& whose) {
  sub->add_option("--eye", eye, whose + " position x,y,z (default: from the scene bounds)");
  sub->add_option("--at", at, whose + " target x,y,z (default: the bounds' centre)");
  sub->add_option("--up", up, whose + " up x,y,z (default 0,1,0)");
  add_real_option(sub, "--fov", fov, whose + " vertical field of view in degrees (default 65)", 0.f,
                  180.f);
}

Camera CameraOptions::camera(const Box3f& bounds) const {
  Camera c = bounds.is_empty() ? Camera{} : default_camera(bounds);
  if (!eye.empty()) c.eye = parse_vec3(eye, "--eye");
  if (!at.empty()) c.at = parse_vec3(at, "--at");
  if (!up.empty()) c.up = parse_vec3(up, "--up");
  c.fov_deg = fov;
  return c;
}

PendingFile prepare_json_file(const std::string& path, const std::string& text) {
  return PendingFile(path, {text, "\n"});
}

void write_json_file(const std::string& path, const std::string& text) {
  prepare_json_file(path, text).commit();
}

void add_wide_isa_option(CLI::App* sub, std::string& isa) {
  sub->add_option("--isa", isa,
                  "Instruction set of the wide methods: auto (the best this CPU has), scalar, avx2 "
                  "or avx512 (default auto)");
}

WideIsa parse_cli_wide_isa(const std::string& text) {
  const WideIsa isa = parse_wide_isa(text);
  if (!wide_isa_available(isa))
    throw Error(fmt::format("--isa {}: this CPU or build lacks it (best here: {})", text,
                            wide_isa_id(best_wide_isa())));
  return isa;
}

}  // namespace raycode::cli
