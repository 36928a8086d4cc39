#pragma once
// CacheAlignedVector: a std::vector whose storage starts on a cache line (64 bytes), for the
// buffers the vector kernels stream through. With malloc's 16-byte alignment, where a buffer
// starts modulo 64 depended on the heap's history (even on the length of the program's path,
// which moves the loader's early allocations), and with it how many of the kernels' 64-byte
// loads split across two cache lines: the interleaved solves ran up to 20 % slower or faster
// from one binary name to another.
#include <cstddef>
#include <new>
#include <vector>

namespace imgiv {

template <typename T>
struct CacheAlignedAllocator {
  using value_type = T;
  static constexpr std::align_val_t kAlignment{64};
  CacheAlignedAllocator() = default;
  template <typename U>
  CacheAlignedAllocator(const CacheAlignedAllocator<U>&) noexcept {}
  T* allocate(std::size_t n) { return static_cast<T*>(::operator new(n * sizeof(T), kAlignment)); }
  void deallocate(T* p, std::size_t) noexcept { ::operator delete(p, kAlignment); }
  template <typename U>
  bool operator==(const CacheAlignedAllocator<U>&) const noexcept { return true; }
};

template <typename T>
using CacheAlignedVector = std::vector<T, CacheAlignedAllocator<T>>;

}  // namespace imgiv
