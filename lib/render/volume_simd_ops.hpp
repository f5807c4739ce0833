// AVX2 building blocks of the SIMD volume march (volume_simd_march.hpp):
// node fetches by gathers, the trilinear lerps in GridSampler::value's order,
// cell_gradient's interior case from a one-node stencil, and the arithmetic
// of RayMarch::past_brick. Each repeats the scalar code's float operations in
// its order, so a lane gets the scalar bytes. Internal to the library.
#pragma once

#include <immintrin.h>

#include <cstddef>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "render/node_gradients.hpp"

#define TSUBU_AVX2 __attribute__((target("avx2")))
#define TSUBU_AVX2_INLINE __attribute__((target("avx2"), always_inline)) inline

namespace tsubu::detail {

// Node values at 8 indices; lanes outside `mask` (all ones: every lane) are
// not read and come back 0.
template <class T>
TSUBU_AVX2_INLINE __m256 simd_load(const T* v, __m256i idx, __m256i mask) {
  if constexpr (std::is_same_v<T, float>) {
    return _mm256_mask_i32gather_ps(_mm256_setzero_ps(), v, idx, _mm256_castsi256_ps(mask), 4);
  } else {
    alignas(32) std::int32_t i[8], m[8];
    alignas(32) float f[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(i), idx);
    _mm256_store_si256(reinterpret_cast<__m256i*>(m), mask);
    for (int l = 0; l < 8; ++l) f[l] = m[l] ? float(v[i[l]]) : 0.0f;
    return _mm256_load_ps(f);
  }
}

template <class T>
TSUBU_AVX2_INLINE __m256 simd_load_all(const T* v, __m256i idx) {
  if constexpr (std::is_same_v<T, float>) {
    return _mm256_i32gather_ps(v, idx, 4);
  } else {
    return simd_load(v, idx, _mm256_set1_epi32(-1));
  }
}

// a + t (b - a), as the scalar lerps write it.
TSUBU_AVX2_INLINE __m256 simd_lerp(__m256 a, __m256 b, __m256 t) {
  return _mm256_add_ps(a, _mm256_mul_ps(t, _mm256_sub_ps(b, a)));
}

TSUBU_AVX2_INLINE __m256 simd_ldf(const float* p) {
  return _mm256_load_ps(p);
}
TSUBU_AVX2_INLINE __m256i simd_ldi(const std::int32_t* p) {
  return _mm256_load_si256(reinterpret_cast<const __m256i*>(p));
}
TSUBU_AVX2_INLINE void simd_sti(std::int32_t* p, __m256i v) {
  _mm256_store_si256(reinterpret_cast<__m256i*>(p), v);
}
TSUBU_AVX2_INLINE int simd_bits(__m256i m) {
  return _mm256_movemask_ps(_mm256_castsi256_ps(m));
}

// GridSampler::locate along one axis in lanes: the clamped position
// min(max(p, 0), hi) (std::min(hi, x) is (x < hi) ? x : hi), its cell
// min(int(c), cell_max) into `cell`, and the fraction c - cell returned;
// simd_clamp_axis is the clamp alone (simd_past_brick's check takes it).
TSUBU_AVX2_INLINE __m256 simd_clamp_axis(__m256 p, __m256 hi) {
  return _mm256_min_ps(hi, _mm256_max_ps(_mm256_setzero_ps(), p));
}
TSUBU_AVX2_INLINE __m256 simd_locate_axis(__m256 p, __m256 hi, __m256i cell_max, __m256i& cell) {
  const __m256 c = simd_clamp_axis(p, hi);
  cell = _mm256_min_epi32(_mm256_cvttps_epi32(c), cell_max);
  return _mm256_sub_ps(c, _mm256_cvtepi32_ps(cell));
}

// The 8 corner values of 8 cells, c[x][y][z].
struct SimdCell {
  __m256 c[2][2][2];
};

// The corners of the cells whose first nodes are at `base`, corner offsets
// ox, oy, oz; `all`: every lane, else only the lanes in `mask`.
template <class T>
TSUBU_AVX2_INLINE SimdCell simd_fetch_cell(const T* v, __m256i base, __m256i mask, __m256i ox,
                                           __m256i oy, __m256i oz, bool all) {
  SimdCell c;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i) {
        __m256i at = base;
        if (i) at = _mm256_add_epi32(at, ox);
        if (j) at = _mm256_add_epi32(at, oy);
        if (k) at = _mm256_add_epi32(at, oz);
        c.c[i][j][k] = all ? simd_load_all(v, at) : simd_load(v, at, mask);
      }
  return c;
}

// Per lane l the floats at p[l] + o and p[l] + o + 1 (one 64-bit load
// each), put in lanes by shuffles: `lo` gets the first, `hi` the second.
TSUBU_AVX2_INLINE void simd_load_pairs(const float* const* p, std::ptrdiff_t o, __m256& lo,
                                       __m256& hi) {
  const auto pair = [&](int l0, int l1) __attribute__((always_inline)) {
    const __m128 x = _mm_castsi128_ps(_mm_loadu_si64(p[l0] + o));
    return _mm_loadh_pi(x, reinterpret_cast<const __m64*>(p[l1] + o));
  };
  // Lanes (0, 1 | 4, 5) and (2, 3 | 6, 7), each as (first, second).
  const __m256 a = _mm256_insertf128_ps(_mm256_castps128_ps256(pair(0, 1)), pair(4, 5), 1);
  const __m256 d = _mm256_insertf128_ps(_mm256_castps128_ps256(pair(2, 3)), pair(6, 7), 1);
  lo = _mm256_shuffle_ps(a, d, _MM_SHUFFLE(2, 0, 2, 0));
  hi = _mm256_shuffle_ps(a, d, _MM_SHUFFLE(3, 1, 3, 1));
}

// p[l] = v + idx[l] for the 8 lanes, as two vector stores (the compiler's
// per-lane extracts, sign extensions and spills cost about four times as
// many instructions).
template <class T>
TSUBU_AVX2_INLINE void simd_lane_pointers(const T* v, __m256i idx, const T** p) {
  static_assert(sizeof(T) == 1 || sizeof(T) == 2 || sizeof(T) == 4 || sizeof(T) == 8);
  constexpr int shift = sizeof(T) == 8 ? 3 : sizeof(T) == 4 ? 2 : sizeof(T) == 2 ? 1 : 0;
  const __m256i vb = _mm256_set1_epi64x(std::int64_t(reinterpret_cast<std::intptr_t>(v)));
  const __m256i lo = _mm256_cvtepi32_epi64(_mm256_castsi256_si128(idx));
  const __m256i hi = _mm256_cvtepi32_epi64(_mm256_extracti128_si256(idx, 1));
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(p),
                      _mm256_add_epi64(vb, _mm256_slli_epi64(lo, shift)));
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(p + 4),
                      _mm256_add_epi64(vb, _mm256_slli_epi64(hi, shift)));
}

// simd_fetch_cell of float values whose x corner offset is 1, every lane:
// per lane the corner pairs (x, x + 1) at the four (y, z) corners as 64-bit
// loads (32 loads and 32 shuffles instead of eight 8-element gathers). The
// same values as the gathers.
TSUBU_AVX2_INLINE SimdCell simd_fetch_cell_pairs(const float* v, __m256i base, std::ptrdiff_t oy,
                                                 std::ptrdiff_t oz) {
  alignas(32) const float* p[8];
  simd_lane_pointers(v, base, p);
  const std::ptrdiff_t off[2][2] = {{0, oz}, {oy, oy + oz}};
  SimdCell c;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j) simd_load_pairs(p, off[j][k], c.c[0][j][k], c.c[1][j][k]);
  return c;
}

// GridSampler::value's lerps: x, then y, then z.
TSUBU_AVX2_INLINE __m256 simd_interpolate(const SimdCell& c, __m256 fx, __m256 fy, __m256 fz) {
  const __m256 x00 = simd_lerp(c.c[0][0][0], c.c[1][0][0], fx);
  const __m256 x10 = simd_lerp(c.c[0][1][0], c.c[1][1][0], fx);
  const __m256 x01 = simd_lerp(c.c[0][0][1], c.c[1][0][1], fx);
  const __m256 x11 = simd_lerp(c.c[0][1][1], c.c[1][1][1], fx);
  const __m256 y0 = simd_lerp(x00, x10, fy), y1 = simd_lerp(x01, x11, fy);
  return simd_lerp(y0, y1, fz);
}

// Node q (each coordinate in -1 ... 2) of the stencil around the cells at
// `base`: from `mid` when inside the cell, else fetched.
template <class T>
TSUBU_AVX2_INLINE __m256 simd_stencil_node(const T* v, __m256i base, __m256i mask,
                                           const SimdCell& mid, const int* q, const __m256i* off) {
  if (q[0] >= 0 && q[0] <= 1 && q[1] >= 0 && q[1] <= 1 && q[2] >= 0 && q[2] <= 1)
    return mid.c[q[0]][q[1]][q[2]];
  __m256i at = base;
  for (int d = 0; d < 3; ++d) {
    if (q[d] < 0) at = _mm256_sub_epi32(at, off[d]);
    for (int r = 0; r < q[d]; ++r) at = _mm256_add_epi32(at, off[d]);
  }
  return simd_load(v, at, mask);
}

// cell_gradient's interior case in lanes: per axis (at(+off) - at(-off)) / 2,
// the interpolations at the neighbouring cells with the sample's fractions.
// Their corners are the sample's cell `mid` (already fetched) and one layer
// of nodes beyond it on each side: 24 new values instead of 48. Lanes outside
// `mask` read nothing.
template <class T>
TSUBU_AVX2_INLINE void simd_cell_gradient(const T* v, __m256i base, __m256i mask, __m256i sy,
                                          __m256i sz, const SimdCell& mid, __m256 fx, __m256 fy,
                                          __m256 fz, __m256& gx, __m256& gy, __m256& gz) {
  const __m256i off[3] = {_mm256_set1_epi32(1), sy, sz};
  const __m256 half = _mm256_set1_ps(0.5f);
  __m256* out[3] = {&gx, &gy, &gz};
  for (int a = 0; a < 3; ++a) {
    SimdCell lo, hi;
    for (int k = 0; k < 2; ++k)
      for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i) {
          // Corner (i, j, k) of the cell -off and +off along axis a: the
          // node at -1 / +2 along a where that corner lies outside `mid`.
          const int e[3] = {i, j, k};
          const int u = e[(a + 1) % 3], w = e[(a + 2) % 3];  // the other axes
          int pm[3], pp[3];
          pm[a] = e[a] - 1, pp[a] = e[a] + 1;
          pm[(a + 1) % 3] = pp[(a + 1) % 3] = u;
          pm[(a + 2) % 3] = pp[(a + 2) % 3] = w;
          lo.c[i][j][k] = simd_stencil_node(v, base, mask, mid, pm, off);
          hi.c[i][j][k] = simd_stencil_node(v, base, mask, mid, pp, off);
        }
    *out[a] = _mm256_mul_ps(
        _mm256_sub_ps(simd_interpolate(hi, fx, fy, fz), simd_interpolate(lo, fx, fy, fz)), half);
  }
}

// interpolate_gradient for the lanes in `lanes` (a bit per lane), cells
// (ix, iy, iz) with fractions (fx, fy, fz): per lane, the corner pairs
// (x, x + 1) at the four (y, z) corners are one 32-byte load each (gradients
// of x in the low half, of x + 1 in the high half), lerped along y, then z,
// then the halves along x: interpolate_gradient's operations in its order.
// Writes gx, gy, gz of those lanes.
TSUBU_AVX2_INLINE void simd_node_gradient(const NodeGradients& ng, int lanes,
                                          const std::int32_t* ix, const std::int32_t* iy,
                                          const std::int32_t* iz, const float* fx, const float* fy,
                                          const float* fz, float* gx, float* gy, float* gz) {
  const std::ptrdiff_t oy = ng.oy * 4, oz = ng.oz * 4;
  for (int l = 0; l < 8; ++l) {
    if (!(lanes >> l & 1)) continue;
    const float* p =
        &ng.g.data()[ix[l] + iy[l] * ng.stride_y + std::ptrdiff_t(iz[l]) * ng.stride_z].x;
    const __m256 ty = _mm256_broadcast_ss(fy + l), tz = _mm256_broadcast_ss(fz + l);
    const __m256 y0 = simd_lerp(_mm256_loadu_ps(p), _mm256_loadu_ps(p + oy), ty);
    const __m256 y1 = simd_lerp(_mm256_loadu_ps(p + oz), _mm256_loadu_ps(p + oy + oz), ty);
    const __m256 z = simd_lerp(y0, y1, tz);
    const __m128 lo = _mm256_castps256_ps128(z), hi = _mm256_extractf128_ps(z, 1);
    alignas(16) float g[4];
    _mm_store_ps(g, _mm_add_ps(lo, _mm_mul_ps(_mm_set1_ps(fx[l]), _mm_sub_ps(hi, lo))));
    gx[l] = g[0], gy[l] = g[1], gz[l] = g[2];
  }
}

// 4 floats at a | 4 at b; 2 floats at a (the others 0); 2 at a | 2 at b;
// (hi - lo) * 0.5.
TSUBU_AVX2_INLINE __m256 simd_load_quads(const float* a, const float* b) {
  return _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(a)), _mm_loadu_ps(b), 1);
}
TSUBU_AVX2_INLINE __m128 simd_load_duo(const float* a) {
  return _mm_castsi128_ps(_mm_loadu_si64(a));
}
TSUBU_AVX2_INLINE __m256 simd_load_duos(const float* a, const float* b) {
  return _mm256_insertf128_ps(_mm256_castps128_ps256(simd_load_duo(a)), simd_load_duo(b), 1);
}
TSUBU_AVX2_INLINE __m256 simd_half_difference(__m256 hi, __m256 lo) {
  return _mm256_mul_ps(_mm256_sub_ps(hi, lo), _mm256_set1_ps(0.5f));
}

// interpolate_gradient's result for the lanes in `lanes` (a bit per lane)
// whose cell lies at least one cell from every face of a float grid with
// x-stride 1, from the values themselves: the node gradients of the cell's
// eight nodes are build_node_gradients' interior differences
// (v[i + 1] - v[i - 1]) * 0.5 of the rows x - 1 ... x + 2 and of the (x, x + 1)
// pairs of the y and z neighbours, then lerped along y, z, x in
// interpolate_gradient's order; the same bytes without reading the gradient
// cache. `base` is each lane's node index, oy and oz the value strides.
TSUBU_AVX2_INLINE void simd_value_node_gradient(const float* v, std::ptrdiff_t oy,
                                                std::ptrdiff_t oz, int lanes,
                                                const std::int32_t* base, const float* fx,
                                                const float* fy, const float* fz, float* gx,
                                                float* gy, float* gz) {
  for (unsigned m = unsigned(lanes); m != 0; m &= m - 1) {
    const int l = __builtin_ctz(m);
    const float* p = v + base[l];
    // Rows x - 1 ... x + 2 at (y + j, z + k), j in the halves; M: their
    // (x, x + 1) in lanes 0 and 1, S: M with its halves swapped.
    const __m256 q0 = simd_load_quads(p - 1, p - 1 + oy),
                 q1 = simd_load_quads(p - 1 + oz, p - 1 + oy + oz);
    const __m256 m0 = _mm256_permute_ps(q0, _MM_SHUFFLE(3, 3, 2, 1));
    const __m256 m1 = _mm256_permute_ps(q1, _MM_SHUFFLE(3, 3, 2, 1));
    const __m256 s0 = _mm256_permute2f128_ps(m0, m0, 1), s1 = _mm256_permute2f128_ps(m1, m1, 1);
    // d/dx at (x + i, y + j, z + k) in lane i of half j.
    const __m256 gx0 = simd_half_difference(_mm256_permute_ps(q0, _MM_SHUFFLE(3, 2, 3, 2)), q0);
    const __m256 gx1 = simd_half_difference(_mm256_permute_ps(q1, _MM_SHUFFLE(3, 2, 3, 2)), q1);
    // d/dy: half 0 is v[y + 1] - v[y - 1], half 1 v[y + 2] - v[y].
    const __m256 gy0 = simd_half_difference(_mm256_insertf128_ps(s0, simd_load_duo(p + 2 * oy), 1),
                                            _mm256_insertf128_ps(s0, simd_load_duo(p - oy), 0));
    const __m256 gy1 =
        simd_half_difference(_mm256_insertf128_ps(s1, simd_load_duo(p + 2 * oy + oz), 1),
                             _mm256_insertf128_ps(s1, simd_load_duo(p - oy + oz), 0));
    // d/dz: k = 0 is v[z + 1] - v[z - 1], k = 1 v[z + 2] - v[z].
    const __m256 gz0 = simd_half_difference(m1, simd_load_duos(p - oz, p + oy - oz));
    const __m256 gz1 = simd_half_difference(simd_load_duos(p + 2 * oz, p + oy + 2 * oz), m0);
    // Per k, (gx, gy) of x and x + 1 in each half j.
    const __m256 c0 = _mm256_shuffle_ps(gx0, gy0, _MM_SHUFFLE(1, 0, 1, 0));
    const __m256 c1 = _mm256_shuffle_ps(gx1, gy1, _MM_SHUFFLE(1, 0, 1, 0));
    // Along y (j = 0 against j = 1, (gx, gy) | gz), then z, then x (even
    // lanes x, odd x + 1).
    const __m256 ty = _mm256_broadcast_ss(fy + l);
    const __m256 y0 =
        simd_lerp(_mm256_permute2f128_ps(c0, gz0, 0x20), _mm256_permute2f128_ps(c0, gz0, 0x31), ty);
    const __m256 y1 =
        simd_lerp(_mm256_permute2f128_ps(c1, gz1, 0x20), _mm256_permute2f128_ps(c1, gz1, 0x31), ty);
    const __m256 z = simd_lerp(y0, y1, _mm256_broadcast_ss(fz + l));
    const __m256 r = simd_lerp(z, _mm256_movehdup_ps(z), _mm256_broadcast_ss(fx + l));
    const __m128 lo = _mm256_castps256_ps128(r);
    _mm_store_ss(gx + l, lo);
    gy[l] = _mm_cvtss_f32(_mm_movehl_ps(lo, lo));
    _mm_store_ss(gz + l, _mm256_extractf128_ps(r, 1));
  }
}

// Per lane l the 4 floats at p[l] + o, transposed: r[i] holds each lane's
// float i (8 loads of 16 bytes, 8 shuffles).
TSUBU_AVX2_INLINE void simd_load_quads_t(const float* const* p, std::ptrdiff_t o, __m256* r) {
  const __m256 a = simd_load_quads(p[0] + o, p[4] + o), b = simd_load_quads(p[1] + o, p[5] + o);
  const __m256 c = simd_load_quads(p[2] + o, p[6] + o), d = simd_load_quads(p[3] + o, p[7] + o);
  const __m256 ab0 = _mm256_unpacklo_ps(a, b), ab1 = _mm256_unpackhi_ps(a, b);
  const __m256 cd0 = _mm256_unpacklo_ps(c, d), cd1 = _mm256_unpackhi_ps(c, d);
  r[0] = _mm256_shuffle_ps(ab0, cd0, _MM_SHUFFLE(1, 0, 1, 0));
  r[1] = _mm256_shuffle_ps(ab0, cd0, _MM_SHUFFLE(3, 2, 3, 2));
  r[2] = _mm256_shuffle_ps(ab1, cd1, _MM_SHUFFLE(1, 0, 1, 0));
  r[3] = _mm256_shuffle_ps(ab1, cd1, _MM_SHUFFLE(3, 2, 3, 2));
}

// y[k][i] (already along y) lerped along z, then x.
TSUBU_AVX2_INLINE __m256 simd_lerp_zx(const __m256 (&y)[2][2], __m256 fz, __m256 fx) {
  return simd_lerp(simd_lerp(y[0][0], y[1][0], fz), simd_lerp(y[0][1], y[1][1], fz), fx);
}

// The node range [lo, hi] along one axis of the cube of Chebyshev radius r
// about the brick b = i >> sh of cell i: [max((b - (r - 1)) << sh, 0),
// min((b + r) << sh, node_max)] (MacroCells::node_range), as floats.
TSUBU_AVX2_INLINE void simd_cube_range(__m256i i, __m256i r, int sh, __m256i node_max, __m256& lo,
                                       __m256& hi) {
  const __m256i b = _mm256_srai_epi32(i, sh);
  lo = _mm256_cvtepi32_ps(_mm256_max_epi32(
      _mm256_slli_epi32(_mm256_sub_epi32(_mm256_add_epi32(b, _mm256_set1_epi32(1)), r), sh),
      _mm256_setzero_si256()));
  hi =
      _mm256_cvtepi32_ps(_mm256_min_epi32(_mm256_slli_epi32(_mm256_add_epi32(b, r), sh), node_max));
}

// slab_exit for one axis that bounds, in lanes, the node range [lo, hi]:
// the ray leaves it at ((inv_d > 0 ? hi : lo) - o) inv_d, and `exit` keeps
// std::min(exit, far) = far < exit ? far : exit where inv_d is finite.
TSUBU_AVX2_INLINE __m256 simd_slab_exit(__m256 exit, __m256 lo, __m256 hi, const float* o,
                                        const float* inv) {
  const __m256 id = simd_ldf(inv);
  const __m256 pos = _mm256_cmp_ps(id, _mm256_setzero_ps(), _CMP_GT_OQ);
  const __m256 face = _mm256_blendv_ps(lo, hi, pos);
  const __m256 far = _mm256_mul_ps(_mm256_sub_ps(face, simd_ldf(o)), id);
  const __m256 fin =
      _mm256_cmp_ps(_mm256_andnot_ps(_mm256_set1_ps(-0.0f), id),
                    _mm256_set1_ps(std::numeric_limits<float>::infinity()), _CMP_LT_OQ);
  return _mm256_blendv_ps(exit, far, _mm256_and_ps(fin, _mm256_cmp_ps(far, exit, _CMP_LT_OQ)));
}

// RayMarch::past_brick's next sample for 4 lanes: floor((exit - s0) / ds -
// 0.5) + 1 in double, n_full where that is not below n_full (or is +inf);
// otherwise it is below an int32 and truncates as the scalar conversion does.
TSUBU_AVX2_INLINE __m128i simd_next_k(__m256d ds, __m128 rel, __m128i nf) {
  const __m256d next = _mm256_add_pd(
      _mm256_floor_pd(_mm256_sub_pd(_mm256_div_pd(_mm256_cvtps_pd(rel), ds), _mm256_set1_pd(0.5))),
      _mm256_set1_pd(1.0));
  const __m256d nfd = _mm256_cvtepi32_pd(nf);
  return _mm256_cvttpd_epi32(_mm256_blendv_pd(nfd, next, _mm256_cmp_pd(next, nfd, _CMP_LT_OQ)));
}

}  // namespace tsubu::detail
