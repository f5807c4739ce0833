// shade() of tsubu/render/light.hpp (lib/render/light.cpp) for 8 samples in
// AVX2 lanes, for the SIMD volume march: the same float operations in the
// same order per lane (glm's dot is (x + y) + z, its clamp min(max(x, 0), 1)),
// the per-lane branches as masks, and std::pow called per lane where the
// specular term is used, so each lane gets shade()'s bytes. Internal.
#pragma once

#include <immintrin.h>

#include <cmath>
#include <cstddef>

#include "tsubu/render/light.hpp"

#include "render/volume_simd_ops.hpp"

namespace tsubu::detail {

struct SimdVec3 {
  __m256 x, y, z;
};

TSUBU_AVX2_INLINE __m256 simd_dot(const SimdVec3& a, const SimdVec3& b) {
  return _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(a.x, b.x), _mm256_mul_ps(a.y, b.y)),
                       _mm256_mul_ps(a.z, b.z));
}
TSUBU_AVX2_INLINE SimdVec3 simd_neg(const SimdVec3& a) {
  const __m256 m = _mm256_set1_ps(-0.0f);
  return {_mm256_xor_ps(a.x, m), _mm256_xor_ps(a.y, m), _mm256_xor_ps(a.z, m)};
}
TSUBU_AVX2_INLINE SimdVec3 simd_blend(const SimdVec3& a, const SimdVec3& b, __m256 m) {
  return {_mm256_blendv_ps(a.x, b.x, m), _mm256_blendv_ps(a.y, b.y, m),
          _mm256_blendv_ps(a.z, b.z, m)};
}

// The shaded colour of the lanes in `mask` (others come back as `color`):
// colour c, unit normal n, world position p, view direction v (unit, eye to
// point), as shade(s, c, n, p, v, lights, count).
TSUBU_AVX2_INLINE SimdVec3 simd_shade(const Shading& s, const SimdVec3& color, SimdVec3 n,
                                      const SimdVec3& p, const SimdVec3& v, const Light* lights,
                                      std::size_t count, __m256 mask) {
  if (!s.enabled() || count == 0) return color;
  const __m256 zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1.0f);
  if (s.two_sided) n = simd_blend(n, simd_neg(n), _mm256_cmp_ps(simd_dot(n, v), zero, _CMP_GT_OQ));
  const __m256 amb = _mm256_set1_ps(s.ambient);
  SimdVec3 out{_mm256_mul_ps(amb, color.x), _mm256_mul_ps(amb, color.y),
               _mm256_mul_ps(amb, color.z)};
  const bool specular = s.model != ShadingModel::Lambert && !(s.specular <= 0.0f);
  for (std::size_t i = 0; i < count; ++i) {
    const Light& l = lights[i];
    // Light::to_light.
    SimdVec3 d;
    if (l.type == LightType::Point) {
      d = {_mm256_sub_ps(_mm256_set1_ps(l.position.x), p.x),
           _mm256_sub_ps(_mm256_set1_ps(l.position.y), p.y),
           _mm256_sub_ps(_mm256_set1_ps(l.position.z), p.z)};
    } else {
      d = {_mm256_set1_ps(-l.direction.x), _mm256_set1_ps(-l.direction.y),
           _mm256_set1_ps(-l.direction.z)};
    }
    const __m256 len = _mm256_sqrt_ps(simd_dot(d, d));
    const __m256 has = _mm256_cmp_ps(len, zero, _CMP_GT_OQ);
    const SimdVec3 L = simd_blend(
        {zero, zero, one},
        {_mm256_div_ps(d.x, len), _mm256_div_ps(d.y, len), _mm256_div_ps(d.z, len)}, has);
    const __m256 ndl = simd_dot(n, L);
    const __m256 lit = _mm256_and_ps(mask, _mm256_cmp_ps(ndl, zero, _CMP_GT_OQ));
    if (_mm256_movemask_ps(lit) == 0) continue;
    const glm::vec3 lc = l.color * l.intensity;
    const __m256 lcx = _mm256_set1_ps(lc.x), lcy = _mm256_set1_ps(lc.y), lcz = _mm256_set1_ps(lc.z);
    // out += s.diffuse * ndl * color * lc
    const __m256 k = _mm256_mul_ps(_mm256_set1_ps(s.diffuse), ndl);
    out.x = _mm256_blendv_ps(
        out.x, _mm256_add_ps(out.x, _mm256_mul_ps(_mm256_mul_ps(k, color.x), lcx)), lit);
    out.y = _mm256_blendv_ps(
        out.y, _mm256_add_ps(out.y, _mm256_mul_ps(_mm256_mul_ps(k, color.y), lcy)), lit);
    out.z = _mm256_blendv_ps(
        out.z, _mm256_add_ps(out.z, _mm256_mul_ps(_mm256_mul_ps(k, color.z), lcz)), lit);
    if (!specular) continue;
    __m256 spec;
    if (s.model == ShadingModel::Phong) {
      const __m256 t = _mm256_mul_ps(_mm256_set1_ps(2.0f), ndl);
      const SimdVec3 R{_mm256_sub_ps(_mm256_mul_ps(t, n.x), L.x),
                       _mm256_sub_ps(_mm256_mul_ps(t, n.y), L.y),
                       _mm256_sub_ps(_mm256_mul_ps(t, n.z), L.z)};
      spec = simd_dot(R, simd_neg(v));
    } else {
      const SimdVec3 h{_mm256_sub_ps(L.x, v.x), _mm256_sub_ps(L.y, v.y), _mm256_sub_ps(L.z, v.z)};
      const __m256 hl = _mm256_sqrt_ps(simd_dot(h, h));
      const __m256 hp = _mm256_cmp_ps(hl, zero, _CMP_GT_OQ);
      const SimdVec3 hn{_mm256_div_ps(h.x, hl), _mm256_div_ps(h.y, hl), _mm256_div_ps(h.z, hl)};
      spec = _mm256_and_ps(hp, simd_dot(n, hn));
    }
    const __m256 sp = _mm256_and_ps(lit, _mm256_cmp_ps(spec, zero, _CMP_GT_OQ));
    const int sm = _mm256_movemask_ps(sp);
    if (sm == 0) continue;
    // std::min(spec, 1) is (1 < spec) ? 1 : spec; pow per lane.
    alignas(32) float base[8], pw[8];
    _mm256_store_ps(base, _mm256_min_ps(one, spec));
    for (int j = 0; j < 8; ++j) pw[j] = sm >> j & 1 ? std::pow(base[j], s.shininess) : 0.0f;
    const __m256 ks = _mm256_mul_ps(_mm256_set1_ps(s.specular), _mm256_load_ps(pw));
    out.x = _mm256_blendv_ps(out.x, _mm256_add_ps(out.x, _mm256_mul_ps(ks, lcx)), sp);
    out.y = _mm256_blendv_ps(out.y, _mm256_add_ps(out.y, _mm256_mul_ps(ks, lcy)), sp);
    out.z = _mm256_blendv_ps(out.z, _mm256_add_ps(out.z, _mm256_mul_ps(ks, lcz)), sp);
  }
  // glm::clamp(out, 0, 1) = min(max(out, 0), 1).
  const SimdVec3 c{_mm256_min_ps(one, _mm256_max_ps(zero, out.x)),
                   _mm256_min_ps(one, _mm256_max_ps(zero, out.y)),
                   _mm256_min_ps(one, _mm256_max_ps(zero, out.z))};
  return simd_blend(color, c, mask);
}

}  // namespace tsubu::detail
