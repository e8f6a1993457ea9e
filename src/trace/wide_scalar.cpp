// The wide methods' portable scalar code (traverse/wide_ops.hpp), the fallback of every CPU.
#include "trace/wide_kernels_impl.hpp"

namespace raycode {

const WideKernels* wide_kernels_scalar() {
  static const WideKernels k = make_wide_kernels<ScalarWideOps>();
  return &k;
}

}  // namespace raycode
