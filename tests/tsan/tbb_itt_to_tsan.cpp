// oneTBB's synchronization told to ThreadSanitizer, for TSan builds only.
//
// The system oneTBB (libtbb.so) is not built with TSan, so TSan sees neither the hand-off of a
// task to a worker nor the end of a wait, and reports every access a task makes to data written
// before its fork (or read after its join) as a race. The library announces each of its
// synchronizations to an ITT collector (the interface Intel Inspector uses): it loads the
// library named by INTEL_LIBITTNOTIFY64 and, with INTEL_ITTNOTIFY_GROUPS=sync, calls
// __itt_sync_releasing(p) before a release on p and __itt_sync_acquired(p) after an acquire on
// p. The inline part of oneTBB (its headers: spawn, the end of a task, the wait) announces its
// own only when compiled with TBB_USE_PROFILING_TOOLS=2, which the tsan preset sets. This
// collector turns each announcement into the same edge for TSan, so TSan sees the happens-before
// order oneTBB establishes, not more; tests/tsan/suppressions.txt lists what it still misses.
// The other ITT entry points are left unresolved (oneTBB then skips them).
#include <sanitizer/tsan_interface.h>

extern "C" {

// Its presence selects the ITT loader's "version 1" protocol (every entry point by dlsym).
__attribute__((visibility("default"))) const char* __itt_api_version() {
  return "raycode-tsan";
}

__attribute__((visibility("default"))) void __itt_sync_releasing(void* addr) {
  __tsan_release(addr);
}

__attribute__((visibility("default"))) void __itt_sync_acquired(void* addr) {
  __tsan_acquire(addr);
}

}  // extern "C"
