// An int's low eight bits as an AVX2 lane mask (internal): all ones in lane
// i where bit i is set, zero elsewhere. Always inlined, and compiled for
// AVX2, so that the kernels compiled with target("avx2") or
// target("avx2,fma") (the tetrahedral packet step, the pre-integration
// lanes, the volume frame's whole-segment test) take it in their own code.
#pragma once

#if defined(__SSE2__)
#include <immintrin.h>

namespace tsubu::detail {

[[gnu::always_inline]] __attribute__((target("avx2"))) inline __m256i lane_mask8(int bits) {
  const __m256i b = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
  return _mm256_cmpeq_epi32(_mm256_and_si256(_mm256_set1_epi32(bits), b), b);
}

}  // namespace tsubu::detail
#endif
