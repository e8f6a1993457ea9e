#pragma once
// Host-side storage of node layouts: a std::vector whose data starts on a 64-byte cache line,
// so that with sibling pairs at even indices (kFirstPairIndex) both children of a node share
// one line. Host only.
#include <cstddef>
#include <new>
#include <vector>

namespace raycode {

template <class T>
struct CacheLineAllocator {
  using value_type = T;
  static constexpr std::align_val_t kAlign{64};
  CacheLineAllocator() = default;
  template <class U>
  CacheLineAllocator(const CacheLineAllocator<U>&) {}
  T* allocate(std::size_t n) { return static_cast<T*>(::operator new(n * sizeof(T), kAlign)); }
  void deallocate(T* p, std::size_t) { ::operator delete(p, kAlign); }
  template <class U>
  bool operator==(const CacheLineAllocator<U>&) const { return true; }
};

template <class T>
using NodeArray = std::vector<T, CacheLineAllocator<T>>;

}  // namespace raycode
