#include "tsubu/object/packed_point.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "tsubu/object/packed_normal.hpp"

namespace tsubu {
namespace {

TEST(PackedPoint, Rgb565RoundsToNearestLevel) {
  int worst_rb = 0, worst_g = 0;
  for (int v = 0; v < 256; ++v) {
    const glm::u8vec3 c(std::uint8_t(v), std::uint8_t(255 - v), std::uint8_t(v / 2));
    const glm::u8vec3 d = unpack_rgb565(pack_rgb565(c));
    worst_rb = std::max({worst_rb, std::abs(int(d.r) - int(c.r)), std::abs(int(d.b) - int(c.b))});
    worst_g = std::max(worst_g, std::abs(int(d.g) - int(c.g)));
  }
  EXPECT_LE(worst_rb, 4);  // half a 5-bit step: 255 / 31 / 2
  EXPECT_LE(worst_g, 2);   // half a 6-bit step
  EXPECT_GE(worst_rb, 3);  // and it really is 5 bits
  EXPECT_EQ(unpack_rgb565(pack_rgb565({0, 0, 0})), glm::u8vec3(0, 0, 0));
  EXPECT_EQ(unpack_rgb565(pack_rgb565({255, 255, 255})), glm::u8vec3(255, 255, 255));
}

TEST(PackedPoint, Normal16WithinOneDegreeAndZeroMeansNone) {
  double worst = 0.0;
  for (int i = 0; i < 2000; ++i) {
    // A spiral over the sphere, both hemispheres.
    const double z = 1.0 - 2.0 * (i + 0.5) / 2000.0, r = std::sqrt(1.0 - z * z);
    const double phi = 2.399963 * i;
    const glm::vec3 n(float(r * std::cos(phi)), float(r * std::sin(phi)), float(z));
    const glm::vec3 d = unpack_normal16(pack_normal16(n));
    const double c = std::clamp(double(glm::dot(n, d)), -1.0, 1.0);
    worst = std::max(worst, std::acos(c) * 180.0 / 3.14159265358979);
    ASSERT_NE(pack_normal16(n), 0u);
  }
  EXPECT_LT(worst, 1.0);
  EXPECT_GT(worst, 0.05);  // 8 bits, not 16
  EXPECT_EQ(pack_normal16(glm::vec3(0.0f)), 0u);
  EXPECT_EQ(pack_normal16(glm::vec3(NAN, 0.0f, 1.0f)), 0u);
  EXPECT_EQ(unpack_normal16(0), glm::vec3(0.0f));
}

TEST(PackedPoint, WordHoldsBoth) {
  const std::uint32_t w = pack_color_normal({200, 100, 50}, {0.0f, 0.0f, -1.0f});
  EXPECT_EQ(unpack_color(w), unpack_rgb565(pack_rgb565({200, 100, 50})));
  EXPECT_NEAR(unpack_normal_of(w).z, -1.0f, 1e-4f);
}

}  // namespace
}  // namespace tsubu
