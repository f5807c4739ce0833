// Eight 32-bit lanes in GCC's vector extensions, shared by the lane kernels
// (the particle splat, the uniform grid's particle blocks): AVX2 registers in
// a function compiled for AVX2, pairs of SSE2 registers otherwise. Plain IEEE
// operations either way. Internal to the library.
#pragma once

#include <bit>
#include <cstdint>
#include <cstring>

namespace tsubu::detail {

typedef float V8f __attribute__((vector_size(32)));
typedef std::int32_t V8i __attribute__((vector_size(32)));
typedef std::uint32_t V8u __attribute__((vector_size(32)));
typedef float V4f __attribute__((vector_size(16)));

// The helpers are always inlined, so how a target without AVX would pass a
// 32-byte vector never matters.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"

// Broadcasts as integer additions to zero (exact: the bits of v in every
// lane). GCC 12 builds V8f{v, v, ...} from eight lane inserts inside an AVX2
// function; this is one vpbroadcastd (pshufd on the baseline).
[[gnu::always_inline]] inline V8f splat_of(float v) {
  return (V8f)(V8u{} + std::bit_cast<std::uint32_t>(v));
}
[[gnu::always_inline]] inline V8i splat_of(std::int32_t v) {
  return V8i{} + v;
}

// Eight floats from p, unaligned.
[[gnu::always_inline]] inline V8f load_lanes(const float* p) {
  V8f v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

#pragma GCC diagnostic pop

}  // namespace tsubu::detail
