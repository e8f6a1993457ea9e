#pragma once
// raycode's integer random generators, one definition for every user (procedural scenes, ray
// sets, the skip-random shuffle, stack-random's per-ray order). Integer arithmetic only, so the
// same seed gives the same numbers on every compiler, CPU and GPU.
#include <cstdint>

#include "raycode/core/hd.hpp"

namespace raycode {

// The increment of splitmix64: 2^64 / φ, odd.
inline constexpr uint64_t kSplitMixGamma = 0x9E3779B97F4A7C15ull;

// splitmix64 (Steele, Lea, Flood, "Fast splittable pseudorandom number generators", OOPSLA
// 2014) as a hash: x + γ through the MurmurHash3-style finaliser. A well-mixed 64-bit value per
// input, so per-item seeds do not depend on the order in which items are met.
RAYCODE_HD constexpr uint64_t splitmix64(uint64_t x) {
  x += kSplitMixGamma;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// The splitmix64 stream: state advances by γ, each output is the hash of the previous state.
// Output n (from 0) of a stream seeded with s is splitmix64(s + n·γ), so any element can be
// computed directly (splitmix64_at) without running the stream.
struct SplitMix64 {
  uint64_t state;
  RAYCODE_HD constexpr explicit SplitMix64(uint64_t seed) : state(seed) {}
  RAYCODE_HD constexpr uint64_t next() {
    const uint64_t out = splitmix64(state);
    state += kSplitMixGamma;
    return out;
  }
  // Uniform in [0, 1) from the top 53 bits.
  RAYCODE_HD constexpr double uniform() { return double(next() >> 11) * (1.0 / 9007199254740992.0); }
};

RAYCODE_HD constexpr uint64_t splitmix64_at(uint64_t seed, uint64_t n) {
  return splitmix64(seed + kSplitMixGamma * n);
}

// xorshift64 (Marsaglia, "Xorshift RNGs", 2003; shifts 13, 7, 17): 8 bytes of state, for a
// per-thread stream in a traversal loop. The state must not be 0 (0 is a fixed point), so a zero
// seed is replaced by a fixed odd constant.
struct XorShift64 {
  uint64_t state;
  RAYCODE_HD constexpr explicit XorShift64(uint64_t seed) : state(seed ? seed : 0x2545F4914F6CDD1Dull) {}
  RAYCODE_HD constexpr uint64_t next() {
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    return state;
  }
};

// PCG32 (O'Neill 2014: pcg32_srandom_r, pcg32_random_r): 64-bit LCG state, 32-bit output by
// xorshift-high and a random rotation. `initseq` picks one of 2^63 streams.
struct Pcg32 {
  uint64_t state = 0, inc = 1;
  RAYCODE_HD constexpr Pcg32(uint64_t initstate, uint64_t initseq) : inc((initseq << 1) | 1u) {
    next();
    state += initstate;
    next();
  }
  RAYCODE_HD constexpr uint32_t next() {
    const uint64_t old = state;
    state = old * 6364136223846793005ull + inc;
    const uint32_t xorshifted = uint32_t(((old >> 18u) ^ old) >> 27u);
    const uint32_t rot = uint32_t(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((32u - rot) & 31u));
  }
  // Uniform in [0, 1) from the top 24 bits.
  RAYCODE_HD constexpr float uniform() { return float(next() >> 8) * (1.f / 16777216.f); }
};

}  // namespace raycode
