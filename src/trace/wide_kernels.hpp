#pragma once
// The CPU tracer's code for the wide methods, one table per instruction set (WideIsa): each
// entry traces a run of rays with one method, hit mode and counting kind. The tables live in
// the translation units compiled for their ISA (wide_scalar.cpp, wide_avx2.cpp, wide_avx512.cpp).
#include <cstddef>

#include "raycode/trace.hpp"

namespace raycode {

// Traces rays[0, n) into hits (and counters, when the entry is a counting one).
using WideRunFn = void (*)(const TraceViews& v, const Ray* rays, Hit* hits, RayCounters* counters,
                           size_t n);

// The position of a wide method (wide_width != 0) among the wide methods, in table order; for
// any other m, the number of wide methods before it.
constexpr uint32_t wide_method_index(Method m) {
  uint32_t i = 0;
  for (uint32_t k = 0; k < uint32_t(m) && k < kMethodCount; ++k) i += wide_width(Method(k)) != 0;
  return i;
}
inline constexpr uint32_t kWideMethodCount = wide_method_index(Method(kMethodCount));

// fn[wide method][any-hit][counting]; the methods in table order (wide_method_index).
struct WideKernels {
  WideRunFn fn[kWideMethodCount][2][2];
};

// The table of each ISA; nullptr where this build has no code for it (not an x86-64 build).
const WideKernels* wide_kernels_scalar();
const WideKernels* wide_kernels_avx2();
const WideKernels* wide_kernels_avx512();

}  // namespace raycode
