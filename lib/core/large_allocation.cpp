#include "tsubu/core/large_allocation.hpp"

#include <cstdint>
#include <mutex>
#include <new>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace tsubu {

namespace {

constexpr std::size_t kHugePage = std::size_t(2) << 20;

std::size_t round_up(std::size_t n, std::size_t to) {
  return (n + to - 1) / to * to;
}

#if defined(__linux__) && defined(MADV_HUGEPAGE)
// Blocks released lately, kept mapped for the next allocation of the same
// (rounded) size: the buffers of one frame are those of the next, and a
// kept block's pages are already there (no fault, no zeroing by the kernel:
// about 2 ms of kernel time per 512^2 particle frame, docs/particles.md).
// Most recent last; at most kKeepBlocks blocks of at most kKeepBlockBytes,
// kKeepBytes in all, the oldest unmapped first. Never destroyed, so that a
// block freed during static destruction still finds it.
struct KeptBlocks {
  static constexpr std::size_t kKeepBlocks = 8;
  static constexpr std::size_t kKeepBlockBytes = std::size_t(32) << 20;
  static constexpr std::size_t kKeepBytes = std::size_t(64) << 20;
  struct Block {
    void* p;
    std::size_t size;
  };
  std::mutex mutex;
  std::vector<Block> blocks;
  std::size_t bytes = 0;

  static KeptBlocks& instance() {
    static KeptBlocks* k = new KeptBlocks;
    return *k;
  }
  void* take(std::size_t size) {
    if (size > kKeepBlockBytes) return nullptr;
    std::lock_guard<std::mutex> lock(mutex);
    for (std::size_t i = blocks.size(); i-- > 0;)
      if (blocks[i].size == size) {
        void* p = blocks[i].p;
        blocks.erase(blocks.begin() + std::ptrdiff_t(i));
        bytes -= size;
        return p;
      }
    return nullptr;
  }
  // False when the block is too large to keep (the caller unmaps it).
  bool keep(void* p, std::size_t size) {
    if (size > kKeepBlockBytes) return false;
    std::vector<Block> evicted;
    {
      std::lock_guard<std::mutex> lock(mutex);
      while (!blocks.empty() && (blocks.size() >= kKeepBlocks || bytes + size > kKeepBytes)) {
        evicted.push_back(blocks.front());
        bytes -= blocks.front().size;
        blocks.erase(blocks.begin());
      }
      blocks.push_back({p, size});
      bytes += size;
    }
    for (const Block& b : evicted) munmap(b.p, b.size);
    return true;
  }
};
#endif

}  // namespace

void* allocate_large(std::size_t bytes, std::size_t align) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  if (bytes >= kLargeAllocation && align <= kHugePage) {
    const std::size_t size = round_up(bytes, kHugePage);
    if (void* kept = KeptBlocks::instance().take(size)) return kept;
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
    const std::size_t size = round_up(bytes, kHugePage);
    if (!KeptBlocks::instance().keep(p, size)) munmap(p, size);
    return;
  }
#endif
  ::operator delete(p, std::align_val_t(align));
}

}  // namespace tsubu
