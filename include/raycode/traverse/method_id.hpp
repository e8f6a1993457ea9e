#pragma once
// The traversal methods: one table, RAYCODE_METHODS, from which the enum, the stable string
// ids (raycode/method.hpp), the layout each method traverses, the facts reports compare
// (family, width, child order, traversal state and its bytes) and every dispatch (the CPU
// tracer, the CUDA launcher) are made. Adding a method is one row here and its case in
// trace_ray. Plain C++, no std: the CUDA side includes it.
#include <cstdint>

#include "raycode/core/hd.hpp"
#include "raycode/layout/layout_id.hpp"
// The per-ray state bytes of the StateBytes column, each derived in its traversal's header.
#include "raycode/traverse/dist_trail.hpp"
#include "raycode/traverse/hapala.hpp"
#include "raycode/traverse/raycode.hpp"
#include "raycode/traverse/raycode_sib.hpp"
#include "raycode/traverse/raycode_trail.hpp"
#include "raycode/traverse/skip.hpp"
#include "raycode/traverse/stack_aila.hpp"
#include "raycode/traverse/stack_dist.hpp"
#include "raycode/traverse/stack_naive.hpp"
#include "raycode/traverse/wide_raycode.hpp"
#include "raycode/traverse/wide_stack.hpp"

namespace raycode {

// X(Enum, "id", Layout, Runs, Family, Width, Order, State, StateBytes): one row per method, in
// the order of all_methods() (brute first).
// Runs: Both (the CPU tracer and the CUDA kernels) or GpuOnly (a kernel whose design assumes
// SIMT warps; the CPU tracer refuses it, its header still runs on the host in tests).
// Family: the group a report puts it in. Width: children per node of its layout (0: no nodes).
// Order: how it orders a node's children (ChildOrder). State: what a ray keeps besides the
// current node to find the next one (TraversalState). StateBytes: the bytes of that state, the
// constant its traversal header derives from its own declarations (docs/methods.md).
#define RAYCODE_METHODS(X)                                                                         \
  /* every triangle; the reference for tests */                                                  \
  X(Brute, "brute", None, Both, Reference, 0, None, None, 0)                                      \
  /* child boxes at the parent, nearer first */                                                  \
  X(StackDist, "stack-dist", Bvh32, Both, Stack, 2, Distance, Stack, kStackDistStateBytes)        \
  /* own box, children by sign along split axis */                                               \
  X(StackAxis, "stack-axis", Bvh32, Both, Stack, 2, Axis, Stack, kStackOwnBoxStateBytes)          \
  /* own box, children pushed in fixed order */                                                  \
  X(StackNaive, "stack-naive", Bvh32, Both, Naive, 2, Fixed, Stack, kStackOwnBoxStateBytes)       \
  /* own box, random order per push */                                                           \
  X(StackRandom, "stack-random", Bvh32, Both, Naive, 2, Random, Stack, kStackRandomStateBytes)    \
  /* threaded layout, negative side first */                                                     \
  X(SkipFixed, "skip-fixed", SkipFixed, Both, Skip, 2, Fixed, SkipLinks, kSkipStateBytes)         \
  /* threaded layout, children shuffled */                                                       \
  X(SkipRandom, "skip-random", SkipRandom, Both, Skip, 2, Random, SkipLinks, kSkipStateBytes)     \
  /* ray-code node, mask from split axis */                                                      \
  X(RaycodeAxis, "raycode-axis", RaycodeAxis, Both, Raycode, 2, Axis, ParentLinks,               \
    kRaycodeStateBytes)                                                                            \
  /* ray-code node, mask from centroids */                                                       \
  X(RaycodeGeo, "raycode-geo", RaycodeGeo, Both, Raycode, 2, Geometry, ParentLinks,              \
    kRaycodeStateBytes)                                                                            \
  /* parent pointers, three-state automaton */                                                   \
  X(Hapala, "hapala", RaycodeAxis, Both, Automaton, 2, Axis, ParentLinks, kHapalaStateBytes)      \
  /* geo order, node holds its parent's mask */                                                  \
  X(RaycodeSib, "raycode-sib", RaycodeSib, Both, Raycode, 2, Geometry, ParentLinks,              \
    kRaycodeSibStateBytes)                                                                         \
  /* geo order, 64-bit trail + parents */                                                        \
  X(RaycodeTrail, "raycode-trail", RaycodeGeo, Both, Trail, 2, Geometry, Trail,                   \
    kRaycodeTrailStateBytes)                                                                       \
  /* stack-dist's order, pending/stale bits */                                                   \
  X(DistTrail, "dist-trail", RaycodeGeo, Both, Trail, 2, Distance, Trail, kDistTrailStateBytes)   \
  /* dist-trail, 6-entry short stack */                                                          \
  X(DistTrailShort, "dist-trail-short", RaycodeGeo, Both, Trail, 2, Distance, ShortStack,         \
    kDistTrailShortStateBytes)                                                                     \
  /* Aila-Laine while-while, 64-byte node */                                                     \
  X(GpuStackAila, "gpu-stack-aila", Aila64, GpuOnly, Stack, 2, Distance, Stack,                   \
    kStackAilaStateBytes)                                                                          \
  /* 4-wide node, stack, nearest child first */                                                  \
  X(Wide4Stack, "wide4-stack", Wide4, Both, Stack, 4, Distance, Stack, kWideStackStateBytes<4>)   \
  /* 8-wide node, stack, nearest child first */                                                  \
  X(Wide8Stack, "wide8-stack", Wide8, Both, Stack, 8, Distance, Stack, kWideStackStateBytes<8>)   \
  /* 4-wide, octant order, parent link, no stack */                                              \
  X(Wide4Raycode, "wide4-raycode", Wide4, Both, Raycode, 4, Geometry, ParentLinks,                \
    kWideRaycodeStateBytes<4>)                                                                     \
  /* 8-wide, octant order, parent link, no stack */                                              \
  X(Wide8Raycode, "wide8-raycode", Wide8, Both, Raycode, 8, Geometry, ParentLinks,                \
    kWideRaycodeStateBytes<8>)

enum class Method {
#define RAYCODE_METHOD_ENUM(name, id, ...) name,
  RAYCODE_METHODS(RAYCODE_METHOD_ENUM)
#undef RAYCODE_METHOD_ENUM
};

#define RAYCODE_METHOD_COUNT(...) +1
inline constexpr uint32_t kMethodCount = 0 RAYCODE_METHODS(RAYCODE_METHOD_COUNT);
#undef RAYCODE_METHOD_COUNT

// Where a method can run (the Runs column), and the devices a tracer asks about.
enum class Runs : uint32_t { Both, GpuOnly };
enum class Device : uint32_t { Cpu, Gpu };

// The vocabularies of the Family, Order and State columns (their ids: raycode/method.hpp).
enum class Family : uint32_t { Reference, Stack, Naive, Skip, Raycode, Trail, Automaton };
enum class ChildOrder : uint32_t { None, Distance, Axis, Geometry, Fixed, Random };
enum class TraversalState : uint32_t { None, Stack, ShortStack, Trail, ParentLinks, SkipLinks };

// One row of the table, past its enum and id.
struct MethodRow {
  Layout layout = Layout::None;
  Runs runs = Runs::Both;
  Family family = Family::Reference;
  uint32_t width = 0;
  ChildOrder order = ChildOrder::None;
  TraversalState state = TraversalState::None;
  uint32_t state_bytes = 0;
};

// The row of method m; a default row (brute's layout, no state) for an unknown value.
RAYCODE_HD constexpr MethodRow method_row(Method m) {
  switch (m) {
#define RAYCODE_METHOD_ROW(name, id, layout, runs, family, width, order, state, bytes)         \
  case Method::name:                                                                           \
    return {Layout::layout, Runs::runs,          Family::family,        width, ChildOrder::order, \
            TraversalState::state, uint32_t(bytes)};
    RAYCODE_METHODS(RAYCODE_METHOD_ROW)
#undef RAYCODE_METHOD_ROW
  }
  return {};
}

// True for the values of the table (a Method cast from an unchecked integer may be neither).
RAYCODE_HD constexpr bool is_known(Method m) { return uint32_t(m) < kMethodCount; }

// The layout method m traverses; Layout::None for brute and for an unknown value.
RAYCODE_HD constexpr Layout layout_of(Method m) { return method_row(m).layout; }

// Where method m runs (Runs::Both for an unknown value: is_known reports that one).
RAYCODE_HD constexpr Runs runs_of(Method m) { return method_row(m).runs; }

// Children per node of the layout method m traverses: 2 for the binary ones, 0 for brute.
RAYCODE_HD constexpr uint32_t width_of(Method m) { return method_row(m).width; }

// The width of the wide methods (more than two children per node); 0 for the others.
RAYCODE_HD constexpr uint32_t wide_width(Method m) { return width_of(m) > 2 ? width_of(m) : 0u; }

// Whether method m keeps no stack: its state is not a full stack (brute is not stackless).
RAYCODE_HD constexpr bool is_stackless(Method m) {
  const TraversalState s = method_row(m).state;
  return s != TraversalState::Stack && s != TraversalState::None;
}

// Whether method m runs on device d.
RAYCODE_HD constexpr bool runs_on(Method m, Device d) {
  return runs_of(m) == Runs::Both || d == Device::Gpu;
}

// A method as a type, for the compile-time dispatch below: MethodTag<M>::value == M.
template <Method M>
struct MethodTag {
  static constexpr Method value = M;
};

// Calls f(MethodTag<m>{}) with the run-time method m made a compile-time one, so that one
// template instance per method is made and chosen here, for every caller. Returns false
// (calling nothing) when m is not a method of the table; host callers turn that into the one
// error of raycode/method.hpp (throw_unknown_method).
template <class F>
bool dispatch_method(Method m, F&& f) {
  switch (m) {
#define RAYCODE_METHOD_CASE(name, ...) \
  case Method::name: f(MethodTag<Method::name>{}); return true;
    RAYCODE_METHODS(RAYCODE_METHOD_CASE)
#undef RAYCODE_METHOD_CASE
  }
  return false;
}

}  // namespace raycode
