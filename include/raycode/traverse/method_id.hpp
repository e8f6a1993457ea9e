#pragma once
// The traversal methods: one table, RAYCODE_METHODS, from which the enum, the stable string
// ids (raycode/method.hpp), the layout each method traverses and every dispatch (the CPU
// tracer, the CUDA launcher) are made. Adding a method is one row here and its case in
// trace_ray. Plain C++, no std: the CUDA side includes it.
#include <cstdint>

#include "raycode/core/hd.hpp"

namespace raycode {

// X(Enum, "id", Layout, Runs): one row per method, in the order of all_methods() (brute first).
// Runs: Both (the CPU tracer and the CUDA kernels) or GpuOnly (a kernel whose design assumes
// SIMT warps; the CPU tracer refuses it, its header still runs on the host in tests).
#define RAYCODE_METHODS(X)                                                                         \
  X(Brute, "brute", None, Both)               /* every triangle; the reference for tests */      \
  X(StackDist, "stack-dist", Bvh32, Both)     /* child boxes at the parent, nearer first */      \
  X(StackAxis, "stack-axis", Bvh32, Both)     /* own box, children by sign along split axis */   \
  X(StackNaive, "stack-naive", Bvh32, Both)   /* own box, children pushed in fixed order */      \
  X(StackRandom, "stack-random", Bvh32, Both) /* own box, random order per push */               \
  X(SkipFixed, "skip-fixed", SkipFixed, Both) /* threaded layout, negative side first */         \
  X(SkipRandom, "skip-random", SkipRandom, Both) /* threaded layout, children shuffled */        \
  X(RaycodeAxis, "raycode-axis", RaycodeAxis, Both) /* ray-code node, mask from split axis */    \
  X(RaycodeGeo, "raycode-geo", RaycodeGeo, Both)    /* ray-code node, mask from centroids */     \
  X(Hapala, "hapala", RaycodeAxis, Both)      /* parent pointers, three-state automaton */       \
  X(RaycodeSib, "raycode-sib", RaycodeSib, Both) /* geo order, node holds its parent's mask */   \
  X(RaycodeTrail, "raycode-trail", RaycodeGeo, Both) /* geo order, 64-bit trail + parents */     \
  X(DistTrail, "dist-trail", RaycodeGeo, Both) /* stack-dist's order, pending/stale bits */      \
  X(DistTrailShort, "dist-trail-short", RaycodeGeo, Both) /* dist-trail, 6-entry short stack */  \
  X(GpuStackAila, "gpu-stack-aila", Aila64, GpuOnly) /* Aila-Laine while-while, 64-byte node */ \
  X(Wide4Stack, "wide4-stack", Wide4, Both)     /* 4-wide node, stack, nearest child first */    \
  X(Wide8Stack, "wide8-stack", Wide8, Both)     /* 8-wide node, stack, nearest child first */    \
  X(Wide4Raycode, "wide4-raycode", Wide4, Both) /* 4-wide, octant order, parent link, no stack */ \
  X(Wide8Raycode, "wide8-raycode", Wide8, Both) /* 8-wide, octant order, parent link, no stack */

enum class Method {
#define RAYCODE_METHOD_ENUM(name, id, layout, runs) name,
  RAYCODE_METHODS(RAYCODE_METHOD_ENUM)
#undef RAYCODE_METHOD_ENUM
};

#define RAYCODE_METHOD_COUNT(name, id, layout, runs) +1
inline constexpr uint32_t kMethodCount = 0 RAYCODE_METHODS(RAYCODE_METHOD_COUNT);
#undef RAYCODE_METHOD_COUNT

// The node arrays of an accel; each method traverses one (brute none).
enum class Layout : uint32_t {
  None, Bvh32, SkipFixed, SkipRandom, RaycodeAxis, RaycodeGeo,
  RaycodeSib,  // raycode-sib: RayCodeSibNode (layout/raycode_sib_node.hpp)
  Aila64,      // gpu-stack-aila: AilaNode, both child boxes in 64 bytes (layout/aila_node.hpp)
  Wide4,       // wide4-*: WideNode<4>, 128 bytes, and the leaf blocks (layout/wide_node.hpp)
  Wide8,       // wide8-*: WideNode<8>, 256 bytes, and the same leaf blocks
};

// Where a method can run (the Runs column), and the devices a tracer asks about.
enum class Runs : uint32_t { Both, GpuOnly };
enum class Device : uint32_t { Cpu, Gpu };

// True for the values of the table (a Method cast from an unchecked integer may be neither).
RAYCODE_HD constexpr bool is_known(Method m) { return uint32_t(m) < kMethodCount; }

// The layout method m traverses; Layout::None for brute and for an unknown value.
RAYCODE_HD constexpr Layout layout_of(Method m) {
  switch (m) {
#define RAYCODE_METHOD_LAYOUT(name, id, layout, runs) \
  case Method::name: return Layout::layout;
    RAYCODE_METHODS(RAYCODE_METHOD_LAYOUT)
#undef RAYCODE_METHOD_LAYOUT
  }
  return Layout::None;
}

// Where method m runs (Runs::Both for an unknown value: is_known reports that one).
RAYCODE_HD constexpr Runs runs_of(Method m) {
  switch (m) {
#define RAYCODE_METHOD_RUNS(name, id, layout, runs) \
  case Method::name: return Runs::runs;
    RAYCODE_METHODS(RAYCODE_METHOD_RUNS)
#undef RAYCODE_METHOD_RUNS
  }
  return Runs::Both;
}

// The methods of the wide layouts, and their width (0 for the binary ones).
RAYCODE_HD constexpr uint32_t wide_width(Method m) {
  return layout_of(m) == Layout::Wide4 ? 4u : layout_of(m) == Layout::Wide8 ? 8u : 0u;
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
#define RAYCODE_METHOD_CASE(name, id, layout, runs) \
  case Method::name: f(MethodTag<Method::name>{}); return true;
    RAYCODE_METHODS(RAYCODE_METHOD_CASE)
#undef RAYCODE_METHOD_CASE
  }
  return false;
}

}  // namespace raycode
