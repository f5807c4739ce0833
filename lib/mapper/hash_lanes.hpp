// Four 64-bit hash lanes for the generators' vector kernels (count_rounding.cpp,
// uniform_block.cpp): GCC's vector extensions, one AVX2 register where a
// function is compiled for it, two SSE2 registers otherwise. Integer
// operations only, so every target gives the scalar hashes' bits. Internal.
#pragma once

#include <cstdint>
#include <cstring>

namespace tsubu::detail {

// Which of a kernel's compilations runs: Scalar (the definition, for tests),
// Lanes (baseline SSE2), Avx2.
enum class LaneIsa : std::uint8_t { Scalar, Lanes, Avx2 };

// The best the CPU runs: Avx2 where it has it, else Lanes.
inline LaneIsa best_lane_isa() {
  static const LaneIsa isa = __builtin_cpu_supports("avx2") ? LaneIsa::Avx2 : LaneIsa::Lanes;
  return isa;
}

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"
typedef std::uint64_t V4u __attribute__((vector_size(32)));
typedef std::int64_t V4i __attribute__((vector_size(32)));
typedef double V4d __attribute__((vector_size(32)));

#define TSUBU_LANES_INLINE __attribute__((always_inline)) inline

TSUBU_LANES_INLINE V4u splat_u(std::uint64_t v) {
  return V4u{v, v, v, v};
}
TSUBU_LANES_INLINE V4d splat_d(double v) {
  return V4d{v, v, v, v};
}
TSUBU_LANES_INLINE V4u load_u(const std::uint64_t* p) {
  V4u v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
// mix64 per lane.
TSUBU_LANES_INLINE V4u mix_lanes(V4u x) {
  x ^= x >> 30;
  x *= splat_u(0xbf58476d1ce4e5b9ULL);
  x ^= x >> 27;
  x *= splat_u(0x94d049bb133111ebULL);
  x ^= x >> 31;
  return x;
}
// hash_combine(h, field) per lane.
TSUBU_LANES_INLINE V4u combine_lanes(V4u h, V4u field) {
  return mix_lanes(h ^ (field + splat_u(0x9e3779b97f4a7c15ULL) + (h << 6) + (h >> 2)));
}
#pragma GCC diagnostic pop

}  // namespace tsubu::detail
