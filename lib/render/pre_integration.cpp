#include "render/pre_integration.hpp"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstdint>

#include "render/lane_mask8.hpp"

namespace tsubu::detail {

#if defined(__x86_64__)
namespace {
std::atomic<bool> g_fma_exp_off{false};
}  // namespace

namespace {
// FmaExp against this process's std::exp on 4,000-odd arguments spread over
// [-88, -0] (bit patterns 272,183 apart, then -88 itself): a C library whose
// expf is not glibc's FMA form (another version, another library) fails here
// and the callers keep std::exp, so the bytes never depend on which one runs.
// About 40 microseconds, once per process.
__attribute__((target("avx2,fma"))) bool fma_exp_matches_library() {
  const std::uint32_t first = std::bit_cast<std::uint32_t>(-0.0f),
                      last = std::bit_cast<std::uint32_t>(-88.0f);
  for (std::uint32_t b = first;; b += 272183u) {
    const float x = std::bit_cast<float>(std::min(b, last));
    if (std::bit_cast<std::uint32_t>(FmaExp{}(x)) != std::bit_cast<std::uint32_t>(std::exp(x)))
      return false;
    if (b >= last) return true;
  }
}
}  // namespace

bool fma_exp() {
  static const bool usable =
      __builtin_cpu_supports("fma") && __builtin_cpu_supports("avx2") && fma_exp_matches_library();
  return usable && !g_fma_exp_off.load(std::memory_order_relaxed);
}

void set_fma_exp(bool on) {
  g_fma_exp_off.store(!on, std::memory_order_relaxed);
}
#endif

#if defined(__x86_64__)
namespace {
// Eight floats as two halves of four doubles, and back (float(double) each).
struct Doubles8 {
  __m256d lo, hi;
};
__attribute__((target("avx2"))) inline Doubles8 widen(__m256 x) {
  return {_mm256_cvtps_pd(_mm256_castps256_ps128(x)), _mm256_cvtps_pd(_mm256_extractf128_ps(x, 1))};
}
__attribute__((target("avx2"))) inline __m256 narrow(__m256d lo, __m256d hi) {
  return _mm256_set_m128(_mm256_cvtpd_ps(hi), _mm256_cvtpd_ps(lo));
}
// Two halves' 64-bit masks as eight 32-bit ones: the shuffle puts lanes
// 0 1 4 5 | 2 3 6 7 in order of 64-bit pairs, the permute swaps the middle.
__attribute__((target("avx2"))) inline __m256 narrow_mask(__m256d lo, __m256d hi) {
  const __m256 s =
      _mm256_shuffle_ps(_mm256_castpd_ps(lo), _mm256_castpd_ps(hi), _MM_SHUFFLE(2, 0, 2, 0));
  return _mm256_castpd_ps(_mm256_permute4x64_pd(_mm256_castps_pd(s), _MM_SHUFFLE(3, 1, 2, 0)));
}
// segments8's lambdas: GCC compiles a lambda for the default target, not
// for its enclosing function's.
#define TSUBU_LANES __attribute__((target("avx2,fma"), always_inline))
}  // namespace

__attribute__((target("avx2,fma"))) int PreIntegration::SweepLanes::segments8(
    int lanes, const float* t0, const float* t1, const float* v0, const float* v1, glm::vec4* c) {
  const PreIntegration& t = *t_;
  Loads8& L = loads_;
  const __m256 zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1.0f);
  const __m256 inf = _mm256_set1_ps(INFINITY),
               abs_mask = _mm256_castsi256_ps(_mm256_set1_epi32(0x7fffffff));
  const __m256 last_node = _mm256_set1_ps(t.last_node_);
  const __m256i last_interval = _mm256_set1_epi32(t.last_interval_), izero = _mm256_setzero_si256();
  // normalize(), then set_end's fields of both ends.
  const __m256 vv0 = _mm256_loadu_ps(v0), vv1 = _mm256_loadu_ps(v1);
  const __m256 offset = _mm256_set1_ps(offset_), scale = _mm256_set1_ps(scale_);
  const __m256 u0 = _mm256_mul_ps(_mm256_sub_ps(vv0, offset), scale),
               u1 = _mm256_mul_ps(_mm256_sub_ps(vv1, offset), scale);
  struct Ends {
    __m256 f, finite, inside;
    __m256i i;
  };
  const auto ends = [&](__m256 u) TSUBU_LANES {
    Ends e;
    e.finite = _mm256_cmp_ps(_mm256_and_ps(u, abs_mask), inf, _CMP_LT_OQ);
    e.f = _mm256_mul_ps(_mm256_min_ps(one, _mm256_max_ps(zero, u)), last_node);  // clamp01's order
    // int(f) of a NaN is 0x80000000: 0 instead (a valid index, never used).
    e.i = _mm256_and_si256(_mm256_min_epi32(_mm256_cvttps_epi32(e.f), last_interval),
                           _mm256_castps_si256(e.finite));
    e.inside = _mm256_and_ps(_mm256_cmp_ps(u, zero, _CMP_GE_OQ), _mm256_cmp_ps(u, one, _CMP_LE_OQ));
    return e;
  };
  const Ends e0 = ends(u0), e1 = ends(u1);
  // Simpson's midpoint, and C's intervals in double: min(int(f), n - 2),
  // kept in [0, n - 2] for the loads (unchanged for u in [0, 1)).
  const __m256 mid = _mm256_mul_ps(_mm256_set1_ps(0.5f), _mm256_add_ps(u0, u1));
  const __m256i im = _mm256_max_epi32(
      _mm256_min_epi32(_mm256_cvttps_epi32(_mm256_mul_ps(mid, last_node)), last_interval), izero);
  const Doubles8 w0 = widen(u0), w1 = widen(u1);
  const __m256d last_node_d = _mm256_set1_pd(t.last_node_d_);
  const __m128i last_interval4 = _mm_set1_epi32(t.last_interval_);
  const auto c_interval = [&](__m256d u, __m256d& f) TSUBU_LANES {
    f = _mm256_mul_pd(u, last_node_d);
    return _mm_max_epi32(_mm_min_epi32(_mm256_cvttpd_epi32(f), last_interval4),
                         _mm_setzero_si128());
  };
  __m256d f0lo, f0hi, f1lo, f1hi;
  const __m128i d0lo = c_interval(w0.lo, f0lo), d0hi = c_interval(w0.hi, f0hi),
                d1lo = c_interval(w1.lo, f1lo), d1hi = c_interval(w1.hi, f1hi);
  _mm256_store_si256(reinterpret_cast<__m256i*>(L.lo), _mm256_min_epi32(e0.i, e1.i));
  _mm256_store_si256(reinterpret_cast<__m256i*>(L.hi1),
                     _mm256_add_epi32(_mm256_max_epi32(e0.i, e1.i), _mm256_set1_epi32(1)));
  _mm256_store_si256(reinterpret_cast<__m256i*>(L.i0), e0.i);
  _mm256_store_si256(reinterpret_cast<__m256i*>(L.i1), e1.i);
  _mm256_store_si256(reinterpret_cast<__m256i*>(L.im), im);
  _mm_store_si128(reinterpret_cast<__m128i*>(L.d0), d0lo);
  _mm_store_si128(reinterpret_cast<__m128i*>(L.d0 + 4), d0hi);
  _mm_store_si128(reinterpret_cast<__m128i*>(L.d1), d1lo);
  _mm_store_si128(reinterpret_cast<__m128i*>(L.d1 + 4), d1hi);
  // The table values at those, lane by lane for the lanes asked.
  const float* tau = t.tau_.data();
  const double* cum = t.cum_.data();
  const std::uint32_t* nz = t.nonzero_before_.data();
  for (int b = lanes; b != 0; b &= b - 1) {
    const int l = std::countr_zero(unsigned(b));
    L.nz_lo[l] = nz[L.lo[l]], L.nz_hi1[l] = nz[L.hi1[l]];
    L.a0[l] = tau[L.i0[l]], L.b0[l] = tau[L.i0[l] + 1];
    L.a1[l] = tau[L.i1[l]], L.b1[l] = tau[L.i1[l] + 1];
    L.am[l] = tau[L.im[l]], L.bm[l] = tau[L.im[l] + 1];
    L.cum0[l] = cum[L.d0[l]], L.ca0[l] = tau[L.d0[l]], L.cb0[l] = tau[L.d0[l] + 1];
    L.cum1[l] = cum[L.d1[l]], L.ca1[l] = tau[L.d1[l]], L.cb1[l] = tau[L.d1[l] + 1];
    L.run_lo[l] = run_lo_[L.i1[l]], L.run_hi[l] = run_hi_[L.i1[l]];
  }
  const auto load = [&](const float* p) TSUBU_LANES { return _mm256_load_ps(p); };
  // mean_extinction(e0, e1), its cases from the last to the first.
  // (5) (C(u1) - C(u0)) / du in double, max with 0.
  const __m256d h = _mm256_set1_pd(t.h_), one_d = _mm256_set1_pd(1.0), zero_d = _mm256_setzero_pd();
  const __m256d tau_front = _mm256_set1_pd(double(t.tau_.front())),
                tau_back = _mm256_set1_pd(double(t.tau_.back())),
                cum_back = _mm256_set1_pd(t.cum_.back()), half_d = _mm256_set1_pd(0.5);
  const auto cumulative = [&](__m256d u, __m256d f, __m128i i, const double* cum_at,
                              const float* ta, const float* tb) TSUBU_LANES {
    const __m256d x = _mm256_sub_pd(f, _mm256_cvtepi32_pd(i));
    const __m256d a = _mm256_cvtps_pd(_mm_load_ps(ta)), b = _mm256_cvtps_pd(_mm_load_ps(tb));
    const __m256d in = _mm256_add_pd(
        _mm256_load_pd(cum_at),
        _mm256_mul_pd(_mm256_mul_pd(h, x), _mm256_add_pd(a, _mm256_mul_pd(_mm256_mul_pd(half_d, x),
                                                                          _mm256_sub_pd(b, a)))));
    const __m256d above = _mm256_add_pd(cum_back, _mm256_mul_pd(_mm256_sub_pd(u, one_d), tau_back));
    const __m256d below = _mm256_mul_pd(u, tau_front);
    const __m256d r = _mm256_blendv_pd(in, above, _mm256_cmp_pd(u, one_d, _CMP_GE_OQ));
    return _mm256_blendv_pd(r, below, _mm256_cmp_pd(u, zero_d, _CMP_NGT_UQ));
  };
  const __m256d sign_d = _mm256_set1_pd(-0.0);
  __m256d small_lo, small_hi;
  const auto mean_c = [&](int k, __m256d u0d, __m256d u1d, __m256d f0, __m256d f1, __m128i i0,
                          __m128i i1, __m256d& small) TSUBU_LANES {
    const __m256d du = _mm256_sub_pd(u1d, u0d);
    small = _mm256_cmp_pd(_mm256_andnot_pd(sign_d, du), h, _CMP_LT_OQ);
    const __m256d c0 = cumulative(u0d, f0, i0, L.cum0 + k, L.ca0 + k, L.cb0 + k),
                  c1 = cumulative(u1d, f1, i1, L.cum1 + k, L.ca1 + k, L.cb1 + k);
    // Where Simpson's rule applies du may be 0: divide by 1 there (unused).
    const __m256d q = _mm256_div_pd(_mm256_sub_pd(c1, c0), _mm256_blendv_pd(du, one_d, small));
    return _mm256_max_pd(zero_d, q);  // std::max(q, 0.0): q < 0 ? 0 : q
  };
  const __m256d clo = mean_c(0, w0.lo, w1.lo, f0lo, f1lo, d0lo, d1lo, small_lo);
  const __m256d chi = mean_c(4, w0.hi, w1.hi, f0hi, f1hi, d0hi, d1hi, small_hi);
  __m256 mean = narrow(clo, chi);
  // (4) below one table step, Simpson's rule of extinction().
  const __m256 tau_front_f = _mm256_set1_ps(t.tau_.front()),
               tau_back_f = _mm256_set1_ps(t.tau_.back());
  const auto extinction = [&](__m256 u, __m256 f, __m256i i, const float* ta,
                              const float* tb) TSUBU_LANES {
    const __m256 x = _mm256_sub_ps(f, _mm256_cvtepi32_ps(i));
    const __m256 a = load(ta);
    const __m256 e = _mm256_add_ps(a, _mm256_mul_ps(x, _mm256_sub_ps(load(tb), a)));
    const __m256 r = _mm256_blendv_ps(e, tau_back_f, _mm256_cmp_ps(u, one, _CMP_GE_OQ));
    return _mm256_blendv_ps(r, tau_front_f, _mm256_cmp_ps(u, zero, _CMP_NGT_UQ));
  };
  // For u in (0, 1) extinction's f = u (n - 1) and interval are the End's.
  const __m256 simpson = _mm256_mul_ps(
      _mm256_add_ps(_mm256_add_ps(extinction(u0, e0.f, e0.i, L.a0, L.b0),
                                  _mm256_mul_ps(_mm256_set1_ps(4.0f),
                                                extinction(mid, _mm256_mul_ps(mid, last_node), im,
                                                           L.am, L.bm))),
                    extinction(u1, e1.f, e1.i, L.a1, L.b1)),
      _mm256_set1_ps(1.0f / 6.0f));
  mean = _mm256_blendv_ps(mean, simpson, narrow_mask(small_lo, small_hi));
  // (3) both ends inside one table interval.
  const __m256 x = _mm256_sub_ps(_mm256_mul_ps(_mm256_set1_ps(0.5f), _mm256_add_ps(e0.f, e1.f)),
                                 _mm256_cvtepi32_ps(e0.i));
  const __m256 same =
      _mm256_add_ps(load(L.a0), _mm256_mul_ps(x, _mm256_sub_ps(load(L.b0), load(L.a0))));
  const __m256 is_same = _mm256_and_ps(_mm256_castsi256_ps(_mm256_cmpeq_epi32(e0.i, e1.i)),
                                       _mm256_and_ps(e0.inside, e1.inside));
  mean = _mm256_blendv_ps(mean, same, is_same);
  // (2) no extinction on the intervals spanned, (1) an end not finite: 0.
  const __m256 empty = _mm256_castsi256_ps(
      _mm256_cmpeq_epi32(_mm256_load_si256(reinterpret_cast<const __m256i*>(L.nz_hi1)),
                         _mm256_load_si256(reinterpret_cast<const __m256i*>(L.nz_lo))));
  const __m256 finite = _mm256_and_ps(e0.finite, e1.finite);
  mean = _mm256_and_ps(_mm256_andnot_ps(empty, finite), mean);

  // The state segment() leaves: the last end is v1 (its End to be set when
  // needed), its zero run that of v1's interval.
  const __m256 asked = _mm256_castsi256_ps(lane_mask8(lanes));
  _mm256_store_ps(last_, _mm256_blendv_ps(_mm256_load_ps(last_), vv1, asked));
  float* const stale = reinterpret_cast<float*>(stale_);
  _mm256_store_ps(stale, _mm256_or_ps(_mm256_load_ps(stale), asked));
  const __m256 run_lo = _mm256_blendv_ps(inf, load(L.run_lo), e1.finite),
               run_hi = _mm256_blendv_ps(_mm256_set1_ps(-INFINITY), load(L.run_hi), e1.finite);
  _mm256_store_ps(lo_, _mm256_blendv_ps(_mm256_load_ps(lo_), run_lo, asked));
  _mm256_store_ps(hi_, _mm256_blendv_ps(_mm256_load_ps(hi_), run_hi, asked));

  // segment_of: the opacity 1 - exp(-tau L) (opacity_of_depth with FmaExp).
  const __m256 length = _mm256_sub_ps(_mm256_loadu_ps(t1), _mm256_loadu_ps(t0));
  const __m256 depth = _mm256_mul_ps(mean, length);
  const auto k = [&](float v) TSUBU_LANES { return _mm256_set1_ps(v); };
  const __m256 series = _mm256_mul_ps(
      depth,
      _mm256_sub_ps(
          one, _mm256_mul_ps(
                   depth,
                   _mm256_sub_ps(
                       k(0.5f),
                       _mm256_mul_ps(
                           depth, _mm256_sub_ps(
                                      k(1.0f / 6.0f),
                                      _mm256_mul_ps(
                                          depth, _mm256_sub_ps(
                                                     k(1.0f / 24.0f),
                                                     _mm256_mul_ps(depth, k(1.0f / 120.0f))))))))));
  // FmaExp in lanes: its operations on two halves of four doubles.
  const Doubles8 xd = widen(_mm256_max_ps(_mm256_xor_ps(depth, k(-0.0f)), k(-88.0f)));
  const auto d = [&](std::uint64_t b) TSUBU_LANES {
    return _mm256_castsi256_pd(_mm256_set1_epi64x(std::int64_t(b)));
  };
  const __m256d inv_ln2 = d(kExp2fInvLn2), shift = d(kExp2fShift), c0 = d(kExp2fC0),
                c1 = d(kExp2fC1), c2 = d(kExp2fC2);
  const auto exp4 = [&](__m256d xs) TSUBU_LANES {
    const __m256d z = _mm256_fmadd_pd(inv_ln2, xs, shift);
    const __m256i ki = _mm256_castpd_si256(z);
    const __m256d kd = _mm256_sub_pd(z, shift);
    const __m256d r = _mm256_fmsub_pd(inv_ln2, xs, kd);
    const __m256i tab = _mm256_i64gather_epi64(reinterpret_cast<const long long*>(kExp2fTable),
                                               _mm256_and_si256(ki, _mm256_set1_epi64x(31)), 8);
    const __m256d sc = _mm256_castsi256_pd(_mm256_add_epi64(tab, _mm256_slli_epi64(ki, 47)));
    const __m256d p = _mm256_fmadd_pd(r, c0, c1), r2 = _mm256_mul_pd(r, r),
                  q = _mm256_fmadd_pd(r, c2, one_d);
    return _mm256_mul_pd(_mm256_fmadd_pd(p, r2, q), sc);
  };
  const __m256 complement = _mm256_sub_ps(one, narrow(exp4(xd.lo), exp4(xd.hi)));
  __m256 alpha =
      _mm256_blendv_ps(complement, series, _mm256_cmp_ps(depth, k(0.03125f), _CMP_LT_OQ));
  // 0 unless tau > 0, L > 0 and tau L > 0 (segment_of's and opacity_of_depth's tests).
  const __m256 positive = _mm256_and_ps(
      _mm256_and_ps(_mm256_cmp_ps(mean, zero, _CMP_GT_OQ), _mm256_cmp_ps(length, zero, _CMP_GT_OQ)),
      _mm256_cmp_ps(depth, zero, _CMP_GT_OQ));
  alpha = _mm256_and_ps(alpha, positive);
  const int drawn = _mm256_movemask_ps(_mm256_cmp_ps(alpha, zero, _CMP_GT_OQ)) & lanes;
  if (drawn == 0) return 0;
  // mean_color4's weights and table entry of both ends, then its blend
  // lane by lane.
  const __m256 last_color = k(t.last_color_), last_color1 = k(t.last_color_ - 1.0f);
  const auto color_at = [&](__m256 u, __m256i& i) TSUBU_LANES {
    const __m256 f = _mm256_mul_ps(_mm256_min_ps(one, _mm256_max_ps(zero, u)), last_color);
    i = _mm256_cvttps_epi32(_mm256_min_ps(f, last_color1));
    return _mm256_sub_ps(f, _mm256_cvtepi32_ps(i));
  };
  __m256i ci, cj;
  _mm256_store_ps(L.x, color_at(u0, ci));
  _mm256_store_ps(L.y, color_at(u1, cj));
  _mm256_store_si256(reinterpret_cast<__m256i*>(L.row),
                     _mm256_add_epi32(_mm256_mullo_epi32(cj, _mm256_set1_epi32(t.nc_)), ci));
  _mm256_store_ps(L.alpha, alpha);
  const glm::vec4* color = t.color_.data();
  for (int b = drawn; b != 0; b &= b - 1) {
    const int l = std::countr_zero(unsigned(b));
    const glm::vec4* row = color + L.row[l];
    c[l] = premultiply(L.alpha[l], blend(row, row + t.nc_, L.x[l], L.y[l]));
  }
  return drawn;
}
#undef TSUBU_LANES
#endif

PreIntegration::PreIntegration(const TransferFunction& tf, float unit_distance,
                               float reference_length, int color_resolution)
    : unit_distance_(unit_distance), reference_length_(reference_length) {
  if (!(unit_distance > 0.0f) || !std::isfinite(unit_distance))
    throw invalid_argument("opacity unit distance must be positive and finite");
  if (!(reference_length > 0.0f) || !std::isfinite(reference_length))
    reference_length_ = unit_distance;
  const std::vector<float>& a = tf.opacity_table();
  n_ = int(a.size());
  h_ = 1.0 / double(n_ - 1);
  last_node_ = float(n_ - 1), last_node_d_ = double(n_ - 1), last_interval_ = n_ - 2;
  tau_.resize(a.size());
  for (std::size_t i = 0; i < a.size(); ++i)
    tau_[i] = float(-std::log(1.0 - std::min(double(a[i]), 1.0 - 1e-6)) / double(unit_distance));
  // C at the nodes: trapezoids are exact for a piecewise-linear tau.
  cum_.resize(a.size());
  cum_[0] = 0.0;
  for (std::size_t i = 1; i < a.size(); ++i)
    cum_[i] = cum_[i - 1] + 0.5 * h_ * (double(tau_[i - 1]) + tau_[i]);

  // nonzero_before_[i]: intervals [j, j + 1], j < i, where tau is not zero
  // (tau is linear on an interval: zero at both ends means zero on it).
  nonzero_before_.assign(a.size(), 0);
  for (std::size_t i = 1; i < a.size(); ++i)
    nonzero_before_[i] =
        nonzero_before_[i - 1] + std::uint32_t(tau_[i - 1] > 0.0f || tau_[i] > 0.0f);

  // The range maxima of extinction_bound: level 0 per interval, level k
  // from two of level k - 1.
  const std::size_t intervals = a.size() - 1;
  range_max_.assign(std::size_t(std::bit_width(intervals)) * intervals, 0.0f);
  for (std::size_t i = 0; i < intervals; ++i) range_max_[i] = std::max(tau_[i], tau_[i + 1]);
  for (std::size_t k = 1; (std::size_t(1) << k) <= intervals; ++k)
    for (std::size_t i = 0; i + (std::size_t(1) << k) <= intervals; ++i)
      range_max_[k * intervals + i] =
          std::max(range_max_[(k - 1) * intervals + i],
                   range_max_[(k - 1) * intervals + i + (1u << (k - 1))]);
  bound_floor_ = *std::max_element(tau_.begin(), tau_.end()) * 0x1p-18f;

  // zero_run: first[k] is the least u whose table interval (set_end's i) is
  // at least k, found by bisection over the ordered bits of [0, 1] with
  // set_end itself (i is monotone in u); a run of zero intervals [a, b] holds
  // exactly the u in [first[a], first[b + 1]).
  const auto interval = [this](float u) {
    End e;
    set_end(e, u);
    return e.i;
  };
  std::vector<float> first(a.size(), INFINITY);
  first[0] = -INFINITY;
  for (int k = 1; k <= n_ - 2; ++k) {
    std::uint32_t lo = 0, hi = std::bit_cast<std::uint32_t>(1.0f);  // interval(1) = n - 2 >= k
    while (lo < hi) {
      const std::uint32_t mid = lo + (hi - lo) / 2;
      if (interval(std::bit_cast<float>(mid)) >= k)
        hi = mid;
      else
        lo = mid + 1;
    }
    first[std::size_t(k)] = std::bit_cast<float>(lo);
  }
  zero_run_lo_.assign(a.size() - 1, INFINITY);
  zero_run_hi_.assign(a.size() - 1, -INFINITY);
  for (std::size_t i = 0; i + 1 < a.size();) {
    if (nonzero_before_[i + 1] != nonzero_before_[i]) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j + 2 < a.size() && nonzero_before_[j + 2] == nonzero_before_[j + 1]) ++j;
    for (std::size_t k = i; k <= j; ++k) zero_run_lo_[k] = first[i], zero_run_hi_[k] = first[j + 1];
    i = j + 1;
  }

  nc_ = std::max(color_resolution, 2);
  last_color_ = float(nc_ - 1);
  color_.resize(std::size_t(nc_) * std::size_t(nc_));
  constexpr int kSteps = 32;
  const double step = double(reference_length_) / kSteps;
  for (int j = 0; j < nc_; ++j)
    for (int i = 0; i < nc_; ++i) {
      const double u0 = double(i) / (nc_ - 1), u1 = double(j) / (nc_ - 1);
      // Attenuated emission along the reference segment, step-wise exact for
      // piecewise-constant tau and colour at the step midpoints.
      glm::dvec3 sum(0.0), weighted(0.0);
      double transmittance = 1.0, tau_sum = 0.0;
      for (int m = 0; m < kSteps; ++m) {
        const double u = u0 + (u1 - u0) * (m + 0.5) / kSteps;
        const double tau = extinction(float(u));
        const glm::dvec3 c(glm::vec3(tf.sample_normalized(float(u))));
        const double alpha = 1.0 - std::exp(-tau * step);
        sum += transmittance * alpha * c;
        transmittance *= 1.0 - alpha;
        weighted += tau * c;
        tau_sum += tau;
      }
      const double alpha = 1.0 - transmittance;
      glm::dvec3 mean;
      if (alpha > 1e-7)
        mean = sum / alpha;
      else if (tau_sum > 0.0)
        mean = weighted / tau_sum;  // the thin limit
      else
        mean = glm::dvec3(glm::vec3(tf.sample_normalized(float(0.5 * (u0 + u1)))));
      color_[std::size_t(j) * std::size_t(nc_) + std::size_t(i)] = glm::vec4(glm::vec3(mean), 0.0f);
    }
}

PreIntegration::ValueRuns PreIntegration::value_runs(float offset, float scale) const {
  ValueRuns r;
  r.offset = offset, r.scale = scale;
  r.lo.assign(zero_run_lo_.size(), INFINITY);
  r.hi.assign(zero_run_hi_.size(), -INFINITY);
  if (!std::isfinite(offset) || !(scale > 0.0f) || !std::isfinite(scale)) return r;
  // The non-NaN floats in order as unsigned keys (-inf first, +inf last).
  const auto key = [](float v) {
    const auto b = std::bit_cast<std::uint32_t>(v);
    return (b & 0x80000000u) != 0u ? ~b : b | 0x80000000u;
  };
  const auto value = [](std::uint32_t k) {
    return std::bit_cast<float>((k & 0x80000000u) != 0u ? k & 0x7fffffffu : ~k);
  };
  // The least v with normalize(v) >= b: normalize is monotone (a difference
  // and a product by a positive factor, each rounded monotonically) and gives
  // +inf for v = +inf, so the least such v exists.
  const auto least = [&](float b) {
    std::uint32_t lo = key(-INFINITY), hi = key(INFINITY);
    while (lo < hi) {
      const std::uint32_t mid = lo + (hi - lo) / 2;
      if (r.normalize(value(mid)) >= b)
        hi = mid;
      else
        lo = mid + 1;
    }
    return value(lo);
  };
  for (std::size_t i = 0; i < zero_run_lo_.size(); ++i)
    r.lo[i] = least(zero_run_lo_[i]), r.hi[i] = least(zero_run_hi_[i]);
  return r;
}

float PreIntegration::extinction(float u) const {
  if (!(u > 0.0f)) return tau_.front();  // also NaN
  if (u >= 1.0f) return tau_.back();
  const float f = u * float(n_ - 1);
  const int i = std::min(int(f), n_ - 2);
  const float x = f - float(i);
  return tau_[std::size_t(i)] + x * (tau_[std::size_t(i) + 1] - tau_[std::size_t(i)]);
}

double PreIntegration::inverse_cumulative(double c, std::size_t lo, std::size_t hi) const {
  // C is linear below 0 and above 1 (tau clamps) and quadratic on each table
  // interval (tau linear there); a plateau of C (tau = 0) is skipped to its end.
  if (!(c > 0.0)) return tau_.front() > 0.0f ? c / tau_.front() : 0.0;
  if (c >= cum_.back()) return tau_.back() > 0.0f ? 1.0 + (c - cum_.back()) / tau_.back() : 1.0;
  // cum_[i] <= c < cum_[i + 1], searched among the nodes [lo, hi] the segment spans.
  lo = std::min(lo, cum_.size() - 1), hi = std::clamp(hi, lo, cum_.size() - 1);
  if (cum_[lo] > c) lo = 0;
  if (cum_[hi] <= c) hi = cum_.size() - 1;
  const auto it =
      std::upper_bound(cum_.begin() + std::ptrdiff_t(lo), cum_.begin() + std::ptrdiff_t(hi) + 1, c);
  const auto i = std::size_t(std::max<std::ptrdiff_t>(it - cum_.begin() - 1, 0));
  const double t0 = tau_[i], t1 = tau_[std::min(i + 1, tau_.size() - 1)];
  const double r = c - cum_[i];
  // h x (t0 + x (t1 - t0) / 2) = r, in the form without cancellation:
  // x = 2 r / (h t0 + sqrt((h t0)^2 + 2 h (t1 - t0) r)); the radicand is
  // (h tau(x))^2 >= 0 for the root inside the interval.
  const double b = h_ * t0, disc = std::max(b * b + 2.0 * h_ * (t1 - t0) * r, 0.0);
  const double den = b + std::sqrt(disc);
  const double x = den > 0.0 ? std::clamp(2.0 * r / den, 0.0, 1.0) : 0.0;
  return (double(i) + x) * h_;
}

PreIntegration::DepthInverse PreIntegration::depth_inverse(float u0, float u1, float length,
                                                           float mean_tau) const {
  DepthInverse s;
  s.u0 = u0;
  s.du = double(u1) - double(u0);
  s.total = double(mean_tau) * length;
  s.linear = std::abs(s.du) < h_;  // as mean_extinction: Simpson, tau ~ constant
  if (!s.linear) {
    s.c0 = cumulative(u0);
    s.scale = s.du / length;
    const double f0 = std::clamp(double(std::min(u0, u1)), 0.0, 1.0) * (n_ - 1),
                 f1 = std::clamp(double(std::max(u0, u1)), 0.0, 1.0) * (n_ - 1);
    s.lo = std::size_t(f0), s.hi = std::size_t(f1) + 1;
  }
  return s;
}

float PreIntegration::fraction(const DepthInverse& s, float depth) const {
  if (!(s.total > 0.0)) return 0.0f;
  if (s.linear) return float(std::clamp(depth / s.total, 0.0, 1.0));
  // The optical depth L (C(u0 + x du) - C(u0)) / du grows with x: invert C.
  const double u = inverse_cumulative(s.c0 + double(depth) * s.scale, s.lo, s.hi);
  return float(std::clamp((u - s.u0) / s.du, 0.0, 1.0));
}

float PreIntegration::fraction_at_depth(float u0, float u1, float length, float depth) const {
  return fraction(depth_inverse(u0, u1, length, mean_extinction(u0, u1)), depth);
}

}  // namespace tsubu::detail
