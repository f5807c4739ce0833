// Accuracy of the structured-volume integrator against closed forms, and its
// convergence order in the step size (written up in docs/structured_volumes.md).
#include <cmath>

#include <gtest/gtest.h>

#include "render/volume_test_util.hpp"

namespace tsubu {
namespace {

using test::make_volume;
using test::pixel;

float centre_alpha(const StructuredVolumeObject& v, const TransferFunction& tf, float step,
                   glm::vec3 look_at, float height) {
  VolumeRenderParams p;
  p.transfer_function = tf;
  p.step_voxels = step;
  p.termination_alpha = 1.0f;
  const Image img = test::render_once(test::volume_scene(v, std::make_shared<RayCastingRenderer>(p),
                                                         test::ortho_down_z(look_at, height, 3)))
                        .image;
  return pixel(img, 1, 1).a;
}

// A slab of constant density crossed over L voxels: transmittance exp(-σL)
// with σ = -ln(1 - α) per voxel. The partial last step is integrated exactly,
// so the error is rounding at every step size (order: exact).
TEST(VolumeAccuracy, ConstantSlabTransmittanceIsExactAtEveryStep) {
  const auto v = make_volume({3, 3, 13}, [](int, int, int) { return 1.0; });
  const double alpha = 0.07, L = 12.0;
  const double expected = 1.0 - std::exp(std::log(1.0 - alpha) * L);
  for (float step : {4.0f, 2.0f, 1.0f, 0.7f, 0.5f, 0.25f, 0.125f, 0.0625f}) {
    const float a = centre_alpha(v, test::constant_tf(float(alpha)), step, {1, 1, 6}, 2.0f);
    EXPECT_NEAR(a, expected, 3e-6) << "step " << step;
  }
}

// A linear ramp v = z through an opacity linear in v: α(z) = 0.6 z / 16 per
// voxel. Transmittance T = exp(∫ ln(1 - α(z)) dz); the midpoint rule's error
// falls as Δt²: the measured order must be about 2.
TEST(VolumeAccuracy, LinearRampConvergesAtSecondOrder) {
  const auto v = make_volume({3, 3, 17}, [](int, int, int k) { return double(k); });
  TransferFunction tf({{0.0f, {1, 1, 1}}, {1.0f, {1, 1, 1}}}, {{0.0f, 0.0f}, {1.0f, 0.6f}}, 4096);
  // ∫_0^16 ln(1 - c z) dz with c = 0.6/16, in closed form: with u = 1 - c z,
  // ∫ ln u du / (-c) = -(u ln u - u) / c.
  const double c = 0.6 / 16.0;
  const auto F = [c](double z) {
    const double u = 1.0 - c * z;
    return -(u * std::log(u) - u) / c;
  };
  const double expected = 1.0 - std::exp(F(16.0) - F(0.0));
  double prev = 0.0;
  std::vector<double> orders;
  for (float step : {2.0f, 1.0f, 0.5f, 0.25f}) {
    const double e = std::abs(centre_alpha(v, tf, step, {1, 1, 8}, 2.0f) - expected);
    if (prev > 0.0) orders.push_back(std::log2(prev / e));
    prev = e;
    EXPECT_LT(e, 2e-3 * step * step + 2e-6) << "step " << step;
  }
  for (double o : orders) EXPECT_NEAR(o, 2.0, 0.3);
  RecordProperty("orders", std::to_string(orders[0]) + " " + std::to_string(orders[1]) + " " +
                               std::to_string(orders[2]));
}

TEST(VolumeAccuracy, VerySmallStepMatchesTheClosedForm) {
  const auto v = make_volume({3, 3, 4}, [](int, int, int k) { return double(k); });
  TransferFunction tf({{0.0f, {1, 1, 1}}, {1.0f, {1, 1, 1}}}, {{0.0f, 0.0f}, {1.0f, 0.6f}}, 4096);
  const double c = 0.6 / 3.0;
  const auto F = [c](double z) {
    const double u = 1.0 - c * z;
    return -(u * std::log(u) - u) / c;
  };
  const double expected = 1.0 - std::exp(F(3.0) - F(0.0));
  // 3000 samples per ray, float positions: still within 1e-4.
  EXPECT_NEAR(centre_alpha(v, tf, 1e-3f, {1, 1, 1.5f}, 2.0f), expected, 1e-4);
}

TEST(VolumeAccuracy, VeryLargeStepIsOneSampleAndStillExactForConstantDensity) {
  const auto v = make_volume({3, 3, 6}, [](int, int, int) { return 1.0; });
  // A step of 1e4 voxels: one partial sample per ray, with the exponent L/Δt₀.
  EXPECT_NEAR(centre_alpha(v, test::constant_tf(0.2f), 1e4f, {1, 1, 2.5f}, 2.0f),
              1.0 - std::pow(0.8, 5.0), 1e-5);
  // On a ramp: the single midpoint sample (value 2.5 of 5 here) decides.
  const auto ramp = make_volume({3, 3, 6}, [](int, int, int k) { return double(k); });
  TransferFunction tf({{0.0f, {1, 1, 1}}, {1.0f, {1, 1, 1}}}, {{0.0f, 0.0f}, {1.0f, 0.4f}});
  const float a = centre_alpha(ramp, tf, 1e4f, {1, 1, 2.5f}, 2.0f);
  EXPECT_NEAR(a, 1.0 - std::pow(1.0 - 0.2, 5.0), 1e-3);
}

}  // namespace
}  // namespace tsubu
