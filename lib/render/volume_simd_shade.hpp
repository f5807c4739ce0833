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

// The shaded colour of the lanes in `mask` (others come back as `color`):
// colour c, unit normal n, world position p (read only with a point light),
// view direction v (unit, eye to point), as shade(s, c, n, p, v, lights,
// count) of the setup's shading and lights.
TSUBU_AVX2_INLINE SimdVec3 simd_shade(const SimdShadeSetup& u, const SimdVec3& color, SimdVec3 n,
                                      const SimdVec3& p, const SimdVec3& v, __m256 mask) {
  const Shading& s = *u.s;
  if (!s.enabled() || u.count == 0) return color;
  const __m256 zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1.0f);
  if (s.two_sided) n = simd_blend(n, simd_neg(n), _mm256_cmp_ps(simd_dot(n, v), zero, _CMP_GT_OQ));
  const __m256 amb = _mm256_set1_ps(s.ambient);
  SimdVec3 out{_mm256_mul_ps(amb, color.x), _mm256_mul_ps(amb, color.y),
               _mm256_mul_ps(amb, color.z)};
  for (std::size_t i = 0; i < u.count; ++i) {
    const Light& l = u.lights[i];
    const bool kept = i < SimdShadeSetup::kLights;
    // Light::to_light; a directional light's is the same at every point.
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
      const glm::vec3 to = kept ? u.to[i] : l.to_light(glm::vec3(0.0f));
      L = {_mm256_set1_ps(to.x), _mm256_set1_ps(to.y), _mm256_set1_ps(to.z)};
    }
    const __m256 ndl = simd_dot(n, L);
    const __m256 lit = _mm256_and_ps(mask, _mm256_cmp_ps(ndl, zero, _CMP_GT_OQ));
    if (_mm256_movemask_ps(lit) == 0) continue;
    const glm::vec3 lc = kept ? u.lc[i] : l.color * l.intensity;
    const __m256 lcx = _mm256_set1_ps(lc.x), lcy = _mm256_set1_ps(lc.y), lcz = _mm256_set1_ps(lc.z);
    // out += s.diffuse * ndl * color * lc
    const __m256 k = _mm256_mul_ps(_mm256_set1_ps(s.diffuse), ndl);
    out.x = _mm256_blendv_ps(
        out.x, _mm256_add_ps(out.x, _mm256_mul_ps(_mm256_mul_ps(k, color.x), lcx)), lit);
    out.y = _mm256_blendv_ps(
        out.y, _mm256_add_ps(out.y, _mm256_mul_ps(_mm256_mul_ps(k, color.y), lcy)), lit);
    out.z = _mm256_blendv_ps(
        out.z, _mm256_add_ps(out.z, _mm256_mul_ps(_mm256_mul_ps(k, color.z), lcz)), lit);
    if (!u.specular) continue;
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
    if (u.power >= 0) {
      pw = simd_integer_power(base, u.power);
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

// shade_sample for the lanes in `hit` from their gradients g in index units:
// the normal -(g * inv_spacing) through the normal matrix, kept where its
// length is finite and above 0, normalised, the world position (only a point
// light reads it: object-space rays ro + s rd, else unused) and simd_shade;
// cr, cg, cb come back shaded where the normal is kept.
template <class T>
TSUBU_AVX2_INLINE void simd_shade_gradient(const VolumeView<T, UniformMap>& vol,
                                           const SimdShadeSetup& u, __m256 hit, __m256 gx,
                                           __m256 gy, __m256 gz, __m256 s, const SimdVec3& ro,
                                           const SimdVec3& rd, const SimdVec3& vd, __m256& cr,
                                           __m256& cg, __m256& cb) {
  const __m256 zero = _mm256_setzero_ps();
  const glm::mat3& nm = vol.normal_matrix;
  const glm::mat4& mm = vol.model;
  const glm::vec3 iw = vol.map.inv_spacing;
  const __m256 sgn = _mm256_set1_ps(-0.0f);
  const __m256 ngx = _mm256_xor_ps(_mm256_mul_ps(gx, _mm256_set1_ps(iw.x)), sgn);
  const __m256 ngy = _mm256_xor_ps(_mm256_mul_ps(gy, _mm256_set1_ps(iw.y)), sgn);
  const __m256 ngz = _mm256_xor_ps(_mm256_mul_ps(gz, _mm256_set1_ps(iw.z)), sgn);
  SimdVec3 nv;
  __m256* nvc[3] = {&nv.x, &nv.y, &nv.z};
  for (int r = 0; r < 3; ++r)
    *nvc[r] = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(_mm256_set1_ps(nm[0][r]), ngx),
                                          _mm256_mul_ps(_mm256_set1_ps(nm[1][r]), ngy)),
                            _mm256_mul_ps(_mm256_set1_ps(nm[2][r]), ngz));
  const __m256 nl = _mm256_sqrt_ps(simd_dot(nv, nv));
  const __m256 ok = _mm256_and_ps(
      hit, _mm256_and_ps(_mm256_cmp_ps(nl, zero, _CMP_GT_OQ),
                         _mm256_cmp_ps(nl, _mm256_set1_ps(std::numeric_limits<float>::infinity()),
                                       _CMP_LT_OQ)));
  if (_mm256_movemask_ps(ok) == 0) return;
  const SimdVec3 nn{_mm256_div_ps(nv.x, nl), _mm256_div_ps(nv.y, nl), _mm256_div_ps(nv.z, nl)};
  SimdVec3 pw{zero, zero, zero};
  if (u.point) {
    const __m256 qx = _mm256_add_ps(ro.x, _mm256_mul_ps(s, rd.x));
    const __m256 qy = _mm256_add_ps(ro.y, _mm256_mul_ps(s, rd.y));
    const __m256 qz = _mm256_add_ps(ro.z, _mm256_mul_ps(s, rd.z));
    // glm's mat4 * vec4(q, 1): (m0 q.x + m1 q.y) + (m2 q.z + m3).
    __m256* pwc[3] = {&pw.x, &pw.y, &pw.z};
    for (int r = 0; r < 3; ++r)
      *pwc[r] = _mm256_add_ps(
          _mm256_add_ps(_mm256_mul_ps(_mm256_set1_ps(mm[0][r]), qx),
                        _mm256_mul_ps(_mm256_set1_ps(mm[1][r]), qy)),
          _mm256_add_ps(_mm256_mul_ps(_mm256_set1_ps(mm[2][r]), qz), _mm256_set1_ps(mm[3][r])));
  }
  const SimdVec3 c = simd_shade(u, {cr, cg, cb}, nn, pw, vd, ok);
  cr = c.x, cg = c.y, cb = c.z;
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
  simd_shade_gradient(vol, u, _mm256_castsi256_ps(hit), simd_ldf(L.gx), simd_ldf(L.gy),
                      simd_ldf(L.gz), s, {simd_ldf(L.rox), simd_ldf(L.roy), simd_ldf(L.roz)},
                      {simd_ldf(L.rdx), simd_ldf(L.rdy), simd_ldf(L.rdz)},
                      {simd_ldf(L.vdx), simd_ldf(L.vdy), simd_ldf(L.vdz)}, cr, cg, cb);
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

// Per queue slot j, the lane lane[j]'s entries of three per-lane arrays.
TSUBU_AVX2_INLINE SimdVec3 simd_from_lanes(const float* x, const float* y, const float* z,
                                           __m256i lane) {
  return {_mm256_permutevar8x32_ps(simd_ldf(x), lane), _mm256_permutevar8x32_ps(simd_ldf(y), lane),
          _mm256_permutevar8x32_ps(simd_ldf(z), lane)};
}

// Shades the first nq (1 ... 8) entries of q, adds w c to their rays in
// queue order and drops them from q. The cell and fractions come from the
// position by GridSampler::locate's operations (as in the march); the node
// gradients of interior float cells from the values, the others from the
// cache (interpolate_gradient's operations either way).
// Out of line: the march runs it in about one round in four, and its
// shading inlined there too would crowd the march's own code.
template <class T, class Lanes>
__attribute__((target("avx2"), noinline)) void simd_flush_hits(const VolumeView<T, UniformMap>& vol,
                                                               SimdHitQueue& q, int nq, Lanes& L,
                                                               const __m256i* vin_max) {
  const GridSampler<T>& g = vol.grid;
  if (!q.ready) q.setup = make_simd_shade_setup(*vol.shading, vol.lights, vol.light_count);
  q.ready = true;
  const __m256 px = simd_ldf(q.px), py = simd_ldf(q.py), pz = simd_ldf(q.pz);
  __m256i ix, iy, iz;
  const __m256 fx =
      simd_locate_axis(px, _mm256_set1_ps(g.hi.x), _mm256_set1_epi32(g.cell_max.x), ix);
  const __m256 fy =
      simd_locate_axis(py, _mm256_set1_ps(g.hi.y), _mm256_set1_epi32(g.cell_max.y), iy);
  const __m256 fz =
      simd_locate_axis(pz, _mm256_set1_ps(g.hi.z), _mm256_set1_epi32(g.cell_max.z), iz);
  const __m256i hit =
      _mm256_cmpgt_epi32(_mm256_set1_epi32(nq), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
  // The node gradients: interior float cells from the values (in lanes when
  // 3 or more are interior), the rest from the cache one lane at a time.
  alignas(32) float gx[8] = {}, gy[8] = {}, gz[8] = {};
  int rest = (1 << nq) - 1;
  if constexpr (std::is_same_v<T, float>) {
    if (simd_values_give_node_gradients(g)) {
      const __m256i base = _mm256_add_epi32(
          ix,
          _mm256_add_epi32(_mm256_mullo_epi32(iy, _mm256_set1_epi32(std::int32_t(g.stride_y))),
                           _mm256_mullo_epi32(iz, _mm256_set1_epi32(std::int32_t(g.stride_z)))));
      const __m256i inside = simd_interior_cells(hit, ix, iy, iz, vin_max);
      const int im = simd_bits(inside);
      alignas(32) std::int32_t b[8];
      if (__builtin_popcount(unsigned(im)) >= 3) {
        // The other lanes take the first interior lane's cell.
        const __m256i first =
            _mm256_permutevar8x32_epi32(base, _mm256_set1_epi32(__builtin_ctz(unsigned(im))));
        simd_sti(b, _mm256_blendv_epi8(first, base, inside));
        __m256 vx, vy, vz;
        simd_value_node_gradient_lanes(g.values, g.oy, g.oz, b, fx, fy, fz, vx, vy, vz);
        _mm256_store_ps(gx, vx), _mm256_store_ps(gy, vy), _mm256_store_ps(gz, vz);
      } else if (im) {
        simd_sti(b, base);
        alignas(32) float f[3][8];
        _mm256_store_ps(f[0], fx), _mm256_store_ps(f[1], fy), _mm256_store_ps(f[2], fz);
        simd_value_node_gradient(g.values, g.oy, g.oz, im, b, f[0], f[1], f[2], gx, gy, gz);
      }
      rest &= ~im;
    }
  }
  if (rest) {
    alignas(32) std::int32_t i[3][8];
    alignas(32) float f[3][8];
    simd_sti(i[0], ix), simd_sti(i[1], iy), simd_sti(i[2], iz);
    _mm256_store_ps(f[0], fx), _mm256_store_ps(f[1], fy), _mm256_store_ps(f[2], fz);
    simd_node_gradient(*vol.node_gradients, rest, i[0], i[1], i[2], f[0], f[1], f[2], gx, gy, gz);
  }
  // The rays' view directions (and for a point light their object-space
  // rays) from their lanes.
  const __m256i lane = simd_ldi(q.lane);
  const SimdVec3 vd = simd_from_lanes(L.vdx, L.vdy, L.vdz, lane);
  SimdVec3 ro{}, rd{};
  if (q.setup.point) {
    ro = simd_from_lanes(L.rox, L.roy, L.roz, lane);
    rd = simd_from_lanes(L.rdx, L.rdy, L.rdz, lane);
  }
  __m256 cr = simd_ldf(q.cr), cg = simd_ldf(q.cg), cb = simd_ldf(q.cb);
  simd_shade_gradient(vol, q.setup, _mm256_castsi256_ps(hit), simd_ldf(gx), simd_ldf(gy),
                      simd_ldf(gz), simd_ldf(q.s), ro, rd, vd, cr, cg, cb);
  // integrate_exact's C += w c, per ray in sample order (the products w c in
  // lanes: the same float products).
  const __m256 w = simd_ldf(q.w);
  alignas(32) float wc[3][8];
  _mm256_store_ps(wc[0], _mm256_mul_ps(w, cr));
  _mm256_store_ps(wc[1], _mm256_mul_ps(w, cg));
  _mm256_store_ps(wc[2], _mm256_mul_ps(w, cb));
  for (int j = 0; j < nq; ++j) {
    const int l = q.lane[j];
    L.r[l] = L.r[l] + wc[0][j];
    L.g[l] = L.g[l] + wc[1][j];
    L.b[l] = L.b[l] + wc[2][j];
  }
  const int left = q.count - nq;
  if (left > 0) {
    // nq is 8 here: the entries 8 ... count - 1 move down.
    float* f[] = {q.px, q.py, q.pz, q.s, q.cr, q.cg, q.cb, q.w};
    for (float* a : f) _mm256_store_ps(a, _mm256_load_ps(a + 8));
    _mm256_store_si256(reinterpret_cast<__m256i*>(q.lane),
                       _mm256_load_si256(reinterpret_cast<const __m256i*>(q.lane + 8)));
  }
  q.count = left;
}

}  // namespace tsubu::detail
