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
