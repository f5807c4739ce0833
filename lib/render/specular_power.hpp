// The specular term's power x^shininess of shade() (lib/render/light.cpp),
// shared with its SIMD twin (volume_simd_shade.hpp) so both give the same
// bytes. Internal to the library.
#pragma once

#include <cmath>

namespace tsubu::detail {

// Above this an integer shininess goes to std::pow: squaring's rounding
// error grows with the exponent (relative error below n * 2^-24).
inline constexpr int kMaxIntegerShininess = 128;

// The shininess as an integer exponent in [0, kMaxIntegerShininess], else -1
// (a fraction, a negative or a larger value, NaN).
inline int integer_shininess(float shininess) {
  if (!(shininess >= 0.0f && shininess <= float(kMaxIntegerShininess))) return -1;
  const int n = int(shininess);
  return float(n) == shininess ? n : -1;
}

// x^n by squaring, low bits first: r *= b where bit k of n is set, b = x^(2^k).
// With at most 8 squarings and 8 products (n <= 128) it costs a few multiplies
// where std::pow takes a call per sample; it differs from std::pow in the last
// bits only. The SIMD twin (simd_integer_power) runs the same products in the
// same order.
inline float integer_power(float x, int n) {
  float r = 1.0f, b = x;
  for (;;) {
    if (n & 1) r *= b;
    n >>= 1;
    if (n == 0) return r;
    b *= b;
  }
}

// x^shininess for x in [0, 1].
inline float specular_power(float x, float shininess) {
  const int n = integer_shininess(shininess);
  return n >= 0 ? integer_power(x, n) : std::pow(x, shininess);
}

}  // namespace tsubu::detail
