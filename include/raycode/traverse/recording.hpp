#pragma once
// A third counting kind for tests and tools: Counting plus the sequence of nodes whose box was
// tested, in the traversal's own node numbering (map it through the layout's tree_node to
// compare layouts). The buffer is the caller's; entries past `capacity` are counted, not kept.
#include <cstdint>

#include "raycode/traverse/tags.hpp"

namespace raycode {

struct Recording {};

template <>
struct Counters<Recording> : Counters<Counting> {
  uint32_t* tested = nullptr;  // caller-owned, `capacity` entries
  uint32_t capacity = 0;
  uint32_t size = 0;           // tests recorded (may exceed capacity)
  // Optional second sequence: the nodes made current (visited), for the traversals that test
  // boxes at the parent (stack-dist, dist-trail), where tested and visited nodes differ.
  uint32_t* visited = nullptr;  // caller-owned, `visit_capacity` entries
  uint32_t visit_capacity = 0;
  uint32_t visits = 0;          // visits recorded (may exceed visit_capacity)
  RAYCODE_HD void record(uint32_t node) {
    if (size < capacity) tested[size] = node;
    ++size;
  }
  RAYCODE_HD void record_visit(uint32_t node) {
    if (visits < visit_capacity) visited[visits] = node;
    ++visits;
  }
};

// Called by the own-box traversals at every box test; a no-op unless the kind is Recording.
template <class CountKind>
RAYCODE_HD RAYCODE_FORCEINLINE void record_box_test(Counters<CountKind>&, uint32_t) {}
RAYCODE_HD RAYCODE_FORCEINLINE void record_box_test(Counters<Recording>& ctr, uint32_t node) {
  ctr.record(node);
}

// Called where a node is made current by the traversals that test boxes at the parent; a no-op
// unless the kind is Recording.
template <class CountKind>
RAYCODE_HD RAYCODE_FORCEINLINE void record_visit(Counters<CountKind>&, uint32_t) {}
RAYCODE_HD RAYCODE_FORCEINLINE void record_visit(Counters<Recording>& ctr, uint32_t node) {
  ctr.record_visit(node);
}

}  // namespace raycode
