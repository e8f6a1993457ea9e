#pragma once
#include <cstdint>

namespace raycode {

// Limits shared by all builders and layouts; exceeding one is a raycode::Error.
inline constexpr uint32_t kMaxDepth = 64;      // stack size of the stack traversals
inline constexpr uint32_t kMaxLeafRefs = 255;  // ray-code node stores the count in 8 bits

// Node 1 of the standard and ray-code layouts is padding (never visited): sibling pairs start
// at even indices, so in an array starting on a cache line (core/node_array.hpp) both children
// of a node lie in one 64-byte line. A tree of one node (a root leaf) has no padding.
inline constexpr uint32_t kPaddingNode = 1;
inline constexpr uint32_t kFirstPairIndex = 2;

}  // namespace raycode
