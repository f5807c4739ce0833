#include "mapper/uniform_block.hpp"

#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "mapper/color_lookup.hpp"
#include "mapper/structured_cells.hpp"
#include "tsubu/core/random.hpp"

namespace tsubu {
namespace {

float hashed_float(std::uint64_t i, float lo, float hi) {
  return lo + (hi - lo) * float(mix64(i) >> 40) / 16777216.0f;
}

// A block of n particles with hashed keys, corners and corner values
// (including values outside [0, 1], as a transfer function's range allows).
std::unique_ptr<detail::UniformBlock> hashed_block(std::size_t n, std::uint64_t salt) {
  auto b = std::make_unique<detail::UniformBlock>();
  b->prefix = detail::set_prefix(salt, 0, 3);
  b->size = {0.5f, 1.25f, 3.0f};
  b->n = n;
  for (std::size_t q = 0; q < n; ++q) {
    b->cell[q] = mix64(salt + q) >> (q % 40);
    b->draw[q] = 1 + q % 5;
    for (int a = 0; a < 3; ++a) b->p0[a][q] = hashed_float(salt * 7 + q * 3 + a, -100.0f, 400.0f);
    for (int m = 0; m < 8; ++m) b->u[m][q] = hashed_float(salt * 11 + q * 8 + m, -0.2f, 1.2f);
  }
  return b;
}

// The block's scalar definition is the cell-by-cell one: draw d of the cell's
// CellRandom (the same as its d-th next3), AxisAlignedCells::sample's
// position and trilinear value.
TEST(UniformBlock, ScalarIsTheCellByCellSample) {
  const auto b = hashed_block(200, 5);
  std::vector<glm::vec3> pos(b->n);
  std::vector<float> value(b->n);
  detail::sample_uniform_block(*b, pos.data(), value.data(), detail::LaneIsa::Scalar);
  StructuredVolumeObject v;
  v.dims = {2, 2, 2};
  v.values = Array<float>(8, 0.0f);
  TransferFunction tf;
  const ParticleDensityTable rho(tf, 1.0f, 1.0f);
  const detail::AxisAlignedCells<float> cells(v, v.values.get_if<float>()->data(), {}, rho, {});
  for (std::size_t q = 0; q < b->n; ++q) {
    detail::AxisAlignedCells<float>::Cell cell;
    for (int m = 0; m < 8; ++m) cell.u[m] = b->u[m][q];
    cell.p0 = {b->p0[0][q], b->p0[1][q], b->p0[2][q]};
    cell.size = b->size;
    detail::CellRandom rng(b->prefix, b->cell[q]);
    glm::vec3 r{};
    for (std::uint64_t d = 0; d < b->draw[q]; ++d) r = rng.next3();
    const detail::PointSample s = cells.sample(cell, r, false);
    ASSERT_EQ(std::memcmp(&pos[q], &s.position, sizeof s.position), 0) << q;
    ASSERT_EQ(std::memcmp(&value[q], &s.u, sizeof s.u), 0) << q;
  }
}

// The SSE2 and AVX2 lanes give the scalar bits, for block sizes that are
// and are not multiples of the lanes' 8, and write nothing past the block.
TEST(UniformBlock, LanesMatchTheScalarBlock) {
  std::vector<detail::LaneIsa> isas{detail::LaneIsa::Lanes};
  if (detail::best_lane_isa() == detail::LaneIsa::Avx2) isas.push_back(detail::LaneIsa::Avx2);
  for (std::size_t n : {std::size_t(0), std::size_t(1), std::size_t(7), std::size_t(8),
                        std::size_t(13), std::size_t(255), detail::UniformBlock::kSize}) {
    const auto b = hashed_block(n, 17 + n);
    std::vector<glm::vec3> want(n + 1, glm::vec3(-7.0f)), got(n + 1);
    std::vector<float> want_u(n + 1, -7.0f), got_u(n + 1);
    detail::sample_uniform_block(*b, want.data(), want_u.data(), detail::LaneIsa::Scalar);
    for (detail::LaneIsa isa : isas) {
      std::fill(got.begin(), got.end(), glm::vec3(-7.0f));
      std::fill(got_u.begin(), got_u.end(), -7.0f);
      detail::sample_uniform_block(*b, got.data(), got_u.data(), isa);
      EXPECT_EQ(std::memcmp(got.data(), want.data(), got.size() * sizeof(glm::vec3)), 0)
          << "n " << n << " isa " << int(isa);
      EXPECT_EQ(std::memcmp(got_u.data(), want_u.data(), got_u.size() * sizeof(float)), 0)
          << "n " << n << " isa " << int(isa);
      EXPECT_EQ(got[n], glm::vec3(-7.0f));
      EXPECT_EQ(got_u[n], -7.0f);
    }
  }
}

// put_rgb8 (4-byte stores, locals for the table) writes rgb8's three bytes
// per value and nothing after the last.
TEST(UniformBlock, ColourRunIsRgb8PerValue) {
  std::vector<float> us{
      0.0f, 1.0f, 0.5f, std::nanf(""), -1.0f, 2.0f, std::numeric_limits<float>::infinity()};
  for (int i = 0; i < 1000; ++i) us.push_back(hashed_float(i, -0.1f, 1.1f));
  for (int resolution : {2, 3, 256}) {
    const TransferFunction tf = TransferFunction::preset(ColorMapPreset::Rainbow, resolution);
    const detail::ColorLookup lookup(tf);
    for (std::size_t n : {std::size_t(0), std::size_t(1), std::size_t(2), us.size()}) {
      std::vector<std::uint8_t> out(3 * n + 4, 0xab);
      lookup.put_rgb8(us.data(), n, out.data());
      for (std::size_t t = 0; t < n; ++t) {
        const std::uint32_t c = lookup.rgb8(us[t]);
        ASSERT_EQ(out[3 * t], std::uint8_t(c)) << t;
        ASSERT_EQ(out[3 * t + 1], std::uint8_t(c >> 8)) << t;
        ASSERT_EQ(out[3 * t + 2], std::uint8_t(c >> 16)) << t;
      }
      for (std::size_t t = 3 * n; t < out.size(); ++t) ASSERT_EQ(out[t], 0xab) << t;
    }
  }
}

}  // namespace
}  // namespace tsubu
