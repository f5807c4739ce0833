#include "tsubu/core/large_allocation.hpp"

#include <cstdint>
#include <new>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace tsubu {

namespace {

constexpr std::size_t kHugePage = std::size_t(2) << 20;

std::size_t round_up(std::size_t n, std::size_t to) {
  return (n + to - 1) / to * to;
}

}  // namespace

void* allocate_large(std::size_t bytes, std::size_t align) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  if (bytes >= kLargeAllocation && align <= kHugePage) {
    const std::size_t size = round_up(bytes, kHugePage);
    // Map one huge page more than needed, then cut the unaligned head and tail.
    const std::size_t mapped = size + kHugePage;
    void* raw = mmap(nullptr, mapped, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (raw == MAP_FAILED) throw std::bad_alloc();
    const auto start = reinterpret_cast<std::uintptr_t>(raw);
    const std::uintptr_t aligned = round_up(start, kHugePage);
    if (aligned > start) munmap(raw, aligned - start);
    const std::size_t tail = (start + mapped) - (aligned + size);
    if (tail > 0) munmap(reinterpret_cast<void*>(aligned + size), tail);
    void* p = reinterpret_cast<void*>(aligned);
    // Advice only: where huge pages are off, the block still works with small pages.
    madvise(p, size, MADV_HUGEPAGE);
    return p;
  }
#endif
  return ::operator new(bytes, std::align_val_t(align));
}

void deallocate_large(void* p, std::size_t bytes, std::size_t align) noexcept {
  if (!p) return;
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  if (bytes >= kLargeAllocation && align <= kHugePage) {
    munmap(p, round_up(bytes, kHugePage));
    return;
  }
#endif
  ::operator delete(p, std::align_val_t(align));
}

}  // namespace tsubu
