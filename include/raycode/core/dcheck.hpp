#pragma once
// RAYCODE_DCHECK(cond): an invariant of the shared CPU/GPU code (a stack push within its
// capacity, a node or reference index within its array), checked where NDEBUG is not defined:
// the debug and sanitizer builds (the Release and RelWithDebInfo build types define NDEBUG, so
// there it compiles to nothing and `cond` is not evaluated). A failed check on the host prints
// "file:line: RAYCODE_DCHECK(cond) failed" to stderr and aborts, so a test (ctest, a death test,
// a sanitizer run) stops at the first broken invariant instead of reading out of bounds; on the
// device it is the CUDA assert. Bad input is never a DCHECK: it is a raycode::Error before any
// traversal runs (validate(), check_method).
#include "raycode/core/hd.hpp"

#if defined(NDEBUG)
#define RAYCODE_DCHECK_ON 0
#else
#define RAYCODE_DCHECK_ON 1
#endif

#if !RAYCODE_DCHECK_ON
// sizeof keeps the names in `cond` used (no unused-variable warnings) without evaluating it.
#define RAYCODE_DCHECK(cond) static_cast<void>(sizeof(cond))
#elif defined(__CUDA_ARCH__)
#include <cassert>
#define RAYCODE_DCHECK(cond) assert(cond)
#else
#include <cstdio>
#include <cstdlib>

namespace raycode::detail {

[[noreturn]] inline void dcheck_failed(const char* cond, const char* file, int line) {
  std::fprintf(stderr, "%s:%d: RAYCODE_DCHECK(%s) failed\n", file, line, cond);
  std::fflush(stderr);
  std::abort();
}

}  // namespace raycode::detail

#define RAYCODE_DCHECK(cond) \
  ((cond) ? static_cast<void>(0) : ::raycode::detail::dcheck_failed(#cond, __FILE__, __LINE__))
#endif
