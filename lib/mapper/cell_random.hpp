// The random numbers of the cell-by-cell generators: one cell's keys in one
// set (CellRandom) and the stochastic rounding of its expected count.
// Internal to the library.
#pragma once

#include <cmath>
#include <cstdint>

#include <glm/vec3.hpp>

#include "tsubu/core/random.hpp"

namespace tsubu::detail {

// The prefix of RandomKey{seed, pass = set, pixel = 0, object} (as RandomStream).
inline std::uint64_t set_prefix(std::uint64_t seed, std::uint32_t set, std::uint32_t object) {
  std::uint64_t h = mix64(seed ^ 0x243f6a8885a308d3ULL);
  h = hash_combine(h, (std::uint64_t{set} << 32) | object);
  return hash_combine(h, 0);
}

// One cell's random numbers in one set. The cell's key
// H = hash_combine(prefix, cell) (RandomKey{seed, pass = set, pixel = 0,
// object, primitive = cell} without its dimension field) gives the count's
// number itself, its top 24 bits; draw n = 1, 2, 3, ... in the order the cell
// draws them is RandomKey{..., primitive = cell, dimension = n}.hash(): one
// 24-bit uniform (next) or three 21-bit uniforms from the 64 bits (next3, a
// position's three coordinates). One hash per cell and per particle instead
// of two and three: docs/particles.md has the measurements.
class CellRandom {
 public:
  CellRandom(std::uint64_t prefix, std::uint64_t cell) : h_(hash_combine(prefix, cell)) {}
  float count_uniform() const { return to_unit_float(h_); }
  [[gnu::always_inline]] float next() { return to_unit_float(hash_combine(h_, ++n_)); }
  [[gnu::always_inline]] glm::vec3 next3() { return draw3(++n_); }
  // The three uniforms of draw n, whatever was drawn before.
  [[gnu::always_inline]] glm::vec3 draw3(std::uint32_t n) const {
    const std::uint64_t h = hash_combine(h_, n);
    // Bits 63-43, 42-22 and 21-1, each exact in a float.
    return glm::vec3(float(std::int64_t(h >> 43)), float(std::int64_t((h >> 22) & 0x1fffff)),
                     float(std::int64_t((h >> 1) & 0x1fffff))) *
           kUnit21;
  }
  static constexpr float kUnit21 = 1.0f / 2097152.0f;

 private:
  std::uint64_t h_;
  std::uint32_t n_ = 0;
};

// floor(x), plus one with probability frac(x): unbiased, E[n] = x.
inline std::uint64_t stochastic_round(double x, float r) {
  if (!(x > 0.0)) return 0;
  if (x < 9007199254740992.0) {
    // Below 2^53 the truncation is floor(x), exactly, without a call to
    // floor (x86-64's baseline has no rounding instruction).
    const std::uint64_t f = std::uint64_t(std::int64_t(x));
    return f + (double(r) < x - double(std::int64_t(f)) ? 1u : 0u);
  }
  const double f = std::floor(x);
  return std::uint64_t(f) + (double(r) < x - f ? 1u : 0u);
}

}  // namespace tsubu::detail
