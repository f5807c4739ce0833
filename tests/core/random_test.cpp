#include "tsubu/core/random.hpp"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace tsubu {
namespace {

// Pearson's chi-square statistic of `samples` in `bins` equal bins of [0, 1).
template <class F>
double chi_square(int samples, int bins, F&& sample) {
  std::vector<int> count(bins, 0);
  for (int i = 0; i < samples; ++i) {
    const float u = sample(i);
    const int b = std::min(bins - 1, int(u * float(bins)));
    ++count[b];
  }
  const double expected = double(samples) / bins;
  double chi2 = 0.0;
  for (int c : count) chi2 += (c - expected) * (c - expected) / expected;
  return chi2;
}

// Pearson correlation of consecutive pairs (a(i), b(i)).
template <class A, class B>
double correlation(int n, A&& a, B&& b) {
  double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
  for (int i = 0; i < n; ++i) {
    const double x = a(i), y = b(i);
    sa += x;
    sb += y;
    saa += x * x;
    sbb += y * y;
    sab += x * y;
  }
  const double cov = sab / n - (sa / n) * (sb / n);
  const double va = saa / n - (sa / n) * (sa / n), vb = sbb / n - (sb / n) * (sb / n);
  return cov / std::sqrt(va * vb);
}

// 99 degrees of freedom: P(chi2 > 148.2) = 0.001.
constexpr double kChi2Critical99 = 148.2;
constexpr int kSamples = 200000;
// |r| of independent samples has standard error 1/sqrt(n) ~ 0.0022; 5 sigma.
constexpr double kMaxCorrelation = 0.0112;

TEST(Random, UniformAlongEveryKeyField) {
  EXPECT_LT(chi_square(kSamples, 100,
                       [](int i) { return RandomKey{1, 0, std::uint32_t(i), 0, 0, 0}.uniform(); }),
            kChi2Critical99);
  EXPECT_LT(chi_square(kSamples, 100,
                       [](int i) { return RandomKey{1, std::uint32_t(i), 0, 0, 0, 0}.uniform(); }),
            kChi2Critical99);
  EXPECT_LT(chi_square(kSamples, 100,
                       [](int i) { return RandomKey{1, 0, 0, 0, std::uint64_t(i), 0}.uniform(); }),
            kChi2Critical99);
  EXPECT_LT(chi_square(kSamples, 100,
                       [](int i) { return RandomKey{std::uint64_t(i), 0, 0, 0, 0, 0}.uniform(); }),
            kChi2Critical99);
  EXPECT_LT(chi_square(kSamples, 100,
                       [](int i) { return RandomKey{1, 0, 0, std::uint32_t(i), 0, 0}.uniform(); }),
            kChi2Critical99);
}

TEST(Random, ChiSquareRejectsABiasedSource) {
  // The test can fail: a source that squares a uniform number is far from uniform.
  const double chi2 = chi_square(kSamples, 100, [](int i) {
    const float u = RandomKey{1, 0, std::uint32_t(i), 0, 0, 0}.uniform();
    return u * u;
  });
  EXPECT_GT(chi2, kChi2Critical99);
}

TEST(Random, NeighbouringKeysAreUncorrelated) {
  auto at = [](std::uint32_t pixel, std::uint32_t pass, std::uint64_t prim, std::uint32_t dim) {
    return double(RandomKey{7, pass, pixel, 3, prim, dim}.uniform());
  };
  EXPECT_LT(std::abs(correlation(
                kSamples, [&](int i) { return at(i, 0, 0, 0); },
                [&](int i) { return at(i + 1, 0, 0, 0); })),
            kMaxCorrelation);
  EXPECT_LT(std::abs(correlation(
                kSamples, [&](int i) { return at(5, i, 0, 0); },
                [&](int i) { return at(5, i + 1, 0, 0); })),
            kMaxCorrelation);
  EXPECT_LT(std::abs(correlation(
                kSamples, [&](int i) { return at(5, 0, i, 0); },
                [&](int i) { return at(5, 0, i + 1, 0); })),
            kMaxCorrelation);
  // Two dimensions of one identity (e.g. x and y of a jitter) are independent.
  EXPECT_LT(
      std::abs(correlation(
          kSamples, [&](int i) { return at(5, 0, i, 0); }, [&](int i) { return at(5, 0, i, 1); })),
      kMaxCorrelation);
}

TEST(Random, StreamMatchesFullKey) {
  const RandomStream s(42, 3, 1000, 9);
  for (std::uint64_t p = 0; p < 1000; ++p)
    for (std::uint32_t d = 0; d < 3; ++d)
      ASSERT_EQ(s.hash(p, d), (RandomKey{42, 3, 1000, 9, p, d}.hash()));
}

TEST(Random, ValuesStayInUnitInterval) {
  EXPECT_EQ(to_unit_float(0), 0.0f);
  EXPECT_LT(to_unit_float(~std::uint64_t{0}), 1.0f);
  EXPECT_LT(to_unit_double(~std::uint64_t{0}), 1.0);
}

TEST(Random, PureFunctionOfKey) {
  const RandomKey k{1, 2, 3, 4, 5, 6};
  EXPECT_EQ(k.hash(), k.hash());
  RandomKey other = k;
  other.dimension = 7;
  EXPECT_NE(k.hash(), other.hash());
}

}  // namespace
}  // namespace tsubu
