#include "tsubu/mapper/particle_density.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "mapper/cell_by_cell_kernel.hpp"
#include "mapper/count_rounding.hpp"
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

// max_over computes its entries without floor and ceil: the same entries as
// first_entry and last_entry, at entry boundaries, between them, out of [0, 1]
// and in either order. Fails when the upper entry is truncated, not rounded up.
TEST(ParticleDensity, MaxOverLooksAtFirstToLastEntry) {
  TransferFunction tf;
  tf.set_opacities({{0.0f, 0.0f}, {0.3f, 0.0f}, {0.35f, 0.9f}, {0.4f, 0.0f}, {1.0f, 0.2f}});
  const ParticleDensityTable t(tf, 0.05f, 0.5f);
  const float last = float(t.size() - 1);
  std::vector<float> us = {-0.5f, 0.0f, 1.0f, 1.5f, std::nextafter(1.0f, 0.0f)};
  for (int i = 0; i < t.size(); ++i) {
    const float e = float(i) / last;
    us.insert(us.end(),
              {e, std::nextafter(e, 0.0f), std::nextafter(e, 1.0f), (float(i) + 0.5f) / last});
  }
  for (int k = 0; k < 500; ++k) us.push_back(to_unit_float(mix64(k)) * 1.2f - 0.1f);
  // The entries are floor and ceil of the scaled value, clamped to the table.
  for (const float u : us) {
    const float f = std::clamp(u, 0.0f, 1.0f) * last;
    ASSERT_EQ(t.first_entry(u), std::clamp(int(std::floor(f)), 0, t.size() - 1)) << u;
    ASSERT_EQ(t.last_entry(u), std::clamp(int(std::ceil(f)), 0, t.size() - 1)) << u;
  }
  int differs = 0;
  for (std::size_t a = 0; a < us.size(); a += 3)
    for (std::size_t b = 0; b < us.size(); b += 5) {
      const float lo = std::min(us[a], us[b]), hi = std::max(us[a], us[b]);
      const float want = t.max_over_entries(t.first_entry(lo), t.last_entry(hi));
      ASSERT_EQ(t.max_over(us[a], us[b]), want) << us[a] << " " << us[b];
      differs += want != t.max_over_entries(t.first_entry(lo), t.first_entry(hi));
    }
  EXPECT_GT(differs, 0);  // the test sees the upper entry's rounding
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

// The keys of cell_by_cell_sampling.hpp: the count's number is the top 24 bits
// of the cell's hash (RandomKey's hash before its dimension field), draw n the
// RandomKey of dimension n, a position's three coordinates the three 21-bit
// fields of one such hash.
TEST(ParticleDensity, CellRandomIsTheDocumentedRandomKey) {
  const detail::CellRandom base(detail::set_prefix(42, 3, 7), 123456789);
  detail::CellRandom r = base;
  const std::uint64_t cell_hash = hash_combine(
      hash_combine(hash_combine(mix64(42 ^ 0x243f6a8885a308d3ULL), (std::uint64_t{3} << 32) | 7),
                   0),
      123456789);
  EXPECT_EQ(base.count_uniform(), to_unit_float(cell_hash));
  RandomKey k{42, 3, 0, 7, 123456789, 0};
  for (std::uint32_t d = 1; d < 10; d += 2) {
    k.dimension = d;
    const std::uint64_t h = k.hash();
    const glm::vec3 q = r.next3();
    EXPECT_EQ(q.x, float(h >> 43) / 2097152.0f);
    EXPECT_EQ(q.y, float((h >> 22) & 0x1fffff) / 2097152.0f);
    EXPECT_EQ(q.z, float((h >> 1) & 0x1fffff) / 2097152.0f);
    EXPECT_LT(q.x, 1.0f);
    k.dimension = d + 1;
    EXPECT_EQ(r.next(), k.uniform());
  }
}

// The count pass's four-lane rounding (SSE2 pairs, and AVX2 where the CPU has
// it) gives the cell-by-cell counts, for counts at and around integers, tiny,
// large, zero, negative and NaN, and runs whose length is not a multiple of 4.
TEST(ParticleDensity, LaneRoundingMatchesTheCellByCellCounts) {
  std::vector<double> x;
  for (double base : {0.0, 1.0, 2.0, 7.0, 1000.0, 123456789.0})
    for (double d : {0.0, 1e-300, 1e-9, 0.25, 0.5, 0.75, 1.0 - 1e-12, -1e-12})
      x.push_back(base + d);
  x.push_back(-1.0);
  x.push_back(std::nan(""));
  for (int i = 0; i < 400; ++i) x.push_back(double(mix64(i) >> 40) / 4096.0);  // 0 .. 4096
  const std::uint64_t prefix = detail::set_prefix(3, 0, 1);
  std::vector<std::uint32_t> want(x.size()), got(x.size());
  detail::stochastic_round_run(prefix, 77, x.data(), x.size(), want.data(),
                               detail::LaneIsa::Scalar);
  for (std::size_t q = 0; q < x.size(); ++q)
    ASSERT_EQ(want[q], std::uint32_t(detail::stochastic_round(
                           x[q], detail::CellRandom(prefix, 77 + q).count_uniform())));
  std::vector<detail::LaneIsa> isas{detail::LaneIsa::Lanes};
  if (detail::best_lane_isa() == detail::LaneIsa::Avx2) isas.push_back(detail::LaneIsa::Avx2);
  for (detail::LaneIsa isa : isas)
    for (std::size_t len : {x.size(), x.size() - 1, std::size_t(3), std::size_t(0)}) {
      std::fill(got.begin(), got.end(), 12345u);
      detail::stochastic_round_run(prefix, 77, x.data(), len, got.data(), isa);
      for (std::size_t q = 0; q < len; ++q) ASSERT_EQ(got[q], want[q]) << q << " x " << x[q];
      for (std::size_t q = len; q < x.size(); ++q) ASSERT_EQ(got[q], 12345u);
    }
}

// ColorLookup::rgb8 (three channels in one SSE register) gives the bytes of
// unorm8 of each channel of the scalar lookup, the reference definition.
TEST(ParticleDensity, ColourBytesMatchTheScalarLookup) {
  std::vector<float> us{0.0f,
                        -0.0f,
                        1.0f,
                        -1.0f,
                        2.0f,
                        0.5f,
                        1e-30f,
                        1.0f - 1e-7f,
                        std::nanf(""),
                        std::numeric_limits<float>::infinity(),
                        -std::numeric_limits<float>::infinity()};
  for (int i = 0; i < 20000; ++i) us.push_back(float(mix64(i) >> 40) / 16777216.0f * 1.2f - 0.1f);
  for (ColorMapPreset preset : {ColorMapPreset::Rainbow, ColorMapPreset::CoolWarm,
                                ColorMapPreset::Viridis, ColorMapPreset::Grayscale})
    for (int resolution : {2, 3, 256}) {
      const TransferFunction tf = TransferFunction::preset(preset, resolution);
      const detail::ColorLookup lookup(tf);
      for (float u : us) {
        const glm::vec3 c = lookup(u);
        const std::uint32_t want = std::uint32_t(detail::unorm8(c.r)) |
                                   std::uint32_t(detail::unorm8(c.g)) << 8 |
                                   std::uint32_t(detail::unorm8(c.b)) << 16;
        ASSERT_EQ(lookup.rgb8(u), want) << "u " << u << " resolution " << resolution;
      }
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
