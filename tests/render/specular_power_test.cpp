// The specular power shade() and its SIMD twin share (lib/render/specular_power.hpp):
// which shininess goes by squaring, and how far squaring is from std::pow.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "render/specular_power.hpp"

namespace tsubu {
namespace {

using detail::integer_power;
using detail::integer_shininess;
using detail::specular_power;

TEST(SpecularPower, OnlySmallNonNegativeIntegersGoBySquaring) {
  EXPECT_EQ(integer_shininess(0.0f), 0);
  EXPECT_EQ(integer_shininess(1.0f), 1);
  EXPECT_EQ(integer_shininess(20.0f), 20);
  EXPECT_EQ(integer_shininess(128.0f), 128);
  EXPECT_EQ(integer_shininess(129.0f), -1);
  EXPECT_EQ(integer_shininess(7.5f), -1);
  EXPECT_EQ(integer_shininess(20.000002f), -1);
  EXPECT_EQ(integer_shininess(-1.0f), -1);
  EXPECT_EQ(integer_shininess(std::numeric_limits<float>::quiet_NaN()), -1);
  EXPECT_EQ(integer_shininess(std::numeric_limits<float>::infinity()), -1);
}

TEST(SpecularPower, SquaringStaysWithinItsBoundOfPow) {
  // Relative error below n 2^-24 (each squaring doubles the error so far and
  // adds half an ulp); results below the normal range are compared absolutely.
  for (int n = 0; n <= detail::kMaxIntegerShininess; ++n)
    for (int i = 1; i <= 1000; ++i) {
      const float x = float(i) / 1000.0f;
      const double ref = std::pow(double(x), double(n));
      const float got = integer_power(x, n);
      ASSERT_NEAR(got, ref, ref * (n + 1) * std::ldexp(1.0, -24) + 1e-38)
          << "x " << x << " n " << n;
    }
  EXPECT_EQ(integer_power(0.3f, 0), 1.0f);
  EXPECT_EQ(integer_power(1.0f, 128), 1.0f);
  EXPECT_EQ(integer_power(0.5f, 20), std::ldexp(1.0f, -20));  // exact: powers of two
  EXPECT_EQ(integer_power(0.0f, 5), 0.0f);
}

TEST(SpecularPower, OtherShininessCallsPow) {
  EXPECT_EQ(specular_power(0.7f, 7.5f), std::pow(0.7f, 7.5f));
  EXPECT_EQ(specular_power(0.7f, 200.0f), std::pow(0.7f, 200.0f));
  EXPECT_EQ(specular_power(0.7f, 20.0f), integer_power(0.7f, 20));
}

}  // namespace
}  // namespace tsubu
