#pragma once
// Bit scans shared by CPU and GPU code.
#include <cstdint>

#include "raycode/core/hd.hpp"

namespace raycode {

// Index of the highest set bit of a non-zero 64-bit value.
RAYCODE_HD RAYCODE_FORCEINLINE uint32_t highest_bit(uint64_t x) {
#if defined(__CUDA_ARCH__)
  return 63u - uint32_t(__clzll(static_cast<long long>(x)));
#else
  return 63u - uint32_t(__builtin_clzll(x));
#endif
}

// Index of the lowest set bit of a non-zero 32-bit value.
RAYCODE_HD RAYCODE_FORCEINLINE uint32_t lowest_bit(uint32_t x) {
#if defined(__CUDA_ARCH__)
  return uint32_t(__ffs(int(x))) - 1u;
#else
  return uint32_t(__builtin_ctz(x));
#endif
}

// Index of the lowest set bit of a non-zero 64-bit value.
RAYCODE_HD RAYCODE_FORCEINLINE uint32_t lowest_bit64(uint64_t x) {
#if defined(__CUDA_ARCH__)
  return uint32_t(__ffsll(static_cast<long long>(x))) - 1u;
#else
  return uint32_t(__builtin_ctzll(x));
#endif
}

}  // namespace raycode
