#include "tsubu/mapper/particle_density.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "mapper/cell_by_cell_kernel.hpp"
#include "tsubu/core/random.hpp"

namespace tsubu {
namespace {

TEST(ParticleDensity, FollowsTheFormula) {
  const float l = 0.1f, dt = 0.5f;
  const float rho = particle_density(0.2f, l, dt);
  EXPECT_NEAR(rho, -std::log(0.8) / (0.01 * 0.5), 1e-3 * rho);
  EXPECT_EQ(particle_density(0.0f, l, dt), 0.0f);
  EXPECT_EQ(particle_density(-0.5f, l, dt), 0.0f);
  EXPECT_EQ(particle_density(std::nanf(""), l, dt), 0.0f);
}

TEST(ParticleDensity, AlphaOneIsTheFiniteCap) {
  const float l = 0.1f, dt = 0.5f;
  const float cap = 1.0f / (l * l * l);
  for (float a : {1.0f, 0.9999999f, 0.999f, 2.0f, std::numeric_limits<float>::infinity()}) {
    const float rho = particle_density(a, l, dt);
    EXPECT_TRUE(std::isfinite(rho)) << a;
    EXPECT_NEAR(rho, cap, 1e-3f * cap) << a;
  }
  // Below the cap's opacity 1 - exp(-dt / l) the formula holds.
  const float a_cap = 1.0f - std::exp(-dt / l);
  EXPECT_LT(particle_density(0.9f * a_cap, l, dt), cap);
}

TEST(ParticleDensity, BadLengthOrStepThrows) {
  EXPECT_THROW(particle_density(0.5f, 0.0f, 1.0f), Error);
  EXPECT_THROW(particle_density(0.5f, 1.0f, -1.0f), Error);
  EXPECT_THROW(particle_density(0.5f, std::nanf(""), 1.0f), Error);
}

TEST(ParticleDensity, TableMaximumBoundsEveryValue) {
  TransferFunction tf;
  tf.set_opacities({{0.0f, 0.0f}, {0.3f, 0.0f}, {0.35f, 0.9f}, {0.4f, 0.0f}, {1.0f, 0.2f}});
  const ParticleDensityTable t(tf, 0.05f, 0.5f);
  EXPECT_FALSE(t.all_zero());
  for (int k = 0; k < 2000; ++k) {
    const float a = to_unit_float(mix64(2 * k)), b = to_unit_float(mix64(2 * k + 1));
    const float lo = std::min(a, b), hi = std::max(a, b);
    const float m = t.max_over(lo, hi);
    for (int s = 0; s <= 8; ++s) EXPECT_LE(t.at(lo + (hi - lo) * float(s) / 8.0f), m * 1.0001f);
  }
  EXPECT_EQ(t.max_over(0.0f, 0.29f), 0.0f);  // transparent: skippable
  EXPECT_EQ(t.at(std::nanf("")), 0.0f);
}

TEST(ParticleDensity, EmptyTransferFunctionIsAllZero) {
  TransferFunction tf;
  tf.set_constant_opacity(0.0f);
  EXPECT_TRUE(ParticleDensityTable(tf, 0.1f, 0.5f).all_zero());
}

TEST(ParticleDensity, LengthIsOnePixelAtTheBoxCentre) {
  Camera cam;
  cam.eye = {0, 0, 10};
  cam.center = {0, 0, 0};
  cam.fov_y_degrees = 30.0f;
  cam.width = cam.height = 100;
  Bounds b;
  b.extend(glm::vec3(-1.0f));
  b.extend(glm::vec3(1.0f));
  const float expect = 2.0f * std::tan(15.0f * 3.14159265f / 180.0f) * 10.0f / 100.0f;
  EXPECT_NEAR(particle_length(b, glm::mat4(1.0f), cam), expect, 1e-5f);
  EXPECT_NEAR(particle_length(b, glm::mat4(1.0f), cam, 2.0f), expect / 2.0f, 1e-5f);
  // An object scaled up by 2 in the world: its object-space pixel is half as long.
  EXPECT_NEAR(particle_length(b, glm::scale(glm::mat4(1.0f), glm::vec3(2.0f)), cam), expect / 2.0f,
              1e-5f);
  // A box centred behind the eye still gives a positive length.
  cam.eye = {0, 0, 0};
  cam.center = {0, 0, 1};
  Bounds behind;
  behind.extend(glm::vec3(-1, -1, -5));
  behind.extend(glm::vec3(1, 1, -3));
  EXPECT_GT(particle_length(behind, glm::mat4(1.0f), cam), 0.0f);
}

TEST(ParticleDensity, CellRandomIsTheDocumentedRandomKey) {
  const detail::CellRandom base(detail::set_prefix(42, 3, 7), 123456789);
  detail::CellRandom r = base;
  RandomKey k{42, 3, 0, 7, 123456789, 0};
  EXPECT_EQ(base.count_uniform(), k.uniform());
  for (std::uint32_t d = 1; d < 10; ++d) {
    k.dimension = d;
    EXPECT_EQ(r.next(), k.uniform());
  }
}

TEST(ParticleDensity, StochasticRoundingIsUnbiased) {
  double sum = 0.0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const std::uint64_t c = detail::stochastic_round(2.3, to_unit_float(mix64(i)));
    EXPECT_TRUE(c == 2 || c == 3);
    sum += double(c);
  }
  // sigma of the mean: sqrt(0.3 * 0.7 / n) = 0.0032.
  EXPECT_NEAR(sum / n, 2.3, 0.015);
  EXPECT_EQ(detail::stochastic_round(0.0, 0.0f), 0u);
  EXPECT_EQ(detail::stochastic_round(-1.0, 0.0f), 0u);
}

}  // namespace
}  // namespace tsubu
