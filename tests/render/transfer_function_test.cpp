#include "tsubu/render/transfer_function.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace tsubu {
namespace {

TEST(TransferFunction, InterpolatesControlPoints) {
  TransferFunction tf({{0.0f, {0, 0, 0}}, {1.0f, {1, 0.5f, 0}}},
                      {{0.0f, 0.0f}, {0.5f, 1.0f}, {1.0f, 0.0f}}, 257);
  tf.set_range(10.0f, 20.0f);
  EXPECT_NEAR(tf.sample(15.0f).r, 0.5f, 1e-5f);
  EXPECT_NEAR(tf.sample(15.0f).a, 1.0f, 1e-5f);
  EXPECT_NEAR(tf.sample(12.5f).a, 0.5f, 1e-5f);
  // Clamped outside the range.
  EXPECT_NEAR(tf.sample(100.0f).r, 1.0f, 1e-6f);
  EXPECT_NEAR(tf.sample(-100.0f).a, 0.0f, 1e-6f);
}

TEST(TransferFunction, NaNIsTransparentBlack) {
  const TransferFunction tf;
  const glm::vec4 c = tf.sample(std::numeric_limits<float>::quiet_NaN());
  EXPECT_EQ(c, glm::vec4(0.0f));
}

TEST(TransferFunction, MaxOpacityOverInterval) {
  TransferFunction tf({{0.0f, {1, 1, 1}}},
                      {{0.0f, 0.0f}, {0.6f, 0.0f}, {0.8f, 1.0f}, {1.0f, 0.0f}});
  EXPECT_EQ(tf.max_opacity_normalized(0.0f, 0.5f), 0.0f);
  EXPECT_GT(tf.max_opacity_normalized(0.5f, 0.7f), 0.0f);
  EXPECT_NEAR(tf.max_opacity_normalized(0.0f, 1.0f), 1.0f, 1e-2f);
}

TEST(TransferFunction, PresetsAndValidation) {
  for (auto p : {ColorMapPreset::Rainbow, ColorMapPreset::CoolWarm, ColorMapPreset::Viridis,
                 ColorMapPreset::Grayscale}) {
    const TransferFunction tf = TransferFunction::preset(p);
    EXPECT_FALSE(tf.validate().has_value());
    EXPECT_EQ(tf.resolution(), 256);
  }
  TransferFunction bad;
  bad.set_range(0.0f, std::numeric_limits<float>::infinity());
  EXPECT_TRUE(bad.validate().has_value());
}

TEST(TransferFunction, CoincidentControlPointsMakeAStep) {
  TransferFunction tf({{0.0f, {0, 0, 0}}}, {{0.0f, 0.0f}, {0.5f, 0.0f}, {0.5f, 1.0f}, {1.0f, 1.0f}},
                      1001);
  EXPECT_NEAR(tf.sample_normalized(0.49f).a, 0.0f, 1e-6f);
  EXPECT_NEAR(tf.sample_normalized(0.51f).a, 1.0f, 1e-6f);
}

}  // namespace
}  // namespace tsubu
