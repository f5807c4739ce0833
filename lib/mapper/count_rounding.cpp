#include "mapper/count_rounding.hpp"

#include <cstring>

#include "mapper/cell_random.hpp"
#include "mapper/hash_lanes.hpp"

namespace tsubu::detail {

namespace {

#pragma GCC diagnostic ignored "-Wpsabi"

TSUBU_LANES_INLINE V4d as_double(V4u bits) {
  V4d d;
  std::memcpy(&d, &bits, sizeof d);
  return d;
}
TSUBU_LANES_INLINE V4u as_bits(V4d d) {
  V4u u;
  std::memcpy(&u, &d, sizeof u);
  return u;
}

// Four cells from q on; ck: their c + k, pre: the prefix in every lane, for
// hash_combine(prefix, c) = mix64(prefix ^ (c + k)), k fixed by the prefix.
TSUBU_LANES_INLINE void round_lanes(V4u pre, V4u ck, const double* x, std::size_t q,
                                    std::uint32_t* n) {
  const V4u h = mix_lanes(pre ^ ck);
  // to_unit_float(h) as a double: h >> 40 (below 2^24) is exact in the
  // low bits of 2^52's mantissa; times 2^-24 is exact.
  const V4u magic = splat_u(0x4330000000000000ULL);  // 2^52
  const V4d two52 = splat_d(4503599627370496.0);
  const V4d r = (as_double((h >> 40) | magic) - two52) * splat_d(1.0 / 16777216.0);
  V4d xv;
  std::memcpy(&xv, x + q, sizeof xv);
  // floor(x) for 0 <= x < 2^52: x + 2^52 rounds to an integer in the
  // mantissa's low bits; one less where that rounded up.
  const V4d t = xv + two52;
  const V4d rounded = t - two52;  // exact
  const V4i up = rounded > xv;    // -1 where x was rounded up
  const V4i fl = V4i(as_bits(t) - as_bits(two52)) + up;
  const V4d fd = rounded - (up ? splat_d(1.0) : splat_d(0.0));  // floor(x), exact
  const V4i plus = (r < xv - fd) & 1;
  const V4i live = xv > splat_d(0.0);  // NaN and x <= 0: no particle
  const V4i out = (fl + plus) & live;
  for (int l = 0; l < 4; ++l) n[q + std::size_t(l)] = std::uint32_t(out[l]);
}

TSUBU_LANES_INLINE void round_run(std::uint64_t prefix, std::uint64_t c0, const double* x,
                                  std::size_t count, std::uint32_t* n) {
  std::size_t q = 0;
  // The lanes' keys step by 4 (built lane by lane per call, they were a
  // fifth of the loop's instructions).
  const std::uint64_t k = 0x9e3779b97f4a7c15ULL + (prefix << 6) + (prefix >> 2);
  const V4u pre = splat_u(prefix);
  V4u ck = splat_u(c0 + k) + V4u{0, 1, 2, 3};
  for (; q + 4 <= count; q += 4, ck += splat_u(4)) round_lanes(pre, ck, x, q, n);
  for (; q < count; ++q)
    n[q] = std::uint32_t(stochastic_round(x[q], CellRandom(prefix, c0 + q).count_uniform()));
}

void round_run_lanes(std::uint64_t prefix, std::uint64_t c0, const double* x, std::size_t count,
                     std::uint32_t* n) {
  round_run(prefix, c0, x, count, n);
}

__attribute__((target("avx2"))) void round_run_avx2(std::uint64_t prefix, std::uint64_t c0,
                                                    const double* x, std::size_t count,
                                                    std::uint32_t* n) {
  round_run(prefix, c0, x, count, n);
}

}  // namespace

void stochastic_round_run(std::uint64_t prefix, std::uint64_t c0, const double* x,
                          std::size_t count, std::uint32_t* n, LaneIsa isa) {
  switch (isa) {
    case LaneIsa::Scalar:
      for (std::size_t q = 0; q < count; ++q)
        n[q] = std::uint32_t(stochastic_round(x[q], CellRandom(prefix, c0 + q).count_uniform()));
      return;
    case LaneIsa::Lanes:
      round_run_lanes(prefix, c0, x, count, n);
      return;
    case LaneIsa::Avx2:
      round_run_avx2(prefix, c0, x, count, n);
      return;
  }
}

}  // namespace tsubu::detail
