#pragma once
// RAYCODE_HD marks code compiled for both CPU and GPU (as pbrt-v4's PBRT_CPU_GPU).
// Headers that use it must not use std containers, exceptions or virtual calls.
#if defined(__CUDACC__)
#define RAYCODE_HD __host__ __device__
#define RAYCODE_FORCEINLINE __forceinline__
#else
#define RAYCODE_HD
#define RAYCODE_FORCEINLINE inline __attribute__((always_inline))
#endif
