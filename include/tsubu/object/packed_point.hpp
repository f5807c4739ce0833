// A point's colour and normal in one 32-bit word, for particle sets that must
// stay within 16 bytes per particle with a float3 position:
//   bits  0..15  colour, RGB565 (5, 6, 5 bits; error at most 4/255 in red and
//                blue, 2/255 in green, rounded to nearest)
//   bits 16..31  normal, octahedral (the mapping of packed_normal.hpp) with two
//                8-bit coordinates 1..255: worst angular error about 0.8
//                degrees; 0 means "no normal".
// The particle mappers write it when ParticleSamplingParams::compact is set.
#pragma once

#include <cmath>
#include <cstdint>

#include <glm/glm.hpp>

namespace tsubu {

inline std::uint16_t pack_rgb565(const glm::u8vec3& c) {
  const auto q = [](unsigned v, unsigned levels) { return (v * levels + 127u) / 255u; };
  return std::uint16_t(q(c.r, 31) | (q(c.g, 63) << 5) | (q(c.b, 31) << 11));
}

inline glm::u8vec3 unpack_rgb565(std::uint16_t v) {
  const auto e = [](unsigned q, unsigned levels) { return (q * 255u + levels / 2) / levels; };
  return glm::u8vec3(e(v & 31u, 31), e((v >> 5) & 63u, 63), e((v >> 11) & 31u, 31));
}

// Octahedral normal in 16 bits (8 + 8); 0 for a zero or non-finite vector.
inline std::uint16_t pack_normal16(const glm::vec3& n) {
  const float s = std::abs(n.x) + std::abs(n.y) + std::abs(n.z);
  if (!(s > 0.0f) || !std::isfinite(s)) return 0;
  float x = n.x / s, y = n.y / s;
  if (n.z < 0.0f) {  // fold the lower hemisphere over the diagonals
    const float fx = (1.0f - std::abs(y)) * (x >= 0.0f ? 1.0f : -1.0f);
    const float fy = (1.0f - std::abs(x)) * (y >= 0.0f ? 1.0f : -1.0f);
    x = fx;
    y = fy;
  }
  auto q = [](float v) {
    v = std::fmin(std::fmax(v, -1.0f), 1.0f);
    return unsigned(std::lround((v * 0.5f + 0.5f) * 254.0f)) + 1u;
  };
  return std::uint16_t(q(x) | (q(y) << 8));
}

inline glm::vec3 unpack_normal16(std::uint16_t code) {
  if (code == 0) return glm::vec3(0.0f);
  const float x = float(int(code & 0xffu) - 1) / 254.0f * 2.0f - 1.0f;
  const float y = float(int(code >> 8) - 1) / 254.0f * 2.0f - 1.0f;
  glm::vec3 n(x, y, 1.0f - std::abs(x) - std::abs(y));
  if (n.z < 0.0f) {
    n.x = (1.0f - std::abs(y)) * (x >= 0.0f ? 1.0f : -1.0f);
    n.y = (1.0f - std::abs(x)) * (y >= 0.0f ? 1.0f : -1.0f);
  }
  return glm::normalize(n);
}

inline std::uint32_t pack_color_normal(const glm::u8vec3& c, const glm::vec3& n) {
  return std::uint32_t(pack_rgb565(c)) | (std::uint32_t(pack_normal16(n)) << 16);
}
inline glm::u8vec3 unpack_color(std::uint32_t word) {
  return unpack_rgb565(std::uint16_t(word & 0xffffu));
}
inline glm::vec3 unpack_normal_of(std::uint32_t word) {
  return unpack_normal16(std::uint16_t(word >> 16));
}

}  // namespace tsubu
