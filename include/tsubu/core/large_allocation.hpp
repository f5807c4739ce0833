// Memory for large per-frame buffers (framebuffers, layer lists, projected
// points): a few megabytes or more, allocated and released every frame.
//
// Why not plain new: each fresh 4 KiB page costs a page fault when it is first
// touched, and on virtual machines a fault can cost tens of microseconds (33 µs
// measured on tsubu's 2-core CI machine, so a 16 MiB buffer took 135 ms to
// touch). Blocks of kLargeAllocation bytes or more are therefore mapped
// directly, aligned to 2 MiB, and marked for transparent huge pages, which cut
// that touch to 3.2 ms (docs/architecture.md). Smaller blocks use operator new.
// A released large block of up to 32 MiB stays mapped for the next allocation
// of the same rounded size (at most 8 blocks, 64 MiB in all, the oldest
// unmapped first): one frame's buffers become the next frame's without fresh
// pages. Its contents are whatever was left there.
#pragma once

#include <cstddef>

namespace tsubu {

inline constexpr std::size_t kLargeAllocation = std::size_t(4) << 20;

// Throws std::bad_alloc when the memory cannot be had. `align` must be a power
// of two; blocks of kLargeAllocation bytes or more are aligned to 2 MiB.
void* allocate_large(std::size_t bytes, std::size_t align);
// Releases a block from allocate_large with the same bytes and align.
void deallocate_large(void* p, std::size_t bytes, std::size_t align) noexcept;

}  // namespace tsubu
