// The wide methods' AVX-512 code: wide_simd.hpp built with AVX-512 F/VL/BW/DQ on x86-64
// (CMakeLists.txt), whose compares write mask registers; run only where the CPU has them.
#if defined(__AVX512F__) && defined(__AVX512VL__)
#include "trace/wide_kernels_impl.hpp"
#include "trace/wide_simd.hpp"
#else
#include "trace/wide_kernels.hpp"
#endif

namespace raycode {

const WideKernels* wide_kernels_avx512() {
#if defined(__AVX512F__) && defined(__AVX512VL__)
  static const WideKernels k = make_wide_kernels<SimdWideOps>();
  return &k;
#else
  return nullptr;
#endif
}

}  // namespace raycode
