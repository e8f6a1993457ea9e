// BVH builds and batch tracing from Python. The rays and the outputs are numpy buffers that the
// caller made (raycode/_accel.py): rays (N, 8) float32 as in the .npy format, hits (N, 4) float32
// holding struct Hit rows, counters (N, 7) uint32 holding struct RayCounters rows; nothing is
// copied on the way in. Tracing runs with the GIL released, in chunks between which Ctrl-C is
// looked for.
#include "raycode/accel.hpp"

#include <nanobind/ndarray.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "raycode/method.hpp"
#include "raycode/trace.hpp"

namespace raycode::python {
namespace {

using Rays = nb::ndarray<const float, nb::shape<-1, 8>, nb::c_contig, nb::device::cpu>;
using HitsOut = nb::ndarray<float, nb::shape<-1, 4>, nb::c_contig, nb::device::cpu>;
using CountersOut = nb::ndarray<uint32_t, nb::shape<-1, 7>, nb::c_contig, nb::device::cpu>;

static_assert(sizeof(Ray) == 8 * sizeof(float) && sizeof(Hit) == 4 * sizeof(float));
static_assert(sizeof(RayCounters) == 7 * sizeof(uint32_t));

// Chunks: the first of kChunk rays, each later one as many rays as the last traced in
// kChunkSeconds (growing at most 8× a step, never below kChunk). Ctrl-C is seen within about
// that time, and a set takes few chunks: each ends when its slowest thread does, which costs
// most on a loaded machine.
constexpr size_t kChunk = size_t(1) << 16;
constexpr double kChunkSeconds = 0.25;

Accel build(const Scene& scene, const std::string& builder, uint64_t threads,
            const std::optional<std::vector<std::string>>& methods, bool epo) {
  BuildOptions o;
  const Builder b = value_errors([&] { return parse_builder(builder); });
  if (methods) {
    o.methods.clear();
    for (const std::string& id : *methods)
      o.methods.push_back(id == kAutoMethodId ? choose_method(WideIsa::Auto).method
                                              : parse_python_method(id));
  }
  check_thread_count(threads);
  o.sah.threads = o.median.threads = o.sbvh.sah.threads = uint32_t(threads);
  o.with_epo = epo;
  nb::gil_scoped_release unlocked;
  return build_accel(scene, b, o);
}

// The ids of the methods the CPU tracer accepts on this accel, asked of trace() itself (with no
// rays): a layout the build left out, raycode-sib past its limits and methods the CPU tracer
// refuses are not among them.
std::vector<std::string> available_methods(const Accel& a) {
  std::vector<std::string> out;
  for (Method m : all_methods()) {
    try {
      trace(a, {}, {}, {.method = m, .threads = 1});
      out.emplace_back(method_id(m));
    } catch (const Error&) {
    }
  }
  return out;
}

// Every method the CPU tracer runs: those it accepts on an accel of every layout.
std::vector<std::string> cpu_method_ids() {
  Scene one;
  one.triangles = {{{0.f, 0.f, 0.f}, {1.f, 0.f, 0.f}, {0.f, 1.f, 0.f}}};
  return available_methods(build_accel(one, Builder::Sah));
}

// The ids a message of the module offers: "auto" and the methods the CPU tracer runs when
// tracing (the library's own message also offers the CLI's "all" and the GPU-only methods,
// which Python has no use for), every id of the table for the method-table queries.
const std::string& valid_method_list(bool traced) {
  static const auto join = [](const std::vector<std::string>& ids, std::string s) {
    for (const std::string& id : ids) s += (s.empty() ? "" : ", ") + id;
    return s;
  };
  static const std::string cpu = join(cpu_method_ids(), std::string(kAutoMethodId));
  static const std::string every = [] {
    std::vector<std::string> ids;
    for (Method m : all_methods()) ids.emplace_back(method_id(m));
    return join(ids, "");
  }();
  return traced ? cpu : every;
}

// A method id, or "auto": choose_method's pick among the layouts this accel holds.
Method method_of(const Accel& a, const std::string& id) {
  if (id == kAutoMethodId) return choose_method(a, WideIsa::Auto).method;
  return parse_python_method(id);
}

void trace_into(const Accel& a, const Rays& rays, const HitsOut& hits,
                const std::optional<CountersOut>& counters, const std::string& method,
                const std::string& mode, uint64_t threads, uint64_t seed, bool validate) {
  TraceOptions o;
  o.method = method_of(a, method);
  o.mode = value_errors([&] { return parse_hit_mode(mode); });
  check_thread_count(threads);
  o.threads = uint32_t(threads);
  o.seed = seed;
  check_method(a, o.method);
  const size_t n = rays.shape(0);
  if (hits.shape(0) != n || (counters && counters->shape(0) != n))
    throw nb::value_error("trace: the outputs and the rays differ in length");
  const std::span<const Ray> all_rays(reinterpret_cast<const Ray*>(rays.data()), n);
  const std::span<Hit> all_hits(reinterpret_cast<Hit*>(hits.data()), n);
  RayCounters* all_counters = counters ? reinterpret_cast<RayCounters*>(counters->data()) : nullptr;
  if (validate) {
    nb::gil_scoped_release unlocked;
    value_errors([&] { check_rays(all_rays); });
  }
  std::vector<RayCounters> piece;
  size_t chunk = kChunk;
  for (size_t first = 0; first < n;) {
    const size_t count = std::min(chunk, n - first);
    o.first_index = first;
    const auto t0 = std::chrono::steady_clock::now();
    {
      nb::gil_scoped_release unlocked;
      trace(a, all_rays.subspan(first, count), all_hits.subspan(first, count), o,
            all_counters ? &piece : nullptr);
      if (all_counters)
        std::memcpy(all_counters + first, piece.data(), count * sizeof(RayCounters));
    }
    if (PyErr_CheckSignals() != 0) throw nb::python_error();  // Ctrl-C: KeyboardInterrupt
    first += count;
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double fit = double(count) * kChunkSeconds / std::max(s, 1e-9);
    chunk = size_t(std::clamp(fit, double(kChunk), double(chunk) * 8));
  }
}

// The library's trace() over the whole array in one call, no checks, the GIL held: the call
// `raycode trace` times, against which `python -m raycode.bench python` measures trace_into's
// overhead.
void trace_unchunked(const Accel& a, const Rays& rays, const HitsOut& hits,
                     const std::string& method, uint64_t threads) {
  if (hits.shape(0) != rays.shape(0))
    throw nb::value_error("trace: the outputs and the rays differ in length");
  TraceOptions o;
  o.method = method_of(a, method);
  o.threads = uint32_t(threads);
  trace(a, {reinterpret_cast<const Ray*>(rays.data()), rays.shape(0)},
        {reinterpret_cast<Hit*>(hits.data()), hits.shape(0)}, o);
}

}  // namespace

Method parse_python_method(const std::string& id, bool traced) {
  Method m{};
  try {
    m = parse_method(id);
  } catch (const Error&) {
    throw nb::value_error(
        ("unknown method '" + id + "' (valid: " + valid_method_list(traced) + ")").c_str());
  }
  if (traced && !runs_on(m, Device::Cpu))
    throw nb::value_error(("method '" + id +
                           "' runs on the GPU only; the Python module traces on the CPU (valid: " +
                           valid_method_list(true) + ")")
                              .c_str());
  return m;
}

void bind_accel(nb::module_& m) {
  nb::class_<Accel>(m, "Accel", "A scene's BVH and the traversal layouts of its methods.")
      .def_prop_ro("builder", [](const Accel& a) { return std::string(builder_id(a.builder)); })
      .def_prop_ro("triangle_count", [](const Accel& a) { return a.triangle_count; })
      .def_prop_ro(
          "nodes", [](const Accel& a) { return a.stats.nodes; }, "Nodes of the build tree.")
      .def_prop_ro("leaves", [](const Accel& a) { return a.stats.leaves; })
      .def_prop_ro("depth", [](const Accel& a) { return a.stats.depth; })
      .def_prop_ro(
          "refs", [](const Accel& a) { return a.stats.refs; },
          "Triangle references in the leaves (more than triangles after spatial splits).")
      .def_prop_ro("max_leaf_refs", [](const Accel& a) { return a.stats.max_leaf_refs; })
      .def_prop_ro("sah_cost", [](const Accel& a) { return a.stats.sah_cost; })
      .def_prop_ro(
          "epo", [](const Accel& a) { return a.stats.epo; }, "0 unless built with epo.")
      .def_prop_ro(
          "build_ms", [](const Accel& a) { return a.stats.build_ms; },
          "Wall time of the tree build (layouts not counted).")
      .def_prop_ro(
          "peak_bytes", [](const Accel& a) { return a.stats.peak_bytes; },
          "The builder's peak working memory.")
      .def_prop_ro("methods", &available_methods, "Ids of the methods this accel can trace.")
      .def_prop_ro(
          "auto_method",
          [](const Accel& a) { return std::string(method_id(choose_method(a, WideIsa::Auto).method)); },
          "The method \"auto\" traces this accel with here (choose_method, docs/methods.md).")
      .def_prop_ro(
          "auto_reason",
          [](const Accel& a) { return std::string(choose_method(a, WideIsa::Auto).reason); },
          "The reason of auto's rule row for auto_method.")
      .def(
          "layout_nodes",
          [](const Accel& a, const std::string& id) {
            return a.layout_nodes(parse_python_method(id, false));
          },
          nb::arg("method"), "Nodes of the layout the method traverses.")
      .def(
          "layout_bytes",
          [](const Accel& a, const std::string& id) {
            return a.layout_bytes(parse_python_method(id, false));
          },
          nb::arg("method"), "Bytes of the layout the method traverses (triangles not counted).")
      .def_prop_ro(
          "raycode_sib_unavailable",
          [](const Accel& a) { return a.layouts[Layout::RaycodeSib].unavailable; },
          "Why raycode-sib is missing from a tree past its limits, else empty.");
  m.def("build", &build, nb::arg("scene"), nb::arg("builder") = "sah", nb::arg("threads") = 0,
        nb::arg("methods") = nb::none(), nb::arg("epo") = false,
        "Builds the BVH (builder sah, sbvh or median; threads 0 = all cores) and the layouts of "
        "`methods` (method ids; None = every method). Releases the GIL.");
  m.def("trace_into", &trace_into, nb::arg("accel"), nb::arg("rays").noconvert(),
        nb::arg("hits").noconvert(), nb::arg("counters").noconvert().none(), nb::arg("method"),
        nb::arg("mode"), nb::arg("threads"), nb::arg("seed"), nb::arg("validate"),
        "Traces rays (N, 8) float32 into hits (N, 4) float32 (rows of t, prim bits, u, v) and, "
        "when given, counters (N, 7) uint32 (node_visits, box_tests, tri_tests, parent_steps, "
        "box_beside, box_behind, box_beyond). validate: ValueError for the first ray that "
        "cannot be traced; else such rays are misses. Releases the GIL; Ctrl-C raises "
        "KeyboardInterrupt between chunks (65536 rays, then about 0.25 s each).");
  m.def("trace_unchunked", &trace_unchunked, nb::arg("accel"), nb::arg("rays").noconvert(),
        nb::arg("hits").noconvert(), nb::arg("method"), nb::arg("threads"),
        "For benchmarks: the library's trace() in one call (closest hits), without checks or "
        "chunks and with the GIL held.");
  m.def("method_ids", &cpu_method_ids, "Every method id the CPU tracer runs, brute first.");
  m.def(
      "method_family",
      [](const std::string& id) {
        return std::string(method_family(parse_python_method(id, false)));
      },
      nb::arg("method"));
  m.def(
      "method_info",
      [](const std::string& id) {
        const MethodInfo i = method_info(parse_python_method(id, false));
        nb::dict d;
        d["family"] = std::string(i.family);
        d["layout"] = std::string(i.layout);
        d["width"] = i.width;
        d["order"] = std::string(i.order);
        d["state"] = std::string(i.state);
        d["state_bytes"] = i.state_bytes;
        d["stackless"] = i.stackless;
        d["runs"] = std::string(i.runs);
        return d;
      },
      nb::arg("method"),
      "The columns of a method's row of the method table (docs/methods.md), as results.json's "
      "method_info holds them.");
  m.def(
      "all_method_ids",
      [] {
        std::vector<std::string> v;
        for (Method mm : all_methods()) v.emplace_back(method_id(mm));
        return v;
      },
      "Every method id of the table, brute first (GPU-only ones included).");
  m.attr("MAX_THREADS") = kMaxThreads;
  m.attr("TRACE_CHUNK") = kChunk;
}

}  // namespace raycode::python
