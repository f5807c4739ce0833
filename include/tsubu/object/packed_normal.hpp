// Unit normals packed into 32 bits: octahedral mapping (Meyer et al., "On
// floating-point normal vectors", EGSR 2010; Cigolle et al., "A survey of
// efficient representations for independent unit vectors", JCGT 3(2), 2014),
// two 16-bit coordinates. The worst angular error is about 0.005 degrees.
//
// The code 0 means "no normal" (a zero or non-finite vector): encoded
// coordinates use 1..65535, so no real normal ever packs to 0.
#pragma once

#include <cmath>
#include <cstdint>

#include <glm/glm.hpp>

namespace tsubu {

inline constexpr std::uint32_t kNoPackedNormal = 0;

namespace detail {

// One finite coordinate in [-1, 1] (clamped) to 1 .. 2^B - 1: the bits of
// lround(fmin(fmax(v, -1), 1) * 0.5 + 0.5) * (2^B - 2)) + 1, written without
// the libm calls (GCC keeps fmin, fmax and lround as calls without
// fast-math, one each per coordinate). For finite v, the comparisons clamp
// as fmin / fmax do; w is in [0, 2^B - 2], so t = trunc(w) fits, w - t is
// exact (no rounding: t <= w < t + 1), and rounding half away from zero of
// a non-negative w is t + (w - t >= 0.5). PackedNormal.QuantiserMatchesLibm
// compares it with the libm form.
template <unsigned B>
inline std::uint32_t quantize_octahedral(float v) {
  constexpr float kSteps = float((1u << B) - 2u);
  v = v < -1.0f ? -1.0f : (v > 1.0f ? 1.0f : v);
  const float w = (v * 0.5f + 0.5f) * kSteps;
  const std::uint32_t t = std::uint32_t(w);
  return t + std::uint32_t(w - float(t) >= 0.5f) + 1u;
}

// The octahedral code with B bits per coordinate: coordinates 1 .. 2^B - 1,
// so 0 stays free for "no normal".
template <unsigned B>
inline std::uint32_t pack_octahedral(const glm::vec3& n) {
  const float s = std::abs(n.x) + std::abs(n.y) + std::abs(n.z);
  if (!(s > 0.0f) || !std::isfinite(s)) return kNoPackedNormal;
  float x = n.x / s, y = n.y / s;
  if (n.z < 0.0f) {  // fold the lower hemisphere over the diagonals
    const float fx = (1.0f - std::abs(y)) * (x >= 0.0f ? 1.0f : -1.0f);
    const float fy = (1.0f - std::abs(x)) * (y >= 0.0f ? 1.0f : -1.0f);
    x = fx;
    y = fy;
  }
  return quantize_octahedral<B>(x) | (quantize_octahedral<B>(y) << B);
}

template <unsigned B>
inline glm::vec3 unpack_octahedral(std::uint32_t code) {
  constexpr std::uint32_t kMask = (1u << B) - 1u;
  constexpr float kSteps = float((1u << B) - 2u);
  if (code == kNoPackedNormal) return glm::vec3(0.0f);
  const float x = float(int(code & kMask) - 1) / kSteps * 2.0f - 1.0f;
  const float y = float(int((code >> B) & kMask) - 1) / kSteps * 2.0f - 1.0f;
  glm::vec3 n(x, y, 1.0f - std::abs(x) - std::abs(y));
  if (n.z < 0.0f) {
    n.x = (1.0f - std::abs(y)) * (x >= 0.0f ? 1.0f : -1.0f);
    n.y = (1.0f - std::abs(x)) * (y >= 0.0f ? 1.0f : -1.0f);
  }
  return glm::normalize(n);
}

}  // namespace detail

inline std::uint32_t pack_normal(const glm::vec3& n) {
  return detail::pack_octahedral<16>(n);
}

// The unit normal of a code, or (0, 0, 0) for kNoPackedNormal.
inline glm::vec3 unpack_normal(std::uint32_t code) {
  return detail::unpack_octahedral<16>(code);
}

}  // namespace tsubu
