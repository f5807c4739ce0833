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

#include "tsubu/object/packed_normal.hpp"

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
  return std::uint16_t(detail::pack_octahedral<8>(n));
}

inline glm::vec3 unpack_normal16(std::uint16_t code) {
  return detail::unpack_octahedral<8>(code);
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
