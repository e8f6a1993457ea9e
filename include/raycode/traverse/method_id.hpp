#pragma once
// The traversal methods: one table, RAYCODE_METHODS, from which the enum, the stable string
// ids (raycode/method.hpp), the layout each method traverses and every dispatch (the CPU
// tracer, the CUDA launcher) are made. Adding a method is one row here and its case in
// trace_ray. Plain C++, no std: the CUDA side includes it.
#include <cstdint>

#include "raycode/core/hd.hpp"

namespace raycode {

// X(Enum, "id", Layout): one row per method, in the order of all_methods() (brute first).
#define RAYCODE_METHODS(X)                                                                         \
  X(Brute, "brute", None)               /* every triangle; the reference for tests */            \
  X(StackDist, "stack-dist", Bvh32)     /* child boxes at the parent, nearer child first */      \
  X(StackAxis, "stack-axis", Bvh32)     /* own box, children by the sign along the split axis */ \
  X(StackNaive, "stack-naive", Bvh32)   /* own box, children pushed in fixed order */            \
  X(StackRandom, "stack-random", Bvh32) /* own box, random order per push */                     \
  X(SkipFixed, "skip-fixed", SkipFixed) /* threaded layout, negative side first */               \
  X(SkipRandom, "skip-random", SkipRandom) /* threaded layout, children shuffled at build */     \
  X(RaycodeAxis, "raycode-axis", RaycodeAxis) /* ray-code node, mask from the split axis */      \
  X(RaycodeGeo, "raycode-geo", RaycodeGeo)    /* ray-code node, mask from child centroids */     \
  X(Hapala, "hapala", RaycodeAxis)      /* parent pointers, three-state automaton */             \
  X(RaycodeSib, "raycode-sib", RaycodeSib) /* geo order, each node holds its parent's mask */      \
  X(RaycodeTrail, "raycode-trail", RaycodeGeo) /* geo order, 64-bit trail + parent links */      \
  X(DistTrail, "dist-trail", RaycodeGeo) /* stack-dist's order, pending/stale bits per level */  \
  X(DistTrailShort, "dist-trail-short", RaycodeGeo) /* dist-trail behind a 6-entry short stack */

enum class Method {
#define RAYCODE_METHOD_ENUM(name, id, layout) name,
  RAYCODE_METHODS(RAYCODE_METHOD_ENUM)
#undef RAYCODE_METHOD_ENUM
};

#define RAYCODE_METHOD_COUNT(name, id, layout) +1
inline constexpr uint32_t kMethodCount = 0 RAYCODE_METHODS(RAYCODE_METHOD_COUNT);
#undef RAYCODE_METHOD_COUNT

// The node arrays of an accel; each method traverses one (brute none).
enum class Layout : uint32_t {
  None, Bvh32, SkipFixed, SkipRandom, RaycodeAxis, RaycodeGeo,
  RaycodeSib,  // raycode-sib: RayCodeSibNode (layout/raycode_sib_node.hpp)
};

// True for the values of the table (a Method cast from an unchecked integer may be neither).
RAYCODE_HD constexpr bool is_known(Method m) { return uint32_t(m) < kMethodCount; }

// The layout method m traverses; Layout::None for brute and for an unknown value.
RAYCODE_HD constexpr Layout layout_of(Method m) {
  switch (m) {
#define RAYCODE_METHOD_LAYOUT(name, id, layout) \
  case Method::name: return Layout::layout;
    RAYCODE_METHODS(RAYCODE_METHOD_LAYOUT)
#undef RAYCODE_METHOD_LAYOUT
  }
  return Layout::None;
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
#define RAYCODE_METHOD_CASE(name, id, layout) \
  case Method::name: f(MethodTag<Method::name>{}); return true;
    RAYCODE_METHODS(RAYCODE_METHOD_CASE)
#undef RAYCODE_METHOD_CASE
  }
  return false;
}

}  // namespace raycode
