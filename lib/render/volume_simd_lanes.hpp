// The lanes of the SIMD volume march (volume_simd_march.hpp), 8 rays in the
// lanes of AVX2 registers (internal): their state (SimdLanes), the set-up of
// 8 rays at once (simd_start_rays, simd_lane_counts, simd_fill_lane), and the
// hand-overs (simd_load_lane, simd_finish_lanes) that keep the lanes full
// while rays end at different depths. Each lane runs the scalar code's float
// operations in its order (same bytes). The pieces of a round are in
// volume_simd_round.hpp.
#pragma once

#include <immintrin.h>

#include <cstdint>
#include <limits>

#include "render/volume_ray_integrator.hpp"
#include "render/volume_simd_ops.hpp"

namespace tsubu::detail {

// Per-lane state of the 8 rays in flight.
struct alignas(32) SimdLanes {
  float ox[8], oy[8], oz[8], dx[8], dy[8], dz[8];  // index-space ray
  float ivx[8], ivy[8], ivz[8];                    // 1 / d per axis
  float s0[8], rem[8], kf_tail[8];
  std::int32_t k[8], n[8], nf[8];  // sample, samples, full steps
  float r[8], g[8], b[8], a[8], first[8];
  // Scratch for the lanes that go back to scalar code.
  float s[8], px[8], py[8], pz[8], fx[8], fy[8], fz[8], t[8], alpha[8];
  std::int32_t ix[8], iy[8], iz[8], ti[8], pf[8];
  std::int32_t pf_step[8];  // node offset of the cell `ahead` steps on
  float cr[8], cg[8], cb[8], gx[8], gy[8], gz[8];
  // Shading: the object-space ray and the world view direction.
  float rox[8], roy[8], roz[8], rdx[8], rdy[8], rdz[8], vdx[8], vdy[8], vdz[8];
};

// The set-up of 8 rays in lanes: start_volume_ray (CameraFrame::ray, the
// inverse model's affine product, the length, the division, clip_ray_to_box)
// and RayMarch::begin with UniformMap::start, each lane running the scalar
// code's float operations in its order: glm sums a + b + c as (a + b) + c, a
// 3 x 3 product as (m0 x + m1 y) + m2 z and a 4 x 4 one as
// (m0 x + m1 y) + (m2 z + m3 w); the step count's division in double.
struct alignas(32) SimdRayStarts {
  float wox[8], woy[8], woz[8], wdx[8], wdy[8], wdz[8];  // the camera's ray
  float ox[8], oy[8], oz[8], dx[8], dy[8], dz[8];        // object space, d unit length
  float scale[8], s0[8], s1[8], rem[8];
  std::int32_t n_full[8];
  float mox[8], moy[8], moz[8], mdx[8], mdy[8], mdz[8], mix[8], miy[8], miz[8];  // index space
  // simd_lane_counts: RayMarch::begin_with's sample count, RayMarch::step's
  // tail sample and simd_load_lane's prefetch offset, for simd_fill_lane.
  std::int32_t n[8], pf_step[8];
  float kf_tail[8];
};

// CameraFrame::ray's (base + sx right) + sy up along one axis.
TSUBU_AVX2_INLINE __m256 simd_camera_plane(float base, __m256 sx, float right, __m256 sy,
                                           float up) {
  return _mm256_add_ps(
      _mm256_add_ps(_mm256_set1_ps(base), _mm256_mul_ps(sx, _mm256_set1_ps(right))),
      _mm256_mul_ps(sy, _mm256_set1_ps(up)));
}

// Sets up the rays through the centres of pixels (px[l], py[l]) for the
// lanes in `want` (a bit per lane). `lanes` gets those whose interval has
// fewer than 2^30 samples, at least one (out holds their values), `scalar`
// those with more (the scalar start_volume_ray and begin take them); the
// others miss the box or have no samples.
TSUBU_AVX2 inline void simd_start_rays(const CameraFrame& cam, const glm::mat4& inv_model,
                                       const Bounds& box, const UniformMap& map, float ds,
                                       const std::int32_t* px, const std::int32_t* py, int want,
                                       SimdRayStarts& out, int& lanes, int& scalar) {
  const __m256 one = _mm256_set1_ps(1.0f), two = _mm256_set1_ps(2.0f), half = _mm256_set1_ps(0.5f);
  const __m256 x = _mm256_add_ps(_mm256_cvtepi32_ps(simd_ldi(px)), half);
  const __m256 y = _mm256_add_ps(_mm256_cvtepi32_ps(simd_ldi(py)), half);
  // CameraFrame::ray.
  const __m256 sx = _mm256_mul_ps(
      _mm256_sub_ps(_mm256_div_ps(_mm256_mul_ps(two, x), _mm256_set1_ps(float(cam.width))), one),
      _mm256_set1_ps(cam.half_w));
  const __m256 sy = _mm256_mul_ps(
      _mm256_sub_ps(one, _mm256_div_ps(_mm256_mul_ps(two, y), _mm256_set1_ps(float(cam.height)))),
      _mm256_set1_ps(cam.half_h));
  __m256 wo[3], wd[3];
  if (cam.projection == Projection::Perspective) {
    for (int a = 0; a < 3; ++a)
      wd[a] = simd_camera_plane(cam.forward[a], sx, cam.right[a], sy, cam.up[a]);
    const __m256 dd =
        _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(wd[0], wd[0]), _mm256_mul_ps(wd[1], wd[1])),
                      _mm256_mul_ps(wd[2], wd[2]));
    const __m256 inv = _mm256_div_ps(one, _mm256_sqrt_ps(dd));
    for (int a = 0; a < 3; ++a) {
      wo[a] = _mm256_set1_ps(cam.eye[a]);
      wd[a] = _mm256_mul_ps(wd[a], inv);
    }
  } else {
    for (int a = 0; a < 3; ++a) {
      wo[a] = simd_camera_plane(cam.eye[a], sx, cam.right[a], sy, cam.up[a]);
      wd[a] = _mm256_set1_ps(cam.forward[a]);
    }
  }
  // The object-space ray.
  __m256 o[3], d[3];
  for (int a = 0; a < 3; ++a) {
    const __m256 m0 = _mm256_set1_ps(inv_model[0][a]), m1 = _mm256_set1_ps(inv_model[1][a]),
                 m2 = _mm256_set1_ps(inv_model[2][a]);
    o[a] = _mm256_add_ps(
        _mm256_add_ps(_mm256_mul_ps(m0, wo[0]), _mm256_mul_ps(m1, wo[1])),
        _mm256_add_ps(_mm256_mul_ps(m2, wo[2]), _mm256_set1_ps(inv_model[3][a] * 1.0f)));
    d[a] = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(m0, wd[0]), _mm256_mul_ps(m1, wd[1])),
                         _mm256_mul_ps(m2, wd[2]));
  }
  const __m256 scale = _mm256_sqrt_ps(
      _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(d[0], d[0]), _mm256_mul_ps(d[1], d[1])),
                    _mm256_mul_ps(d[2], d[2])));
  const __m256 finite = _mm256_and_ps(
      _mm256_cmp_ps(scale, _mm256_setzero_ps(), _CMP_GT_OQ),
      _mm256_cmp_ps(scale, _mm256_set1_ps(std::numeric_limits<float>::infinity()), _CMP_LT_OQ));
  // clip_ray_to_box from t in [0, inf).
  __m256 t0 = _mm256_setzero_ps(), t1 = _mm256_set1_ps(std::numeric_limits<float>::infinity());
  for (int a = 0; a < 3; ++a) {
    d[a] = _mm256_div_ps(d[a], scale);
    const __m256 inv = _mm256_div_ps(one, d[a]);
    const __m256 n = _mm256_mul_ps(_mm256_sub_ps(_mm256_set1_ps(box.min[a]), o[a]), inv);
    const __m256 f = _mm256_mul_ps(_mm256_sub_ps(_mm256_set1_ps(box.max[a]), o[a]), inv);
    const __m256 swap = _mm256_cmp_ps(n, f, _CMP_GT_OQ);
    const __m256 tn = _mm256_blendv_ps(n, f, swap), tf = _mm256_blendv_ps(f, n, swap);
    t0 = _mm256_blendv_ps(t0, tn, _mm256_cmp_ps(tn, t0, _CMP_GT_OQ));
    t1 = _mm256_blendv_ps(t1, tf, _mm256_cmp_ps(tf, t1, _CMP_LT_OQ));
  }
  // RayMarch::begin: steps = len / ds in double, truncated.
  const __m256 len = _mm256_sub_ps(t1, t0);
  const __m256 meets =
      _mm256_and_ps(finite, _mm256_and_ps(_mm256_cmp_ps(t0, t1, _CMP_LE_OQ),
                                          _mm256_cmp_ps(len, _mm256_setzero_ps(), _CMP_GT_OQ)));
  const __m256d dds = _mm256_set1_pd(double(ds)), big = _mm256_set1_pd(double(1 << 30));
  const __m256d st_lo = _mm256_div_pd(_mm256_cvtps_pd(_mm256_castps256_ps128(len)), dds);
  const __m256d st_hi = _mm256_div_pd(_mm256_cvtps_pd(_mm256_extractf128_ps(len, 1)), dds);
  const __m128i nf_lo = _mm256_cvttpd_epi32(st_lo), nf_hi = _mm256_cvttpd_epi32(st_hi);
  const __m128 rem_lo = _mm256_cvtpd_ps(_mm256_sub_pd(st_lo, _mm256_cvtepi32_pd(nf_lo)));
  const __m128 rem_hi = _mm256_cvtpd_ps(_mm256_sub_pd(st_hi, _mm256_cvtepi32_pd(nf_hi)));
  const int small = _mm256_movemask_pd(_mm256_cmp_pd(st_lo, big, _CMP_LT_OQ)) |
                    (_mm256_movemask_pd(_mm256_cmp_pd(st_hi, big, _CMP_LT_OQ)) << 4);
  const int met = _mm256_movemask_ps(meets) & want;
  lanes = met & small;
  scalar = met & ~small;
  _mm256_store_ps(out.wox, wo[0]), _mm256_store_ps(out.woy, wo[1]), _mm256_store_ps(out.woz, wo[2]);
  _mm256_store_ps(out.wdx, wd[0]), _mm256_store_ps(out.wdy, wd[1]), _mm256_store_ps(out.wdz, wd[2]);
  _mm256_store_ps(out.ox, o[0]), _mm256_store_ps(out.oy, o[1]), _mm256_store_ps(out.oz, o[2]);
  _mm256_store_ps(out.dx, d[0]), _mm256_store_ps(out.dy, d[1]), _mm256_store_ps(out.dz, d[2]);
  _mm256_store_ps(out.scale, scale);
  _mm256_store_ps(out.s0, t0);
  _mm256_store_ps(out.s1, t1);
  _mm256_store_ps(out.rem, _mm256_set_m128(rem_hi, rem_lo));
  simd_sti(out.n_full, _mm256_set_m128i(nf_hi, nf_lo));
  // UniformMap::start.
  float* const mo[3] = {out.mox, out.moy, out.moz};
  float* const md[3] = {out.mdx, out.mdy, out.mdz};
  float* const mi[3] = {out.mix, out.miy, out.miz};
  for (int a = 0; a < 3; ++a) {
    const __m256 is = _mm256_set1_ps(map.inv_spacing[a]);
    const __m256 m = _mm256_mul_ps(d[a], is);
    _mm256_store_ps(mo[a], _mm256_mul_ps(_mm256_sub_ps(o[a], _mm256_set1_ps(map.origin[a])), is));
    _mm256_store_ps(md[a], m);
    _mm256_store_ps(mi[a], _mm256_div_ps(one, m));
  }
}

// For the lanes of simd_start_rays (`lanes`, updated): the sample count
// n_full + (rem > 1e-6) of RayMarch::begin_with, the tail sample's
// float(n_full) + 0.5 rem and the prefetch offset of simd_load_lane (its
// cvtss2si, here cvtps2dq: both round to nearest). Lanes with no sample
// leave `lanes` (their composite is empty: nothing to hand over), lanes with
// 2^30 samples go to `scalar` (simd_load_lane gives them to the scalar
// march, as before).
TSUBU_AVX2 inline void simd_lane_counts(SimdRayStarts& s, float pf_ahead, std::ptrdiff_t ox,
                                        std::ptrdiff_t oy, std::ptrdiff_t oz, int& lanes,
                                        int& scalar) {
  const __m256 rem = simd_ldf(s.rem);
  const __m256i nf = simd_ldi(s.n_full);
  const __m256i n = _mm256_sub_epi32(
      nf, _mm256_castps_si256(_mm256_cmp_ps(rem, _mm256_set1_ps(1e-6f), _CMP_GT_OQ)));
  simd_sti(s.n, n);
  _mm256_store_ps(s.kf_tail,
                  _mm256_add_ps(_mm256_cvtepi32_ps(nf), _mm256_mul_ps(_mm256_set1_ps(0.5f), rem)));
  const __m256 pa = _mm256_set1_ps(pf_ahead);
  const float* const d[3] = {s.mdx, s.mdy, s.mdz};
  const std::ptrdiff_t o[3] = {ox, oy, oz};
  __m256i step[3];
  for (int a = 0; a < 3; ++a)
    step[a] = _mm256_mullo_epi32(_mm256_cvtps_epi32(_mm256_mul_ps(pa, simd_ldf(d[a]))),
                                 _mm256_set1_epi32(std::int32_t(o[a])));
  simd_sti(s.pf_step, _mm256_add_epi32(_mm256_add_epi32(step[0], step[1]), step[2]));
  const int none = simd_bits(_mm256_cmpeq_epi32(n, _mm256_setzero_si256()));
  const int many = simd_bits(_mm256_cmpgt_epi32(n, _mm256_set1_epi32((1 << 30) - 1)));
  scalar |= lanes & many;
  lanes &= ~(none | many);
}

// Lane l of L from lane j of s (a ray of `lanes` after simd_lane_counts):
// the values simd_load_lane copies from the RayMarch and VolumeRay that
// begin_with and start_volume_ray would hold, at sample 0.
template <bool Shaded>
[[gnu::always_inline]] inline void simd_fill_lane(SimdLanes& L, int l, const SimdRayStarts& s,
                                                  int j) {
  L.ox[l] = s.mox[j], L.oy[l] = s.moy[j], L.oz[l] = s.moz[j];
  L.dx[l] = s.mdx[j], L.dy[l] = s.mdy[j], L.dz[l] = s.mdz[j];
  L.ivx[l] = s.mix[j], L.ivy[l] = s.miy[j], L.ivz[l] = s.miz[j];
  if constexpr (Shaded) {
    L.rox[l] = s.ox[j], L.roy[l] = s.oy[j], L.roz[l] = s.oz[j];
    L.rdx[l] = s.dx[j], L.rdy[l] = s.dy[j], L.rdz[l] = s.dz[j];
    L.vdx[l] = s.wdx[j], L.vdy[l] = s.wdy[j], L.vdz[l] = s.wdz[j];
  }
  L.s0[l] = s.s0[j];
  L.rem[l] = s.rem[j];
  L.k[l] = 0;
  L.n[l] = s.n[j];
  L.nf[l] = s.n_full[j];
  L.kf_tail[l] = s.kf_tail[j];
  L.pf_step[l] = s.pf_step[j];
}

// Fills lane l of L with the next ray that has samples (rays too long for an
// int32 sample count run the scalar march here); a lane left without a ray
// has k = n = 0. next(State&, SimdLanes&, l) returns kNoRay, kLaneFilled
// (it filled lane l itself, simd_fill_lane, and the state holds only what
// finish needs) or kStateStarted (the state's march and ray are begun: the
// scalar start).
enum SimdNext : int { kNoRay = 0, kLaneFilled = 1, kStateStarted = 2 };

// simd_load_lane's scalar start (rare, out of line): lane l of L from the
// state's begun march, true; or the ray finished here (no sample, or too
// many for int32 counts: the scalar march), false.
template <bool Shaded, class T, class State, class Finish>
[[gnu::noinline]] bool simd_load_started(const VolumeView<T, UniformMap>& vol, float termination,
                                         float pf_ahead, SimdLanes& L, State& st, int l,
                                         Finish& finish) {
  const auto& m = st.march;
  if (m.count() == 0) {
    finish(st, Composite{});
    return false;
  }
  if (m.count() >= (std::int64_t(1) << 30)) {
    finish(st, integrate_exact<Shaded>(vol, st.ray, termination));
    return false;
  }
  const auto& r = m.map_ray();
  L.ox[l] = r.o.x, L.oy[l] = r.o.y, L.oz[l] = r.o.z;
  L.dx[l] = r.d.x, L.dy[l] = r.d.y, L.dz[l] = r.d.z;
  L.ivx[l] = r.inv_d.x, L.ivy[l] = r.inv_d.y, L.ivz[l] = r.inv_d.z;
  if constexpr (Shaded) {
    const VolumeRay& vr = st.ray;
    L.rox[l] = vr.origin.x, L.roy[l] = vr.origin.y, L.roz[l] = vr.origin.z;
    L.rdx[l] = vr.direction.x, L.rdy[l] = vr.direction.y, L.rdz[l] = vr.direction.z;
    L.vdx[l] = vr.view_dir.x, L.vdy[l] = vr.view_dir.y, L.vdz[l] = vr.view_dir.z;
  }
  L.s0[l] = m.s0();
  L.rem[l] = m.remainder();
  L.k[l] = std::int32_t(m.k());
  L.n[l] = std::int32_t(m.count());
  L.nf[l] = std::int32_t(m.full_steps());
  // RayMarch::step's tail sample: float(n_full) + 0.5 rem.
  L.kf_tail[l] = float(L.nf[l]) + 0.5f * L.rem[l];
  // Rounded to nearest by cvtss2si (ties to even), not std::lround's call
  // (three calls a ray were 1.7% of the frame): the offset only aims the
  // prefetch, no value depends on it.
  const auto node_step = [&](float d, std::ptrdiff_t o) {
    return std::int32_t(_mm_cvtss_si32(_mm_set_ss(pf_ahead * d))) * std::int32_t(o);
  };
  const auto& gr = vol.grid;
  L.pf_step[l] = node_step(r.d.x, gr.ox) + node_step(r.d.y, gr.oy) + node_step(r.d.z, gr.oz);
  return true;
}

// Out of line: inlined, it costs the march's round more spills than the
// call saves.
template <bool Shaded, class T, class State, class Next, class Finish>
[[gnu::noinline]] void simd_load_lane(const VolumeView<T, UniformMap>& vol, float termination,
                                      float pf_ahead, SimdLanes& L, State* st, int l, Next& next,
                                      Finish& finish) {
  L.k[l] = L.n[l] = L.nf[l] = 0;
  L.r[l] = L.g[l] = L.b[l] = L.a[l] = 0.0f;
  L.first[l] = -1.0f;
  for (;;) {
    const int got = next(st[l], L, l);
    if (got != kStateStarted ||
        simd_load_started<Shaded>(vol, termination, pf_ahead, L, st[l], l, finish))
      return;
  }
}

// Fills every lane of the march's groups (8 lanes each, group grp's states
// at st_all + 8 grp) with its first ray.
template <bool Shaded, int Groups, class T, class State, class Next, class Finish>
inline void simd_load_groups(const VolumeView<T, UniformMap>& vol, float termination,
                             float pf_ahead, SimdLanes (&lanes)[Groups], State* st_all, Next& next,
                             Finish& finish) {
  for (int grp = 0; grp < Groups; ++grp)
    for (int l = 0; l < 8; ++l)
      simd_load_lane<Shaded>(vol, termination, pf_ahead, lanes[grp], st_all + 8 * grp, l, next,
                             finish);
}

// Hands the composites of the lanes in dm (a bit per lane) to finish and
// fills those lanes with the next rays.
template <bool Shaded, class T, class State, class Next, class Finish>
inline void simd_finish_lanes(const VolumeView<T, UniformMap>& vol, float termination,
                              float pf_ahead, SimdLanes& L, State* st, int dm, Next& next,
                              Finish& finish) {
  for (int m = dm; m != 0; m &= m - 1) {
    const int l = __builtin_ctz(unsigned(m));
    Composite c;
    c.rgba = glm::vec4(L.r[l], L.g[l], L.b[l], L.a[l]);
    c.first_s = L.first[l];
    finish(st[l], c);
    simd_load_lane<Shaded>(vol, termination, pf_ahead, L, st, l, next, finish);
  }
}

}  // namespace tsubu::detail
