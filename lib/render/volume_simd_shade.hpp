// shade() of tsubu/render/light.hpp (lib/render/light.cpp) for 8 samples in
// AVX2 lanes, for the SIMD volume march: the same float operations in the
// same order per lane (glm's dot is (x + y) + z, its clamp min(max(x, 0), 1)),
// the per-lane branches as masks, the specular power by the same squarings
// (detail::integer_power) or, for a shininess that is not a small integer,
// std::pow called per lane, so each lane gets shade()'s bytes. Internal.
#pragma once

#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "tsubu/render/light.hpp"

#include "render/specular_power.hpp"
#include "render/volume_ray_integrator.hpp"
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

// integer_power(x, n) in lanes: the same products in the same order.
TSUBU_AVX2_INLINE __m256 simd_integer_power(__m256 x, int n) {
  __m256 r = _mm256_set1_ps(1.0f), b = x;
  for (;;) {
    if (n & 1) r = _mm256_mul_ps(r, b);
    n >>= 1;
    if (n == 0) return r;
    b = _mm256_mul_ps(b, b);
  }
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
  const int power = integer_shininess(s.shininess);
  for (std::size_t i = 0; i < count; ++i) {
    const Light& l = lights[i];
    // Light::to_light; a directional light's is the same at every point (its
    // own scalar code, once).
    SimdVec3 L;
    if (l.type == LightType::Point) {
      const SimdVec3 d{_mm256_sub_ps(_mm256_set1_ps(l.position.x), p.x),
                       _mm256_sub_ps(_mm256_set1_ps(l.position.y), p.y),
                       _mm256_sub_ps(_mm256_set1_ps(l.position.z), p.z)};
      const __m256 len = _mm256_sqrt_ps(simd_dot(d, d));
      const __m256 has = _mm256_cmp_ps(len, zero, _CMP_GT_OQ);
      L = simd_blend({zero, zero, one},
                     {_mm256_div_ps(d.x, len), _mm256_div_ps(d.y, len), _mm256_div_ps(d.z, len)},
                     has);
    } else {
      const glm::vec3 to = l.to_light(glm::vec3(0.0f));
      L = {_mm256_set1_ps(to.x), _mm256_set1_ps(to.y), _mm256_set1_ps(to.z)};
    }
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
    // specular_power(std::min(spec, 1), shininess); std::min(spec, 1) is
    // (1 < spec) ? 1 : spec. Lanes outside `sp` are blended away below.
    const __m256 base = _mm256_min_ps(one, spec);
    __m256 pw;
    if (power >= 0) {
      pw = simd_integer_power(base, power);
    } else {
      alignas(32) float b[8], w[8];
      _mm256_store_ps(b, base);
      for (int j = 0; j < 8; ++j) w[j] = sm >> j & 1 ? std::pow(b[j], s.shininess) : 0.0f;
      pw = _mm256_load_ps(w);
    }
    const __m256 ks = _mm256_mul_ps(_mm256_set1_ps(s.specular), pw);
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

// Whether a point light is among `lights`: only a point light reads the
// samples' world positions.
inline bool has_point_light(const Light* lights, std::size_t count) {
  return std::any_of(lights, lights + count,
                     [](const Light& l) { return l.type == LightType::Point; });
}

// The lanes of `hit` whose cell (ix, iy, iz) has 1 <= i < vin_max per axis.
TSUBU_AVX2_INLINE __m256i simd_interior_cells(__m256i hit, __m256i ix, __m256i iy, __m256i iz,
                                              const __m256i* vin_max) {
  const __m256i izero = _mm256_setzero_si256();
  return _mm256_and_si256(
      hit,
      _mm256_and_si256(_mm256_and_si256(_mm256_cmpgt_epi32(ix, izero),
                                        _mm256_and_si256(_mm256_cmpgt_epi32(iy, izero),
                                                         _mm256_cmpgt_epi32(iz, izero))),
                       _mm256_and_si256(_mm256_cmpgt_epi32(vin_max[0], ix),
                                        _mm256_and_si256(_mm256_cmpgt_epi32(vin_max[1], iy),
                                                         _mm256_cmpgt_epi32(vin_max[2], iz)))));
}

// Whether simd_shade_round takes the node gradients of interior cells from
// the values (float values with x-stride 1) instead of the gradient cache.
template <class T>
constexpr bool simd_values_give_node_gradients(const GridSampler<T>& g) {
  if constexpr (std::is_same_v<T, float>)
    return g.ox == 1;
  else
    return false;
}

// One round of march_exact_simd<true>: the gradient, normal and shade() of
// the lanes in `hit` (bits `hm`), sample distance s, index-space position p,
// cell (ix, iy, iz) with fractions f, node index `base` and corners `cell`;
// cr, cg, cb (the classified colour) come back shaded. Lanes is the march's
// SimdLanes (its scratch arrays are used).
template <class T, class Lanes>
TSUBU_AVX2_INLINE void simd_shade_round(const VolumeView<T, UniformMap>& vol, Lanes& L, __m256i hit,
                                        int hm, __m256 s, __m256 px, __m256 py, __m256 pz,
                                        __m256 fx, __m256 fy, __m256 fz, __m256i ix, __m256i iy,
                                        __m256i iz, __m256i base, const SimdCell& cell, __m256i sy,
                                        __m256i sz, const __m256i* vin_max, __m256& cr, __m256& cg,
                                        __m256& cb) {
  const GridSampler<T>& g = vol.grid;
  const __m256 zero = _mm256_setzero_ps();
  _mm256_store_ps(L.cr, cr);
  _mm256_store_ps(L.cg, cg);
  _mm256_store_ps(L.cb, cb);
  _mm256_store_ps(L.s, s);
  _mm256_store_ps(L.px, px), _mm256_store_ps(L.py, py), _mm256_store_ps(L.pz, pz);
  _mm256_store_ps(L.fx, fx), _mm256_store_ps(L.fy, fy), _mm256_store_ps(L.fz, fz);
  simd_sti(L.ix, ix), simd_sti(L.iy, iy), simd_sti(L.iz, iz);
  // The lanes whose cell is at least one cell from every face
  // (cell_gradient's interior; there every node of the cell is an interior
  // node of build_node_gradients too).
  const __m256i inside = simd_interior_cells(hit, ix, iy, iz, vin_max);
  if (vol.node_gradients) {
    // VolumeGradient::NodeDifferences: interpolated node gradients; for
    // float values in interior cells, from the values (same bytes, no read
    // of the gradient cache, which the march does not prefetch then).
    int rest = hm;
    if constexpr (std::is_same_v<T, float>) {
      if (simd_values_give_node_gradients(g)) {
        const int im = simd_bits(inside);
        alignas(32) std::int32_t b[8];
        simd_sti(b, base);
        if (__builtin_popcount(unsigned(im)) >= 3)
          simd_value_node_gradient_soa(g.values, g.oy, g.oz, im, b, fx, fy, fz, L.gx, L.gy, L.gz);
        else if (im)
          simd_value_node_gradient(g.values, g.oy, g.oz, im, b, L.fx, L.fy, L.fz, L.gx, L.gy, L.gz);
        rest &= ~im;
      }
    }
    simd_node_gradient(*vol.node_gradients, rest, L.ix, L.iy, L.iz, L.fx, L.fy, L.fz, L.gx, L.gy,
                       L.gz);
  } else {
    // cell_gradient in lanes where the cell is at least one cell from
    // every face (the six interpolations share the cell's fractions).
    const int im = simd_bits(inside);
    if (im) {
      __m256 gx, gy, gz;
      simd_cell_gradient(g.values, base, inside, sy, sz, cell, fx, fy, fz, gx, gy, gz);
      _mm256_store_ps(L.gx, gx), _mm256_store_ps(L.gy, gy), _mm256_store_ps(L.gz, gz);
    }
    // Near a face: the scalar one-sided gradient.
    for (int l = 0; l < 8; ++l) {
      if (!((hm & ~im) >> l & 1)) continue;
      const GridCell cell{{L.ix[l], L.iy[l], L.iz[l]}, {L.fx[l], L.fy[l], L.fz[l]}};
      const glm::vec3 gr = cell_gradient(g, cell, glm::vec3(L.px[l], L.py[l], L.pz[l]));
      L.gx[l] = gr.x, L.gy[l] = gr.y, L.gz[l] = gr.z;
    }
  }
  // shade_sample: the normal, the world position, shade().
  const glm::mat3& nm = vol.normal_matrix;
  const glm::mat4& mm = vol.model;
  const glm::vec3 iw = vol.map.inv_spacing;
  const __m256 sgn = _mm256_set1_ps(-0.0f);
  const __m256 ngx = _mm256_xor_ps(_mm256_mul_ps(simd_ldf(L.gx), _mm256_set1_ps(iw.x)), sgn);
  const __m256 ngy = _mm256_xor_ps(_mm256_mul_ps(simd_ldf(L.gy), _mm256_set1_ps(iw.y)), sgn);
  const __m256 ngz = _mm256_xor_ps(_mm256_mul_ps(simd_ldf(L.gz), _mm256_set1_ps(iw.z)), sgn);
  SimdVec3 nv;
  __m256* nvc[3] = {&nv.x, &nv.y, &nv.z};
  for (int r = 0; r < 3; ++r)
    *nvc[r] = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(_mm256_set1_ps(nm[0][r]), ngx),
                                          _mm256_mul_ps(_mm256_set1_ps(nm[1][r]), ngy)),
                            _mm256_mul_ps(_mm256_set1_ps(nm[2][r]), ngz));
  const __m256 nl = _mm256_sqrt_ps(simd_dot(nv, nv));
  const __m256 ok = _mm256_and_ps(
      _mm256_castsi256_ps(hit),
      _mm256_and_ps(
          _mm256_cmp_ps(nl, zero, _CMP_GT_OQ),
          _mm256_cmp_ps(nl, _mm256_set1_ps(std::numeric_limits<float>::infinity()), _CMP_LT_OQ)));
  if (_mm256_movemask_ps(ok)) {
    const SimdVec3 nn{_mm256_div_ps(nv.x, nl), _mm256_div_ps(nv.y, nl), _mm256_div_ps(nv.z, nl)};
    // The world position: only a point light reads it.
    SimdVec3 pw{zero, zero, zero};
    if (has_point_light(vol.lights, vol.light_count)) {
      const __m256 qx = _mm256_add_ps(simd_ldf(L.rox), _mm256_mul_ps(s, simd_ldf(L.rdx)));
      const __m256 qy = _mm256_add_ps(simd_ldf(L.roy), _mm256_mul_ps(s, simd_ldf(L.rdy)));
      const __m256 qz = _mm256_add_ps(simd_ldf(L.roz), _mm256_mul_ps(s, simd_ldf(L.rdz)));
      // glm's mat4 * vec4(q, 1): (m0 q.x + m1 q.y) + (m2 q.z + m3).
      __m256* pwc[3] = {&pw.x, &pw.y, &pw.z};
      for (int r = 0; r < 3; ++r)
        *pwc[r] = _mm256_add_ps(
            _mm256_add_ps(_mm256_mul_ps(_mm256_set1_ps(mm[0][r]), qx),
                          _mm256_mul_ps(_mm256_set1_ps(mm[1][r]), qy)),
            _mm256_add_ps(_mm256_mul_ps(_mm256_set1_ps(mm[2][r]), qz), _mm256_set1_ps(mm[3][r])));
    }
    const SimdVec3 vd{simd_ldf(L.vdx), simd_ldf(L.vdy), simd_ldf(L.vdz)};
    const SimdVec3 c =
        simd_shade(*vol.shading, {cr, cg, cb}, nn, pw, vd, vol.lights, vol.light_count, ok);
    cr = c.x, cg = c.y, cb = c.z;
  }
}

// Compaction of the shaded samples (march_exact_simd with node gradients):
// a sample's opacity alone decides its ray's termination, so the march
// queues each hit (its index-space position, distance, classified colour,
// weight w and lane) and shades the queue 8 at a time, then adds w c to each
// ray in queue order, which is its sample order; the queue is flushed before
// a lane's ray is finished or replaced. The same float operations as
// shading and compositing in the round, so the same bytes.
struct alignas(32) SimdHitQueue {
  static constexpr int kCapacity = 16;  // under 8 between rounds, plus one round
  float px[kCapacity], py[kCapacity], pz[kCapacity], s[kCapacity];
  float cr[kCapacity], cg[kCapacity], cb[kCapacity], w[kCapacity];
  std::int32_t lane[kCapacity];
  int count;
};

// simd_shade_round's per-lane scratch for a chunk of the queue.
struct alignas(32) SimdShadeScratch {
  float s[8], px[8], py[8], pz[8], fx[8], fy[8], fz[8];
  std::int32_t ix[8], iy[8], iz[8];
  float cr[8], cg[8], cb[8], gx[8], gy[8], gz[8];
  float rox[8], roy[8], roz[8], rdx[8], rdy[8], rdz[8], vdx[8], vdy[8], vdz[8];
};

// For each 8-bit mask, the indices of its set bits in ascending order (then
// zeros): _mm256_permutevar8x32 with it packs the masked lanes down.
struct SimdCompressTable {
  alignas(32) std::int32_t idx[256][8];
};
constexpr SimdCompressTable make_simd_compress_table() {
  SimdCompressTable t{};
  for (int m = 0; m < 256; ++m) {
    int n = 0;
    for (int l = 0; l < 8; ++l)
      if (m >> l & 1) t.idx[m][n++] = l;
  }
  return t;
}
inline constexpr SimdCompressTable kSimdCompress = make_simd_compress_table();

TSUBU_AVX2_INLINE void simd_put_packed(float* dst, __m256 v, __m256i idx) {
  _mm256_storeu_ps(dst, _mm256_permutevar8x32_ps(v, idx));
}

// Appends the lanes `hm` of a round (in lane order) to q (q.count < 8).
TSUBU_AVX2_INLINE void simd_queue_hits(SimdHitQueue& q, int hm, __m256 px, __m256 py, __m256 pz,
                                       __m256 s, __m256 cr, __m256 cg, __m256 cb, __m256 w) {
  const __m256i idx = _mm256_load_si256(reinterpret_cast<const __m256i*>(kSimdCompress.idx[hm]));
  const int c = q.count;
  simd_put_packed(q.px + c, px, idx), simd_put_packed(q.py + c, py, idx);
  simd_put_packed(q.pz + c, pz, idx), simd_put_packed(q.s + c, s, idx);
  simd_put_packed(q.cr + c, cr, idx), simd_put_packed(q.cg + c, cg, idx);
  simd_put_packed(q.cb + c, cb, idx), simd_put_packed(q.w + c, w, idx);
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(q.lane + c), idx);
  q.count = c + __builtin_popcount(unsigned(hm));
}

// Shades the first nq (1 ... 8) entries of q, adds w c to their rays in
// queue order and drops them from q. The cell and fractions come from the
// position by GridSampler::locate's operations (as in the march).
// Out of line: the march runs it in about one round in four, and its
// shading inlined there too would crowd the march's own code.
template <class T, class Lanes>
__attribute__((target("avx2"), noinline)) void simd_flush_hits(const VolumeView<T, UniformMap>& vol,
                                                               SimdHitQueue& q, int nq, Lanes& L,
                                                               const __m256i* vin_max) {
  const GridSampler<T>& g = vol.grid;
  const __m256 px = simd_ldf(q.px), py = simd_ldf(q.py), pz = simd_ldf(q.pz);
  __m256i ix, iy, iz;
  const __m256 fx =
      simd_locate_axis(px, _mm256_set1_ps(g.hi.x), _mm256_set1_epi32(g.cell_max.x), ix);
  const __m256 fy =
      simd_locate_axis(py, _mm256_set1_ps(g.hi.y), _mm256_set1_epi32(g.cell_max.y), iy);
  const __m256 fz =
      simd_locate_axis(pz, _mm256_set1_ps(g.hi.z), _mm256_set1_epi32(g.cell_max.z), iz);
  const __m256i sy = _mm256_set1_epi32(std::int32_t(g.stride_y)),
                sz = _mm256_set1_epi32(std::int32_t(g.stride_z));
  const __m256i base = _mm256_add_epi32(
      ix, _mm256_add_epi32(_mm256_mullo_epi32(iy, sy), _mm256_mullo_epi32(iz, sz)));
  // The rays' view directions (and for a point light their object-space
  // rays) from their lanes.
  SimdShadeScratch H;
  const auto from_lanes = [&](float* dst, const float* src) {
    for (int j = 0; j < 8; ++j) dst[j] = src[q.lane[j]];
  };
  from_lanes(H.vdx, L.vdx), from_lanes(H.vdy, L.vdy), from_lanes(H.vdz, L.vdz);
  const bool point = has_point_light(vol.lights, vol.light_count);
  if (point) {
    from_lanes(H.rox, L.rox), from_lanes(H.roy, L.roy), from_lanes(H.roz, L.roz);
    from_lanes(H.rdx, L.rdx), from_lanes(H.rdy, L.rdy), from_lanes(H.rdz, L.rdz);
  }
  const int hm = (1 << nq) - 1;
  const __m256i hit =
      _mm256_cmpgt_epi32(_mm256_set1_epi32(nq), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
  __m256 cr = simd_ldf(q.cr), cg = simd_ldf(q.cg), cb = simd_ldf(q.cb);
  simd_shade_round(vol, H, hit, hm, simd_ldf(q.s), px, py, pz, fx, fy, fz, ix, iy, iz, base,
                   SimdCell{}, sy, sz, vin_max, cr, cg, cb);
  _mm256_store_ps(H.cr, cr), _mm256_store_ps(H.cg, cg), _mm256_store_ps(H.cb, cb);
  // integrate_exact's C += w c, per ray in sample order.
  for (int j = 0; j < nq; ++j) {
    const int l = q.lane[j];
    L.r[l] = L.r[l] + q.w[j] * H.cr[j];
    L.g[l] = L.g[l] + q.w[j] * H.cg[j];
    L.b[l] = L.b[l] + q.w[j] * H.cb[j];
  }
  const int rest = q.count - nq;
  if (rest > 0) {
    // nq is 8 here: the entries 8 ... count - 1 move down.
    float* f[] = {q.px, q.py, q.pz, q.s, q.cr, q.cg, q.cb, q.w};
    for (float* a : f) _mm256_store_ps(a, _mm256_load_ps(a + 8));
    _mm256_store_si256(reinterpret_cast<__m256i*>(q.lane),
                       _mm256_load_si256(reinterpret_cast<const __m256i*>(q.lane + 8)));
  }
  q.count = rest;
}

}  // namespace tsubu::detail
