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

// integer_power(x[b], n) in lanes for N batches: the same products in the
// same order, the batches' products interleaved.
template <int N>
TSUBU_AVX2_INLINE void simd_integer_power(const __m256* x, int n, __m256* r) {
  __m256 b[N];
  for (int j = 0; j < N; ++j) r[j] = _mm256_set1_ps(1.0f), b[j] = x[j];
  for (;;) {
    if (n & 1)
      for (int j = 0; j < N; ++j) r[j] = _mm256_mul_ps(r[j], b[j]);
    n >>= 1;
    if (n == 0) return;
    for (int j = 0; j < N; ++j) b[j] = _mm256_mul_ps(b[j], b[j]);
  }
}

// What simd_shade reads of the shading and the lights, worked out once (per
// tile's march for the queued hits, per round otherwise): a directional
// light's to_light and every light's colour times intensity (their own
// scalar code), the integer shininess, whether a point light reads the
// samples' world positions.
struct SimdShadeSetup {
  static constexpr std::size_t kLights = 4;  // lights whose terms are kept; others: per call
  const Shading* s = nullptr;
  const Light* lights = nullptr;
  std::size_t count = 0;
  bool point = false, specular = false;
  int power = -1;
  glm::vec3 to[kLights], lc[kLights];
};

inline SimdShadeSetup make_simd_shade_setup(const Shading& s, const Light* lights,
                                            std::size_t count) {
  SimdShadeSetup u;
  u.s = &s, u.lights = lights, u.count = count;
  u.specular = s.model != ShadingModel::Lambert && !(s.specular <= 0.0f);
  u.power = integer_shininess(s.shininess);
  for (std::size_t i = 0; i < count; ++i) {
    const Light& l = lights[i];
    if (l.type == LightType::Point) u.point = true;
    if (i < SimdShadeSetup::kLights) {
      u.to[i] = l.type == LightType::Point ? glm::vec3(0.0f) : l.to_light(glm::vec3(0.0f));
      u.lc[i] = l.color * l.intensity;
    }
  }
  return u;
}

// The shaded colour of the lanes in `mask[j]` of N batches j (others keep
// their colour): colour c[j] (shaded in place), unit normal n[j], world
// position p[j] (read only with a point light), view direction v[j] (unit,
// eye to point), as shade(s, c, n, p, v, lights, count) of the setup's
// shading and lights. The batches' operations are interleaved (independent
// chains for the core); a branch skips a step only when no lane of any batch
// needs it, and the lanes that do not are blended away as in one batch.
template <int N>
TSUBU_AVX2_INLINE void simd_shade(const SimdShadeSetup& u, SimdVec3* c, const SimdVec3* n_in,
                                  const SimdVec3* p, const SimdVec3* v, const __m256* mask) {
  const Shading& s = *u.s;
  if (!s.enabled() || u.count == 0) return;
  const __m256 zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1.0f);
  SimdVec3 n[N];
  for (int j = 0; j < N; ++j) n[j] = n_in[j];
  if (s.two_sided)
    for (int j = 0; j < N; ++j)
      n[j] =
          simd_blend(n[j], simd_neg(n[j]), _mm256_cmp_ps(simd_dot(n[j], v[j]), zero, _CMP_GT_OQ));
  const __m256 amb = _mm256_set1_ps(s.ambient);
  SimdVec3 out[N];
  for (int j = 0; j < N; ++j)
    out[j] = {_mm256_mul_ps(amb, c[j].x), _mm256_mul_ps(amb, c[j].y), _mm256_mul_ps(amb, c[j].z)};
  for (std::size_t i = 0; i < u.count; ++i) {
    const Light& l = u.lights[i];
    const bool kept = i < SimdShadeSetup::kLights;
    // Light::to_light; a directional light's is the same at every point.
    SimdVec3 L[N];
    if (l.type == LightType::Point) {
      for (int j = 0; j < N; ++j) {
        const SimdVec3 d{_mm256_sub_ps(_mm256_set1_ps(l.position.x), p[j].x),
                         _mm256_sub_ps(_mm256_set1_ps(l.position.y), p[j].y),
                         _mm256_sub_ps(_mm256_set1_ps(l.position.z), p[j].z)};
        const __m256 len = _mm256_sqrt_ps(simd_dot(d, d));
        const __m256 has = _mm256_cmp_ps(len, zero, _CMP_GT_OQ);
        L[j] = simd_blend(
            {zero, zero, one},
            {_mm256_div_ps(d.x, len), _mm256_div_ps(d.y, len), _mm256_div_ps(d.z, len)}, has);
      }
    } else {
      const glm::vec3 to = kept ? u.to[i] : l.to_light(glm::vec3(0.0f));
      for (int j = 0; j < N; ++j)
        L[j] = {_mm256_set1_ps(to.x), _mm256_set1_ps(to.y), _mm256_set1_ps(to.z)};
    }
    __m256 ndl[N], lit[N];
    int any = 0;
    for (int j = 0; j < N; ++j) {
      ndl[j] = simd_dot(n[j], L[j]);
      lit[j] = _mm256_and_ps(mask[j], _mm256_cmp_ps(ndl[j], zero, _CMP_GT_OQ));
      any |= _mm256_movemask_ps(lit[j]);
    }
    if (any == 0) continue;
    const glm::vec3 lc = kept ? u.lc[i] : l.color * l.intensity;
    const __m256 lcx = _mm256_set1_ps(lc.x), lcy = _mm256_set1_ps(lc.y), lcz = _mm256_set1_ps(lc.z);
    // out += s.diffuse * ndl * color * lc
    for (int j = 0; j < N; ++j) {
      const __m256 k = _mm256_mul_ps(_mm256_set1_ps(s.diffuse), ndl[j]);
      SimdVec3& o = out[j];
      o.x = _mm256_blendv_ps(o.x, _mm256_add_ps(o.x, _mm256_mul_ps(_mm256_mul_ps(k, c[j].x), lcx)),
                             lit[j]);
      o.y = _mm256_blendv_ps(o.y, _mm256_add_ps(o.y, _mm256_mul_ps(_mm256_mul_ps(k, c[j].y), lcy)),
                             lit[j]);
      o.z = _mm256_blendv_ps(o.z, _mm256_add_ps(o.z, _mm256_mul_ps(_mm256_mul_ps(k, c[j].z), lcz)),
                             lit[j]);
    }
    if (!u.specular) continue;
    __m256 spec[N];
    for (int j = 0; j < N; ++j) {
      if (s.model == ShadingModel::Phong) {
        const __m256 t = _mm256_mul_ps(_mm256_set1_ps(2.0f), ndl[j]);
        const SimdVec3 R{_mm256_sub_ps(_mm256_mul_ps(t, n[j].x), L[j].x),
                         _mm256_sub_ps(_mm256_mul_ps(t, n[j].y), L[j].y),
                         _mm256_sub_ps(_mm256_mul_ps(t, n[j].z), L[j].z)};
        spec[j] = simd_dot(R, simd_neg(v[j]));
      } else {
        const SimdVec3 h{_mm256_sub_ps(L[j].x, v[j].x), _mm256_sub_ps(L[j].y, v[j].y),
                         _mm256_sub_ps(L[j].z, v[j].z)};
        const __m256 hl = _mm256_sqrt_ps(simd_dot(h, h));
        const __m256 hp = _mm256_cmp_ps(hl, zero, _CMP_GT_OQ);
        const SimdVec3 hn{_mm256_div_ps(h.x, hl), _mm256_div_ps(h.y, hl), _mm256_div_ps(h.z, hl)};
        spec[j] = _mm256_and_ps(hp, simd_dot(n[j], hn));
      }
    }
    __m256 sp[N], base[N], pw[N];
    int sm[N], sm_any = 0;
    for (int j = 0; j < N; ++j) {
      sp[j] = _mm256_and_ps(lit[j], _mm256_cmp_ps(spec[j], zero, _CMP_GT_OQ));
      sm[j] = _mm256_movemask_ps(sp[j]);
      sm_any |= sm[j];
      // specular_power(std::min(spec, 1), shininess); std::min(spec, 1) is
      // (1 < spec) ? 1 : spec. Lanes outside `sp` are blended away below.
      base[j] = _mm256_min_ps(one, spec[j]);
    }
    if (sm_any == 0) continue;
    if (u.power >= 0) {
      simd_integer_power<N>(base, u.power, pw);
    } else {
      for (int j = 0; j < N; ++j) {
        alignas(32) float bs[8], w[8];
        _mm256_store_ps(bs, base[j]);
        for (int e = 0; e < 8; ++e) w[e] = sm[j] >> e & 1 ? std::pow(bs[e], s.shininess) : 0.0f;
        pw[j] = _mm256_load_ps(w);
      }
    }
    for (int j = 0; j < N; ++j) {
      const __m256 ks = _mm256_mul_ps(_mm256_set1_ps(s.specular), pw[j]);
      SimdVec3& o = out[j];
      o.x = _mm256_blendv_ps(o.x, _mm256_add_ps(o.x, _mm256_mul_ps(ks, lcx)), sp[j]);
      o.y = _mm256_blendv_ps(o.y, _mm256_add_ps(o.y, _mm256_mul_ps(ks, lcy)), sp[j]);
      o.z = _mm256_blendv_ps(o.z, _mm256_add_ps(o.z, _mm256_mul_ps(ks, lcz)), sp[j]);
    }
  }
  // glm::clamp(out, 0, 1) = min(max(out, 0), 1).
  for (int j = 0; j < N; ++j) {
    const SimdVec3 cl{_mm256_min_ps(one, _mm256_max_ps(zero, out[j].x)),
                      _mm256_min_ps(one, _mm256_max_ps(zero, out[j].y)),
                      _mm256_min_ps(one, _mm256_max_ps(zero, out[j].z))};
    c[j] = simd_blend(c[j], cl, mask[j]);
  }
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

// Whether the hit queue's flush takes the node gradients of interior cells
// from the values (float values with x-stride 1) instead of the gradient
// cache (the march then does not prefetch the cache).
template <class T>
constexpr bool simd_values_give_node_gradients(const GridSampler<T>& g) {
  if constexpr (std::is_same_v<T, float>)
    return g.ox == 1;
  else
    return false;
}

// shade_sample for the lanes in `hit[j]` of N batches j from their gradients
// g[j] in index units: the normal -(g * inv_spacing) through the normal
// matrix, kept where its length is finite and above 0, normalised, the world
// position (only a point light reads it: object-space rays ro + s rd, else
// unused) and simd_shade; c[j] (the classified colour) comes back shaded
// where the normal is kept. The batches' operations are interleaved.
template <int N, class T>
TSUBU_AVX2_INLINE void simd_shade_gradient(const VolumeView<T, UniformMap>& vol,
                                           const SimdShadeSetup& u, const __m256* hit,
                                           const SimdVec3* g, const __m256* s, const SimdVec3* ro,
                                           const SimdVec3* rd, const SimdVec3* vd, SimdVec3* c) {
  const __m256 zero = _mm256_setzero_ps();
  const glm::mat3& nm = vol.normal_matrix;
  const glm::mat4& mm = vol.model;
  const glm::vec3 iw = vol.map.inv_spacing;
  const __m256 sgn = _mm256_set1_ps(-0.0f);
  SimdVec3 nv[N];
  __m256 nl[N], ok[N];
  int any = 0;
  for (int j = 0; j < N; ++j) {
    const __m256 ngx = _mm256_xor_ps(_mm256_mul_ps(g[j].x, _mm256_set1_ps(iw.x)), sgn);
    const __m256 ngy = _mm256_xor_ps(_mm256_mul_ps(g[j].y, _mm256_set1_ps(iw.y)), sgn);
    const __m256 ngz = _mm256_xor_ps(_mm256_mul_ps(g[j].z, _mm256_set1_ps(iw.z)), sgn);
    __m256* nvc[3] = {&nv[j].x, &nv[j].y, &nv[j].z};
    for (int r = 0; r < 3; ++r)
      *nvc[r] = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(_mm256_set1_ps(nm[0][r]), ngx),
                                            _mm256_mul_ps(_mm256_set1_ps(nm[1][r]), ngy)),
                              _mm256_mul_ps(_mm256_set1_ps(nm[2][r]), ngz));
  }
  for (int j = 0; j < N; ++j) {
    nl[j] = _mm256_sqrt_ps(simd_dot(nv[j], nv[j]));
    ok[j] = _mm256_and_ps(
        hit[j],
        _mm256_and_ps(_mm256_cmp_ps(nl[j], zero, _CMP_GT_OQ),
                      _mm256_cmp_ps(nl[j], _mm256_set1_ps(std::numeric_limits<float>::infinity()),
                                    _CMP_LT_OQ)));
    any |= _mm256_movemask_ps(ok[j]);
  }
  if (any == 0) return;
  SimdVec3 nn[N], pw[N];
  for (int j = 0; j < N; ++j) {
    nn[j] = {_mm256_div_ps(nv[j].x, nl[j]), _mm256_div_ps(nv[j].y, nl[j]),
             _mm256_div_ps(nv[j].z, nl[j])};
    pw[j] = {zero, zero, zero};
    if (u.point) {
      const __m256 qx = _mm256_add_ps(ro[j].x, _mm256_mul_ps(s[j], rd[j].x));
      const __m256 qy = _mm256_add_ps(ro[j].y, _mm256_mul_ps(s[j], rd[j].y));
      const __m256 qz = _mm256_add_ps(ro[j].z, _mm256_mul_ps(s[j], rd[j].z));
      // glm's mat4 * vec4(q, 1): (m0 q.x + m1 q.y) + (m2 q.z + m3).
      __m256* pwc[3] = {&pw[j].x, &pw[j].y, &pw[j].z};
      for (int r = 0; r < 3; ++r)
        *pwc[r] = _mm256_add_ps(
            _mm256_add_ps(_mm256_mul_ps(_mm256_set1_ps(mm[0][r]), qx),
                          _mm256_mul_ps(_mm256_set1_ps(mm[1][r]), qy)),
            _mm256_add_ps(_mm256_mul_ps(_mm256_set1_ps(mm[2][r]), qz), _mm256_set1_ps(mm[3][r])));
    }
  }
  simd_shade<N>(u, c, nn, pw, vd, ok);
}

// One round of march_exact_simd with VolumeGradient::SampleDifferences
// (node gradients queue their hits: simd_flush_hits): the gradient, normal
// and shade() of the lanes in `hit` (bits `hm`), sample distance s,
// index-space position p, cell (ix, iy, iz) with fractions f, node index
// `base` and corners `cell`; cr, cg, cb (the classified colour) come back
// shaded. Lanes is the march's SimdLanes (its scratch arrays are used).
template <class T, class Lanes>
TSUBU_AVX2_INLINE void simd_shade_round(const VolumeView<T, UniformMap>& vol, Lanes& L, __m256i hit,
                                        int hm, __m256 s, __m256 px, __m256 py, __m256 pz,
                                        __m256 fx, __m256 fy, __m256 fz, __m256i ix, __m256i iy,
                                        __m256i iz, __m256i base, const SimdCell& cell, __m256i sy,
                                        __m256i sz, const __m256i* vin_max, __m256& cr, __m256& cg,
                                        __m256& cb) {
  const GridSampler<T>& g = vol.grid;
  _mm256_store_ps(L.px, px), _mm256_store_ps(L.py, py), _mm256_store_ps(L.pz, pz);
  _mm256_store_ps(L.fx, fx), _mm256_store_ps(L.fy, fy), _mm256_store_ps(L.fz, fz);
  simd_sti(L.ix, ix), simd_sti(L.iy, iy), simd_sti(L.iz, iz);
  // cell_gradient in lanes where the cell is at least one cell from every
  // face (the six interpolations share the cell's fractions).
  const __m256i inside = simd_interior_cells(hit, ix, iy, iz, vin_max);
  const int im = simd_bits(inside);
  if (im) {
    __m256 gx, gy, gz;
    simd_cell_gradient(g.values, base, inside, sy, sz, cell, fx, fy, fz, gx, gy, gz);
    _mm256_store_ps(L.gx, gx), _mm256_store_ps(L.gy, gy), _mm256_store_ps(L.gz, gz);
  }
  // Near a face: the scalar one-sided gradient.
  for (int l = 0; l < 8; ++l) {
    if (!((hm & ~im) >> l & 1)) continue;
    const GridCell c{{L.ix[l], L.iy[l], L.iz[l]}, {L.fx[l], L.fy[l], L.fz[l]}};
    const glm::vec3 gr = cell_gradient(g, c, glm::vec3(L.px[l], L.py[l], L.pz[l]));
    L.gx[l] = gr.x, L.gy[l] = gr.y, L.gz[l] = gr.z;
  }
  const SimdShadeSetup u = make_simd_shade_setup(*vol.shading, vol.lights, vol.light_count);
  const __m256 hm8 = _mm256_castsi256_ps(hit);
  const SimdVec3 gr{simd_ldf(L.gx), simd_ldf(L.gy), simd_ldf(L.gz)};
  const SimdVec3 ro{simd_ldf(L.rox), simd_ldf(L.roy), simd_ldf(L.roz)};
  const SimdVec3 rd{simd_ldf(L.rdx), simd_ldf(L.rdy), simd_ldf(L.rdz)};
  const SimdVec3 vd{simd_ldf(L.vdx), simd_ldf(L.vdy), simd_ldf(L.vdz)};
  SimdVec3 c{cr, cg, cb};
  simd_shade_gradient<1>(vol, u, &hm8, &gr, &s, &ro, &rd, &vd, &c);
  cr = c.x, cg = c.y, cb = c.z;
}

// Compaction of the shaded samples (march_exact_simd with node gradients):
// a sample's opacity alone decides its ray's termination, so the march
// queues each hit (its index-space position, distance, classified colour,
// weight w and lane) and shades the queue 24 at a time, then adds w c to each
// ray in queue order, which is its sample order; the queue is flushed before
// a lane's ray is finished or replaced. The same float operations as
// shading and compositing in the round, so the same bytes.
struct alignas(32) SimdHitQueue {
  // Shaded kBatches x 8 at a time, the batches interleaved (independent
  // latency chains for the core).
  static constexpr int kBatches = 3, kFlushAt = 8 * kBatches;
  static constexpr int kCapacity = kFlushAt + 8;  // under kFlushAt between rounds, plus one round
  float px[kCapacity], py[kCapacity], pz[kCapacity], s[kCapacity];
  float cr[kCapacity], cg[kCapacity], cb[kCapacity], w[kCapacity];
  std::int32_t lane[kCapacity];  // 0 ... 7 in every slot, used or not
  int count;
  bool ready;  // `setup` is set (at the first flush of the march)
  SimdShadeSetup setup;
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

// Appends the lanes `hm` of a round (in lane order) to q (q.count < kFlushAt).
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

// Per queue slot j, the lane lane[j]'s entries of three per-lane arrays.
TSUBU_AVX2_INLINE SimdVec3 simd_from_lanes(const float* x, const float* y, const float* z,
                                           __m256i lane) {
  return {_mm256_permutevar8x32_ps(simd_ldf(x), lane), _mm256_permutevar8x32_ps(simd_ldf(y), lane),
          _mm256_permutevar8x32_ps(simd_ldf(z), lane)};
}

// simd_value_node_gradient (volume_simd_ops.hpp) for N batches of 8 lanes,
// every lane's cell interior (batch j's node indices at base + 8 j): the
// same differences and lerps, vertical. Per lane 32 values: the rows
// x - 1 ... x + 2 at the cell's four (y, z) by one 16-byte load each (the
// cell's own values among them), and the (x, x + 1) pairs at y - 1, y + 2
// and z - 1, z + 2 by 8-byte loads. Each component is finished (its
// differences lerped along y, z, x) before the next is begun, so that few
// registers are live; the batches' steps are interleaved (independent
// chains for the core).
template <int N>
TSUBU_AVX2_INLINE void simd_value_node_gradient_batches(const float* v, std::ptrdiff_t oy,
                                                        std::ptrdiff_t oz, const std::int32_t* base,
                                                        const __m256* fx, const __m256* fy,
                                                        const __m256* fz, SimdVec3* gr) {
  const float* p[N][8];
  for (int j = 0; j < N; ++j)
    for (int l = 0; l < 8; ++l) p[j][l] = v + base[8 * j + l];
  // d/dx; V[j][i][jy][k]: the cells' values.
  __m256 V[N][2][2][2], yl[N][2][2];  // yl[j][k][i]: along y
  for (int k = 0; k < 2; ++k) {
    __m256 G[N][2][2];  // [j][jy][i]
    for (int jy = 0; jy < 2; ++jy)
      for (int j = 0; j < N; ++j) {
        __m256 r[4];
        simd_load_quads_t(p[j], -1 + jy * oy + k * oz, r);
        G[j][jy][0] = simd_half_difference(r[2], r[0]);
        G[j][jy][1] = simd_half_difference(r[3], r[1]);
        V[j][0][jy][k] = r[1], V[j][1][jy][k] = r[2];
      }
    for (int j = 0; j < N; ++j)
      for (int i = 0; i < 2; ++i) yl[j][k][i] = simd_lerp(G[j][0][i], G[j][1][i], fy[j]);
  }
  for (int j = 0; j < N; ++j) gr[j].x = simd_lerp_zx(yl[j], fz[j], fx[j]);
  // d/dy at (x + i, y + jy, z + k): jy = 0 is v[y + 1] - v[y - 1], jy = 1
  // v[y + 2] - v[y].
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < N; ++j) {
      __m256 m[2], q[2];
      simd_load_pairs(p[j], -oy + k * oz, m[0], m[1]);
      simd_load_pairs(p[j], 2 * oy + k * oz, q[0], q[1]);
      for (int i = 0; i < 2; ++i)
        yl[j][k][i] = simd_lerp(simd_half_difference(V[j][i][1][k], m[i]),
                                simd_half_difference(q[i], V[j][i][0][k]), fy[j]);
    }
  for (int j = 0; j < N; ++j) gr[j].y = simd_lerp_zx(yl[j], fz[j], fx[j]);
  // d/dz: k = 0 is v[z + 1] - v[z - 1], k = 1 v[z + 2] - v[z].
  __m256 G[N][2][2][2];  // [j][i][jy][k]
  for (int jy = 0; jy < 2; ++jy)
    for (int j = 0; j < N; ++j) {
      __m256 m[2], q[2];
      simd_load_pairs(p[j], -oz + jy * oy, m[0], m[1]);
      simd_load_pairs(p[j], 2 * oz + jy * oy, q[0], q[1]);
      for (int i = 0; i < 2; ++i) {
        G[j][i][jy][0] = simd_half_difference(V[j][i][jy][1], m[i]);
        G[j][i][jy][1] = simd_half_difference(q[i], V[j][i][jy][0]);
      }
    }
  for (int j = 0; j < N; ++j) {
    for (int k = 0; k < 2; ++k)
      for (int i = 0; i < 2; ++i) yl[j][k][i] = simd_lerp(G[j][i][0][k], G[j][i][1][k], fy[j]);
    gr[j].z = simd_lerp_zx(yl[j], fz[j], fx[j]);
  }
}

// The first nq (8 (N - 1) < nq <= 8 N) entries of q as N batches of 8 (see
// simd_flush_hits), each batch's node gradients and shading as in one batch,
// their operations interleaved where every batch has 3 or more interior
// cells.
template <int N, class T, class Lanes>
TSUBU_AVX2_INLINE void simd_flush_batches(const VolumeView<T, UniformMap>& vol, SimdHitQueue& q,
                                          int nq, Lanes& L, const __m256i* vin_max) {
  const GridSampler<T>& g = vol.grid;
  __m256 fx[N], fy[N], fz[N], hit[N];
  __m256i ix[N], iy[N], iz[N];
  for (int j = 0; j < N; ++j) {
    const int o = 8 * j;
    fx[j] = simd_locate_axis(simd_ldf(q.px + o), _mm256_set1_ps(g.hi.x),
                             _mm256_set1_epi32(g.cell_max.x), ix[j]);
    fy[j] = simd_locate_axis(simd_ldf(q.py + o), _mm256_set1_ps(g.hi.y),
                             _mm256_set1_epi32(g.cell_max.y), iy[j]);
    fz[j] = simd_locate_axis(simd_ldf(q.pz + o), _mm256_set1_ps(g.hi.z),
                             _mm256_set1_epi32(g.cell_max.z), iz[j]);
    hit[j] = _mm256_castsi256_ps(
        _mm256_cmpgt_epi32(_mm256_set1_epi32(nq - o), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7)));
  }
  // The node gradients: interior float cells from the values (in lanes when
  // 3 or more of a batch are interior), the rest from the cache one lane at
  // a time.
  SimdVec3 gr[N];
  int rest[N];
  for (int j = 0; j < N; ++j) rest[j] = nq - 8 * j >= 8 ? 0xff : (1 << (nq - 8 * j)) - 1;
  // in_lanes: every batch's gradients in lanes, else written to gs (zeros
  // outside their lanes).
  bool values = false, in_lanes = false;
  alignas(32) float gs[N][3][8];
  alignas(32) std::int32_t b[8 * N];
  int im[N] = {};
  if constexpr (std::is_same_v<T, float>) {
    if (simd_values_give_node_gradients(g)) {
      values = in_lanes = true;
      for (int j = 0; j < N; ++j) {
        const __m256i base = _mm256_add_epi32(
            ix[j], _mm256_add_epi32(
                       _mm256_mullo_epi32(iy[j], _mm256_set1_epi32(std::int32_t(g.stride_y))),
                       _mm256_mullo_epi32(iz[j], _mm256_set1_epi32(std::int32_t(g.stride_z)))));
        const __m256i inside =
            simd_interior_cells(_mm256_castps_si256(hit[j]), ix[j], iy[j], iz[j], vin_max);
        im[j] = simd_bits(inside);
        if (__builtin_popcount(unsigned(im[j])) >= 3) {
          // The other lanes take the first interior lane's cell.
          const __m256i first =
              _mm256_permutevar8x32_epi32(base, _mm256_set1_epi32(__builtin_ctz(unsigned(im[j]))));
          simd_sti(b + 8 * j, _mm256_blendv_epi8(first, base, inside));
        } else {
          in_lanes = false;
          simd_sti(b + 8 * j, base);
        }
        rest[j] &= ~im[j];
      }
      if (in_lanes) simd_value_node_gradient_batches<N>(g.values, g.oy, g.oz, b, fx, fy, fz, gr);
    }
  }
  if (!in_lanes) {
    for (int j = 0; j < N; ++j)
      for (int c = 0; c < 3; ++c) _mm256_store_ps(gs[j][c], _mm256_setzero_ps());
    if constexpr (std::is_same_v<T, float>) {
      for (int j = 0; values && j < N; ++j) {
        if (__builtin_popcount(unsigned(im[j])) >= 3) {
          SimdVec3 one;
          simd_value_node_gradient_batches<1>(g.values, g.oy, g.oz, b + 8 * j, fx + j, fy + j,
                                              fz + j, &one);
          _mm256_store_ps(gs[j][0], one.x), _mm256_store_ps(gs[j][1], one.y);
          _mm256_store_ps(gs[j][2], one.z);
        } else if (im[j]) {
          alignas(32) float f[3][8];
          _mm256_store_ps(f[0], fx[j]), _mm256_store_ps(f[1], fy[j]);
          _mm256_store_ps(f[2], fz[j]);
          simd_value_node_gradient(g.values, g.oy, g.oz, im[j], b + 8 * j, f[0], f[1], f[2],
                                   gs[j][0], gs[j][1], gs[j][2]);
        }
      }
    }
  }
  for (int j = 0; j < N; ++j) {
    if (!rest[j]) continue;
    if (in_lanes) {
      _mm256_store_ps(gs[j][0], gr[j].x), _mm256_store_ps(gs[j][1], gr[j].y);
      _mm256_store_ps(gs[j][2], gr[j].z);
    }
    alignas(32) std::int32_t i[3][8];
    alignas(32) float f[3][8];
    simd_sti(i[0], ix[j]), simd_sti(i[1], iy[j]), simd_sti(i[2], iz[j]);
    _mm256_store_ps(f[0], fx[j]), _mm256_store_ps(f[1], fy[j]), _mm256_store_ps(f[2], fz[j]);
    simd_node_gradient(*vol.node_gradients, rest[j], i[0], i[1], i[2], f[0], f[1], f[2], gs[j][0],
                       gs[j][1], gs[j][2]);
  }
  // The batches whose gradients went through gs.
  for (int j = 0; j < N; ++j)
    if (!in_lanes || rest[j]) gr[j] = {simd_ldf(gs[j][0]), simd_ldf(gs[j][1]), simd_ldf(gs[j][2])};
  // The rays' view directions (and for a point light their object-space
  // rays) from their lanes.
  const __m256 zero = _mm256_setzero_ps();
  SimdVec3 vd[N], ro[N], rd[N], c[N];
  __m256 s[N];
  for (int j = 0; j < N; ++j) {
    const int o = 8 * j;
    const __m256i lane = simd_ldi(q.lane + o);
    vd[j] = simd_from_lanes(L.vdx, L.vdy, L.vdz, lane);
    ro[j] = rd[j] = {zero, zero, zero};
    if (q.setup.point) {
      ro[j] = simd_from_lanes(L.rox, L.roy, L.roz, lane);
      rd[j] = simd_from_lanes(L.rdx, L.rdy, L.rdz, lane);
    }
    c[j] = {simd_ldf(q.cr + o), simd_ldf(q.cg + o), simd_ldf(q.cb + o)};
    s[j] = simd_ldf(q.s + o);
  }
  simd_shade_gradient<N>(vol, q.setup, hit, gr, s, ro, rd, vd, c);
  // integrate_exact's C += w c, per ray in sample order (the products w c in
  // lanes: the same float products).
  alignas(32) float wc[3][8 * N];
  for (int j = 0; j < N; ++j) {
    const __m256 w = simd_ldf(q.w + 8 * j);
    _mm256_store_ps(wc[0] + 8 * j, _mm256_mul_ps(w, c[j].x));
    _mm256_store_ps(wc[1] + 8 * j, _mm256_mul_ps(w, c[j].y));
    _mm256_store_ps(wc[2] + 8 * j, _mm256_mul_ps(w, c[j].z));
  }
  for (int e = 0; e < nq; ++e) {
    const int l = q.lane[e];
    L.r[l] = L.r[l] + wc[0][e];
    L.g[l] = L.g[l] + wc[1][e];
    L.b[l] = L.b[l] + wc[2][e];
  }
}

// Shades the first nq (1 ... kFlushAt) entries of q, adds w c to their rays
// in queue order and drops them from q. The cell and fractions come from the
// position by GridSampler::locate's operations (as in the march); the node
// gradients of interior float cells from the values, the others from the
// cache (interpolate_gradient's operations either way). More than 8 entries
// are shaded as batches of 8 whose operations are interleaved.
// Out of line: the march runs it in about one round in eight, and its
// shading inlined there too would crowd the march's own code.
template <class T, class Lanes>
__attribute__((target("avx2"), noinline)) void simd_flush_hits(const VolumeView<T, UniformMap>& vol,
                                                               SimdHitQueue& q, int nq, Lanes& L,
                                                               const __m256i* vin_max) {
  if (!q.ready) q.setup = make_simd_shade_setup(*vol.shading, vol.lights, vol.light_count);
  q.ready = true;
  static_assert(SimdHitQueue::kBatches >= 1 && SimdHitQueue::kBatches <= 3);
  if (SimdHitQueue::kBatches == 3 && nq > 16)
    simd_flush_batches<3>(vol, q, nq, L, vin_max);
  else if (SimdHitQueue::kBatches >= 2 && nq > 8)
    simd_flush_batches<2>(vol, q, nq, L, vin_max);
  else
    simd_flush_batches<1>(vol, q, nq, L, vin_max);
  const int left = q.count - nq;
  if (left > 0) {
    // nq is kFlushAt here: the entries kFlushAt ... count - 1 (under 8) move down.
    constexpr int o = SimdHitQueue::kFlushAt;
    float* f[] = {q.px, q.py, q.pz, q.s, q.cr, q.cg, q.cb, q.w};
    for (float* a : f) _mm256_store_ps(a, _mm256_load_ps(a + o));
    _mm256_store_si256(reinterpret_cast<__m256i*>(q.lane),
                       _mm256_load_si256(reinterpret_cast<const __m256i*>(q.lane + o)));
  }
  q.count = left;
}

}  // namespace tsubu::detail
