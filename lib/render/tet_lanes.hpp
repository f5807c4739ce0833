// Four float lanes for the tetrahedral walk (internal): a face's three
// vertices side by side, so that the three side products of a step are one
// cross and one dot product (lib/render/tet_walk.hpp).
//
// SseLanes uses SSE2, which every x86-64 CPU has (no run-time dispatch);
// ScalarLanes is its twin for other targets and for the tests. Both do the
// same float operations in the same order on each lane (the build has no FMA
// contraction), so a walk gives the same bytes with either
// (TetWalk.SseAndScalarLanesGiveTheSameSegments).
#pragma once

#include <bit>
#include <cstdint>

#include <glm/vec4.hpp>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace tsubu::detail {

// Lane masks by lane index (all ones in lane i): what a step replaces.
alignas(16) inline constexpr std::uint32_t kLaneMasks[3][4] = {
    {~0u, 0u, 0u, 0u}, {0u, ~0u, 0u, 0u}, {0u, 0u, ~0u, 0u}};

// The lowest set bit's index of a 4-bit mask (0 for an empty mask).
inline constexpr std::int8_t kLowestLane[16] = {0, 0, 1, 0, 2, 0, 1, 0, 3, 0, 1, 0, 2, 0, 1, 0};

struct ScalarLanes {
  float l[4];

  static ScalarLanes set(float a, float b, float c, float d) { return {{a, b, c, d}}; }
  static ScalarLanes splat(float a) { return {{a, a, a, a}}; }
  static ScalarLanes load(const float* p) { return {{p[0], p[1], p[2], p[3]}}; }
  float get(int i) const { return l[i]; }
  ScalarLanes b0() const { return splat(l[0]); }
  ScalarLanes b1() const { return splat(l[1]); }
  ScalarLanes b2() const { return splat(l[2]); }
  ScalarLanes b3() const { return splat(l[3]); }
  // (l1, l2, l0, l3): lane i gets lane i + 1 of the first three.
  ScalarLanes rot() const { return {{l[1], l[2], l[0], l[3]}}; }
  // l > 0 ? l : 0 (NaN gives 0).
  ScalarLanes positive_part() const {
    ScalarLanes r;
    for (int i = 0; i < 4; ++i) r.l[i] = l[i] > 0.0f ? l[i] : 0.0f;
    return r;
  }
  int positive_bits() const {
    return int(l[0] > 0.0f) | int(l[1] > 0.0f) << 1 | int(l[2] > 0.0f) << 2 | int(l[3] > 0.0f) << 3;
  }
  int negative_bits() const {
    return int(l[0] < 0.0f) | int(l[1] < 0.0f) << 1 | int(l[2] < 0.0f) << 2 | int(l[3] < 0.0f) << 3;
  }
  // A lane mask (all bits set or clear per lane) from kLaneMasks, and
  // select by such a mask: lane i from a where the mask is set, else from b.
  static ScalarLanes mask_of(const std::uint32_t* mask) {
    ScalarLanes r;
    for (int i = 0; i < 4; ++i) r.l[i] = std::bit_cast<float>(mask[i]);
    return r;
  }
  static ScalarLanes select(const ScalarLanes& mask, const ScalarLanes& a, const ScalarLanes& b) {
    ScalarLanes r;
    for (int i = 0; i < 4; ++i) r.l[i] = std::bit_cast<std::uint32_t>(mask.l[i]) ? a.l[i] : b.l[i];
    return r;
  }
  // The mask of the lanes j (of the first three) with l_{j+2} > 0 and
  // l_{j+1} < 0 (indices mod 3): for a step's three sides, the lane of the
  // vertex the exit face leaves out (see kLeftOutBySigns).
  ScalarLanes left_out_mask() const {
    ScalarLanes r{{0.0f, 0.0f, 0.0f, 0.0f}};
    for (int j = 0; j < 3; ++j)
      if (l[(j + 2) % 3] > 0.0f && l[(j + 1) % 3] < 0.0f) r.l[j] = std::bit_cast<float>(~0u);
    return r;
  }
  // The bitwise or of a, b, c in the lanes (0, 1, 2) where mask is set.
  static std::uint32_t pick(const ScalarLanes& mask, std::uint32_t a, std::uint32_t b,
                            std::uint32_t c) {
    const std::uint32_t v[3] = {a, b, c};
    std::uint32_t r = 0;
    for (int i = 0; i < 3; ++i) r |= std::bit_cast<std::uint32_t>(mask.l[i]) ? v[i] : 0u;
    return r;
  }
  // (a0 + a1) + a2 for a, b and c at once.
  static void sum3(const ScalarLanes& a, const ScalarLanes& b, const ScalarLanes& c, float& sa,
                   float& sb, float& sc) {
    sa = a.l[0] + a.l[1] + a.l[2];
    sb = b.l[0] + b.l[1] + b.l[2];
    sc = c.l[0] + c.l[1] + c.l[2];
  }
  friend ScalarLanes operator+(const ScalarLanes& a, const ScalarLanes& b) {
    return {{a.l[0] + b.l[0], a.l[1] + b.l[1], a.l[2] + b.l[2], a.l[3] + b.l[3]}};
  }
  friend ScalarLanes operator-(const ScalarLanes& a, const ScalarLanes& b) {
    return {{a.l[0] - b.l[0], a.l[1] - b.l[1], a.l[2] - b.l[2], a.l[3] - b.l[3]}};
  }
  friend ScalarLanes operator*(const ScalarLanes& a, const ScalarLanes& b) {
    return {{a.l[0] * b.l[0], a.l[1] * b.l[1], a.l[2] * b.l[2], a.l[3] * b.l[3]}};
  }
  friend ScalarLanes operator-(const ScalarLanes& a) { return {{-a.l[0], -a.l[1], -a.l[2], -a.l[3]}}; }
  // The position (0..3) of node id g among a cell's four ids, which hold it
  // once (0 if none does).
  static int local_index(const glm::uvec4& ids, std::uint32_t g) {
    return int(ids[1] == g) | int(ids[2] == g) << 1 | int(ids[3] == g) * 3;
  }
};

#if defined(__SSE2__)
struct SseLanes {
  __m128 v;

  static SseLanes set(float a, float b, float c, float d) { return {_mm_setr_ps(a, b, c, d)}; }
  static SseLanes splat(float a) { return {_mm_set1_ps(a)}; }
  static SseLanes load(const float* p) { return {_mm_loadu_ps(p)}; }
  float get(int i) const {
    alignas(16) float f[4];
    _mm_store_ps(f, v);
    return f[i];
  }
  SseLanes b0() const { return {_mm_shuffle_ps(v, v, _MM_SHUFFLE(0, 0, 0, 0))}; }
  SseLanes b1() const { return {_mm_shuffle_ps(v, v, _MM_SHUFFLE(1, 1, 1, 1))}; }
  SseLanes b2() const { return {_mm_shuffle_ps(v, v, _MM_SHUFFLE(2, 2, 2, 2))}; }
  SseLanes b3() const { return {_mm_shuffle_ps(v, v, _MM_SHUFFLE(3, 3, 3, 3))}; }
  SseLanes rot() const { return {_mm_shuffle_ps(v, v, _MM_SHUFFLE(3, 0, 2, 1))}; }
  // maxps gives its second operand when the first is NaN or both are zero.
  SseLanes positive_part() const { return {_mm_max_ps(v, _mm_setzero_ps())}; }
  int positive_bits() const { return _mm_movemask_ps(_mm_cmpgt_ps(v, _mm_setzero_ps())); }
  int negative_bits() const { return _mm_movemask_ps(_mm_cmplt_ps(v, _mm_setzero_ps())); }
  static SseLanes mask_of(const std::uint32_t* mask) {
    return {_mm_load_ps(reinterpret_cast<const float*>(mask))};
  }
  static SseLanes select(const SseLanes& mask, const SseLanes& a, const SseLanes& b) {
    return {_mm_or_ps(_mm_and_ps(mask.v, a.v), _mm_andnot_ps(mask.v, b.v))};
  }
  // Two compares, two shuffles and an and: no movemask and no table load
  // on the way from the sides to the next cell.
  SseLanes left_out_mask() const {
    const __m128 p = _mm_cmpgt_ps(v, _mm_setzero_ps()), n = _mm_cmplt_ps(v, _mm_setzero_ps());
    return {_mm_and_ps(_mm_shuffle_ps(p, p, _MM_SHUFFLE(3, 1, 0, 2)),
                       _mm_shuffle_ps(n, n, _MM_SHUFFLE(3, 0, 2, 1)))};
  }
  static std::uint32_t pick(const SseLanes& mask, std::uint32_t a, std::uint32_t b,
                            std::uint32_t c) {
    const __m128i x = _mm_and_si128(_mm_setr_epi32(int(a), int(b), int(c), 0), _mm_castps_si128(mask.v));
    const __m128i y = _mm_or_si128(x, _mm_shuffle_epi32(x, _MM_SHUFFLE(1, 0, 3, 2)));
    return std::uint32_t(_mm_cvtsi128_si32(_mm_or_si128(y, _mm_shuffle_epi32(y, _MM_SHUFFLE(2, 3, 0, 1)))));
  }
  static void sum3(const SseLanes& a, const SseLanes& b, const SseLanes& c, float& sa, float& sb,
                   float& sc) {
    // Transposed to (a_i, b_i, c_i, .) for i = 0, 1, 2, then added in that order.
    const __m128 ab_lo = _mm_unpacklo_ps(a.v, b.v), ab_hi = _mm_unpackhi_ps(a.v, b.v);
    const __m128 c_lo = _mm_unpacklo_ps(c.v, c.v), c_hi = _mm_unpackhi_ps(c.v, c.v);
    const __m128 x0 = _mm_movelh_ps(ab_lo, c_lo), x1 = _mm_movehl_ps(c_lo, ab_lo),
                 x2 = _mm_movelh_ps(ab_hi, c_hi);
    const __m128 s = _mm_add_ps(_mm_add_ps(x0, x1), x2);
    sa = _mm_cvtss_f32(s);
    sb = _mm_cvtss_f32(_mm_shuffle_ps(s, s, _MM_SHUFFLE(1, 1, 1, 1)));
    sc = _mm_cvtss_f32(_mm_movehl_ps(s, s));
  }
  friend SseLanes operator+(const SseLanes& a, const SseLanes& b) { return {_mm_add_ps(a.v, b.v)}; }
  friend SseLanes operator-(const SseLanes& a, const SseLanes& b) { return {_mm_sub_ps(a.v, b.v)}; }
  friend SseLanes operator*(const SseLanes& a, const SseLanes& b) { return {_mm_mul_ps(a.v, b.v)}; }
  friend SseLanes operator-(const SseLanes& a) {
    return {_mm_xor_ps(a.v, _mm_set1_ps(-0.0f))};
  }
  // ScalarLanes::local_index without a branch: GCC compiles the scalar form
  // into a branch on ids[3] == g, mispredicted one time in four per lane
  // (0.82 mispredictions per step, almost half of the exact frame's). The
  // lowest matching lane of one compare (0 if none matches).
  static int local_index(const glm::uvec4& ids, std::uint32_t g) {
    const __m128i t = _mm_loadu_si128(reinterpret_cast<const __m128i*>(&ids));
    const int m = _mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(t, _mm_set1_epi32(int(g)))));
    return kLowestLane[m];
  }
};
using WalkLanes = SseLanes;
#else
using WalkLanes = ScalarLanes;
#endif

}  // namespace tsubu::detail
