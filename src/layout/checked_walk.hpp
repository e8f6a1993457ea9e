#pragma once
// The structural check every layout's validate() shares (host only): a depth-first walk from
// node 0 in which every index is in range, every node is reached exactly once, the depth stays
// within kMaxDepth, and at the end every node has been reached (but `unreached_ok`, the padding
// node of the paired layouts). visit(k, push) checks node k and calls push(child) per child.
#include <fmt/format.h>

#include <cstdint>
#include <vector>

#include "raycode/core/error.hpp"
#include "raycode/layout/limits.hpp"

namespace raycode {

inline constexpr uint32_t kNoUnreachedNode = 0xFFFFFFFFu;

template <class Visit>
void checked_walk(size_t node_count, const char* what, uint32_t unreached_ok, Visit&& visit) {
  if (node_count == 0) return;
  std::vector<uint8_t> seen(node_count, 0);
  struct Item {
    uint32_t node, depth;
  };
  std::vector<Item> todo{{0, 1}};
  while (!todo.empty()) {
    // Not a structured binding: clang 14 (the fuzz preset) cannot capture one in the lambda below.
    const uint32_t k = todo.back().node, depth = todo.back().depth;
    todo.pop_back();
    if (k >= node_count) throw Error(fmt::format("{}: node index {} out of range", what, k));
    if (seen[k]++) throw Error(fmt::format("{}: node {} reached twice", what, k));
    if (k == unreached_ok) throw Error(fmt::format("{}: the padding node is referenced as a child", what));
    if (depth > kMaxDepth) throw Error(fmt::format("{}: depth exceeds the limit of {}", what, kMaxDepth));
    visit(k, [&](uint32_t child) { todo.push_back({child, depth + 1}); });
  }
  for (size_t k = 0; k < node_count; ++k)
    if (!seen[k] && k != unreached_ok) throw Error(fmt::format("{}: node {} unreachable", what, k));
}

// The padding node of a paired layout of `node_count` nodes (none for a lone root leaf).
inline uint32_t padding_node_of(size_t node_count) {
  return node_count > 1 ? kPaddingNode : kNoUnreachedNode;
}

}  // namespace raycode
