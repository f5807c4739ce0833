#include "tsubu/core/large_allocation.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>

#include "core/raw_buffer.hpp"
#include "tsubu/render/framebuffer.hpp"

namespace tsubu {
namespace {

bool aligned_to(const void* p, std::size_t a) {
  return reinterpret_cast<std::uintptr_t>(p) % a == 0;
}

TEST(LargeAllocation, SmallBlocksHonourTheirAlignment) {
  for (std::size_t align : {std::size_t(4), std::size_t(16), std::size_t(64)}) {
    void* p = allocate_large(1000, align);
    ASSERT_NE(p, nullptr);
    EXPECT_TRUE(aligned_to(p, align));
    std::memset(p, 0xAB, 1000);
    deallocate_large(p, 1000, align);
  }
}

TEST(LargeAllocation, LargeBlocksAreWritableAndHugePageAligned) {
  // An odd size just above the threshold: the block is rounded up inside,
  // and every byte asked for is usable.
  const std::size_t bytes = kLargeAllocation + 12345;
  auto* p = static_cast<unsigned char*>(allocate_large(bytes, 16));
  ASSERT_NE(p, nullptr);
  EXPECT_TRUE(aligned_to(p, 16));
#if defined(__linux__)
  EXPECT_TRUE(aligned_to(p, std::size_t(2) << 20));
#endif
  std::memset(p, 0x5A, bytes);
  EXPECT_EQ(p[0], 0x5A);
  EXPECT_EQ(p[bytes - 1], 0x5A);
  deallocate_large(p, bytes, 16);
  deallocate_large(nullptr, bytes, 16);  // a no-op, like delete of null
}

// A frame's buffers are the next frame's: a released large block comes back
// for the same rounded size (its pages already there), not for another size.
TEST(LargeAllocation, ReleasedBlocksServeTheNextAllocationOfTheirSize) {
#if defined(__linux__)
  const std::size_t mib = std::size_t(1) << 20;
  auto* a = static_cast<unsigned char*>(allocate_large(6 * mib, 16));
  auto* b = static_cast<unsigned char*>(allocate_large(6 * mib + 100, 16));  // rounds to 8 MiB
  std::memset(a, 1, 6 * mib);
  std::memset(b, 2, 6 * mib + 100);
  deallocate_large(a, 6 * mib, 16);
  deallocate_large(b, 6 * mib + 100, 16);
  auto* c = static_cast<unsigned char*>(allocate_large(7 * mib, 64));  // 8 MiB: b's block
  EXPECT_EQ(c, b);
  EXPECT_EQ(c[0], 2);                                                  // kept, not fresh
  auto* d = static_cast<unsigned char*>(allocate_large(5 * mib, 16));  // 6 MiB: a's block
  EXPECT_EQ(d, a);
  auto* e = static_cast<unsigned char*>(allocate_large(5 * mib, 16));  // none kept: fresh
  EXPECT_NE(e, a);
  std::memset(e, 3, 5 * mib);
  deallocate_large(c, 7 * mib, 64);
  deallocate_large(d, 5 * mib, 16);
  deallocate_large(e, 5 * mib, 16);
#endif
}

TEST(LargeAllocation, AnImpossibleSizeThrowsBadAlloc) {
  EXPECT_THROW(allocate_large(std::size_t(1) << 62, 16), std::bad_alloc);
}

TEST(LargeAllocation, FrameVectorAndRawBufferUseIt) {
  FrameVector<glm::vec4> v(kLargeAllocation / sizeof(glm::vec4) + 3);
  v.back() = glm::vec4(1.0f);
  v.resize(10);  // shrinking keeps the block; growing past it reallocates
  v.resize(kLargeAllocation / 8);
  EXPECT_EQ(v.size(), kLargeAllocation / 8);

  detail::RawBuffer<std::uint32_t> a(kLargeAllocation / 4 + 1);
  a[a.size() - 1] = 7u;
  detail::RawBuffer<std::uint32_t> b(std::move(a));
  EXPECT_EQ(b.size(), kLargeAllocation / 4 + 1);
  EXPECT_EQ(b[b.size() - 1], 7u);
  EXPECT_EQ(a.size(), 0u);
  EXPECT_EQ(a.data(), nullptr);
  a = std::move(b);
  EXPECT_EQ(a[a.size() - 1], 7u);
  a.resize(0);
  EXPECT_TRUE(a.empty());
}

}  // namespace
}  // namespace tsubu
