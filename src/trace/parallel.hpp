#pragma once
// The one loop over a batch (rays, points) on `threads` threads with oneTBB: the CPU tracer and
// the point and all-hits queries use it alike. Host only.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <cstddef>
#include <cstdint>

namespace raycode {

// Runs body(begin, end) over [0, n) on `threads` threads (0 = all); one thread runs inline.
template <class Body>
void parallel_over(size_t n, uint32_t threads, Body&& body) {
  if (threads == 1 || n < 64) {
    body(size_t(0), n);
    return;
  }
  auto run = [&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 256),
                      [&](const tbb::blocked_range<size_t>& r) { body(r.begin(), r.end()); });
  };
  if (threads == 0) {
    run();
  } else {
    tbb::task_arena arena(static_cast<int>(threads));
    arena.execute(run);
  }
}

}  // namespace raycode
