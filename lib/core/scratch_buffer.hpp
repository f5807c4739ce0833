// A reusable, uninitialised buffer that only grows: scratch a renderer keeps
// from frame to frame, so that the first touch of fresh pages (tens of
// microseconds per 4 KiB page on a VM, docs/architecture.md) is paid on the
// first frame only. Storage from allocate_large (huge pages when large).
// Also advise_huge_pages for memory that must live in a std::vector.
// Internal to the library; only for trivially copyable T.
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <utility>

#include "tsubu/core/large_allocation.hpp"

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace tsubu::detail {

// Asks for transparent huge pages on the 2 MiB-aligned part of [p, p + bytes)
// before it is first touched. Only advice: without huge pages nothing changes.
inline void advise_huge_pages(void* p, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t kHuge = std::uintptr_t(2) << 20;
  const auto a = reinterpret_cast<std::uintptr_t>(p);
  const std::uintptr_t b = (a + kHuge - 1) & ~(kHuge - 1), e = (a + bytes) & ~(kHuge - 1);
  if (e > b) madvise(reinterpret_cast<void*>(b), e - b, MADV_HUGEPAGE);
#else
  (void)p;
  (void)bytes;
#endif
}

template <class T>
class ScratchBuffer {
  static_assert(std::is_trivially_copyable_v<T>);

 public:
  ScratchBuffer() = default;
  ScratchBuffer(const ScratchBuffer&) = delete;
  ScratchBuffer& operator=(const ScratchBuffer&) = delete;
  ~ScratchBuffer() { deallocate_large(data_, capacity_ * sizeof(T), alignof(T)); }

  // Room for at least n elements, uninitialised; growing drops the contents.
  T* reserve(std::size_t n) {
    if (n > capacity_) {
      // Slack, so that a frame a little larger than the last does not reallocate.
      const std::size_t cap = n + n / 8;
      T* p = static_cast<T*>(allocate_large(cap * sizeof(T), alignof(T)));
      deallocate_large(data_, capacity_ * sizeof(T), alignof(T));
      data_ = p;
      capacity_ = cap;
    }
    return data_;
  }
  T* data() { return data_; }
  const T* data() const { return data_; }
  std::size_t capacity() const { return capacity_; }

 private:
  T* data_ = nullptr;
  std::size_t capacity_ = 0;
};

}  // namespace tsubu::detail
