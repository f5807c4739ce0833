#include "tsubu/render/framebuffer.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace tsubu {
namespace {

TEST(Framebuffer, DepthTestKeepsNearest) {
  PassBuffer p(2, 1);
  p.write(0, 0, {1, 0, 0, 1}, 5.0f);
  p.write(0, 0, {0, 1, 0, 1}, 7.0f);
  p.write(0, 0, {0, 0, 1, 1}, 3.0f);
  EXPECT_EQ(p.color[0], glm::vec4(0, 0, 1, 1));
  EXPECT_EQ(p.depth[0], 3.0f);
  EXPECT_TRUE(std::isinf(p.depth[1]));
}

TEST(Framebuffer, TenThousandPassesAverageExactly) {
  // A pixel alternating between two 8-bit levels: the float sum of 10^4 such
  // values would drift; the double accumulator keeps the mean to 1e-12.
  PassBuffer pass(1, 1);
  AccumulationBuffer acc(1, 1);
  const float lo = 77.0f / 255.0f, hi = 78.0f / 255.0f;
  for (int i = 0; i < 10000; ++i) {
    pass.clear_rect(0, 0, 1, 1);
    pass.write(0, 0, {i % 4 == 0 ? hi : lo, 0.1f, 0.3f, 1.0f}, 1.0f);
    acc.add_rect(pass, 0, 0, 1, 1);
  }
  acc.passes = 10000;
  const Image img = acc.average({0, 0, 0, 1});
  const double expected = 0.25 * double(hi) + 0.75 * double(lo);
  EXPECT_NEAR(double(img.color[0].r), expected, 1e-7);
  EXPECT_NEAR(acc.sum[0].r / 10000.0, expected, 1e-12);
}

TEST(Framebuffer, BackgroundFillsUncoveredShare) {
  PassBuffer pass(1, 1);
  AccumulationBuffer acc(1, 1);
  pass.write(0, 0, {1, 1, 1, 1}, 1.0f);
  acc.add_rect(pass, 0, 0, 1, 1);
  pass.clear_rect(0, 0, 1, 1);
  acc.add_rect(pass, 0, 0, 1, 1);
  acc.passes = 2;
  const Image img = acc.average({0.0f, 0.0f, 1.0f, 1.0f});
  EXPECT_NEAR(img.color[0].r, 0.5f, 1e-6f);
  EXPECT_NEAR(img.color[0].b, 1.0f, 1e-6f);
  EXPECT_NEAR(img.color[0].a, 1.0f, 1e-6f);
}

TEST(Framebuffer, EightBitRoundingIsToNearestAndNaNSafe) {
  EXPECT_EQ(to_unorm8(0.0f), 0);
  EXPECT_EQ(to_unorm8(1.0f), 255);
  EXPECT_EQ(to_unorm8(0.5f / 255.0f - 1e-6f), 0);
  EXPECT_EQ(to_unorm8(0.5f / 255.0f + 1e-6f), 1);
  EXPECT_EQ(to_unorm8(127.49f / 255.0f), 127);
  EXPECT_EQ(to_unorm8(127.51f / 255.0f), 128);
  EXPECT_EQ(to_unorm8(std::numeric_limits<float>::quiet_NaN()), 0);
  EXPECT_EQ(to_unorm8(-3.0f), 0);
  EXPECT_EQ(to_unorm8(7.0f), 255);
}

}  // namespace
}  // namespace tsubu
