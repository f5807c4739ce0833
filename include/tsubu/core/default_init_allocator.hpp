// Storage that starts uninitialised and lives on huge pages when it is large.
//
// DefaultInitAllocator default-initialises: a std::vector of scalars or GLM
// vectors made with it and sized with vector(n) or resize(n) starts
// uninitialised instead of zero-filled, so a buffer of hundreds of megabytes
// is first touched by the code that fills it (an importer's read, a parallel
// loop), not zeroed on one thread beforehand. Large blocks come from
// allocate_large (huge pages: far fewer page faults). vector(n, value) and
// resize(n, value) fill as usual.
#pragma once

#include <cstddef>
#include <memory>
#include <new>
#include <utility>
#include <vector>

#include "tsubu/core/large_allocation.hpp"

namespace tsubu {

template <class T>
struct DefaultInitAllocator : std::allocator<T> {
  template <class U>
  struct rebind {
    using other = DefaultInitAllocator<U>;
  };
  DefaultInitAllocator() = default;
  template <class U>
  DefaultInitAllocator(const DefaultInitAllocator<U>&) noexcept {}
  T* allocate(std::size_t n) {
    if (n > std::size_t(-1) / sizeof(T)) throw std::bad_array_new_length();
    return static_cast<T*>(allocate_large(n * sizeof(T), alignof(T)));
  }
  void deallocate(T* p, std::size_t n) noexcept { deallocate_large(p, n * sizeof(T), alignof(T)); }
  template <class U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};

// The compositor's per-frame buffers.
template <class T>
using FrameVector = std::vector<T, DefaultInitAllocator<T>>;

// Asks a constructor to leave its elements uninitialised: the caller
// overwrites every element before reading it.
struct Uninitialized {};

}  // namespace tsubu
