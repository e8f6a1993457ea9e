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
  // Optional third sequence: the node records read, one entry per read, in the traversal's
  // own numbering; an entry with kFetchSameStep set is a further read of the step begun by the
  // entry before it (stack-dist and dist-trail read both child records when at a node). The
  // warp model (raycode/warp_model.hpp) replays it.
  uint32_t* fetched = nullptr;  // caller-owned, `fetch_capacity` entries
  uint32_t fetch_capacity = 0;
  uint32_t fetches = 0;         // entries recorded (may exceed fetch_capacity)
  // Stack traffic of the traversals with a per-ray stack: entries written and read, and the
  // deepest the stack got (entries). Stackless traversals leave them 0.
  uint32_t pushes = 0, pops = 0, depth = 0, peak_depth = 0;
  static constexpr uint32_t kFetchSameStep = 0x80000000u;
  RAYCODE_HD void record(uint32_t node) {
    if (size < capacity) tested[size] = node;
    ++size;
  }
  RAYCODE_HD void record_visit(uint32_t node) {
    if (visits < visit_capacity) visited[visits] = node;
    ++visits;
  }
  RAYCODE_HD void record_fetch(uint32_t entry) {
    if (fetches < fetch_capacity) fetched[fetches] = entry;
    ++fetches;
  }
  RAYCODE_HD void record_push() {
    ++pushes;
    if (++depth > peak_depth) peak_depth = depth;
  }
  RAYCODE_HD void record_pop() {
    ++pops;
    if (depth > 0) --depth;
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

// Called where a traversal reads a node record: record_fetch begins a step (one per node_visit),
// record_fetch_more adds a read to it. No-ops unless the kind is Recording.
template <class CountKind>
RAYCODE_HD RAYCODE_FORCEINLINE void record_fetch(Counters<CountKind>&, uint32_t) {}
RAYCODE_HD RAYCODE_FORCEINLINE void record_fetch(Counters<Recording>& ctr, uint32_t node) {
  ctr.record_fetch(node);
}
template <class CountKind>
RAYCODE_HD RAYCODE_FORCEINLINE void record_fetch_more(Counters<CountKind>&, uint32_t) {}
RAYCODE_HD RAYCODE_FORCEINLINE void record_fetch_more(Counters<Recording>& ctr, uint32_t node) {
  ctr.record_fetch(node | Counters<Recording>::kFetchSameStep);
}

// Called where a stack traversal writes or reads a stack entry; no-ops unless Recording.
template <class CountKind>
RAYCODE_HD RAYCODE_FORCEINLINE void record_push(Counters<CountKind>&) {}
RAYCODE_HD RAYCODE_FORCEINLINE void record_push(Counters<Recording>& ctr) { ctr.record_push(); }
template <class CountKind>
RAYCODE_HD RAYCODE_FORCEINLINE void record_pop(Counters<CountKind>&) {}
RAYCODE_HD RAYCODE_FORCEINLINE void record_pop(Counters<Recording>& ctr) { ctr.record_pop(); }

}  // namespace raycode
