// The wide methods' AVX2 code: built with -mavx2 -mfma -mbmi -mbmi2 on x86-64 (CMakeLists.txt),
// run only where the CPU has them (best_wide_isa).
#if defined(__AVX2__)
#include "trace/wide_kernels_impl.hpp"
#include "trace/wide_simd.hpp"
#else
#include "trace/wide_kernels.hpp"
#endif

namespace raycode {

const WideKernels* wide_kernels_avx2() {
#if defined(__AVX2__)
  static const WideKernels k = make_wide_kernels<SimdWideOps>();
  return &k;
#else
  return nullptr;
#endif
}

}  // namespace raycode
