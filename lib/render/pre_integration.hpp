// Pre-integrated emission-absorption for linear segments (internal).
//
// Extinction: the transfer function's opacity a(u) is the opacity of a slab of
// thickness `unit_distance` (as VTK's ScalarOpacityUnitDistance), so the
// extinction coefficient is tau(u) = -ln(1 - a(u)) / unit_distance, with a
// capped at 1 - 1e-6 so that tau stays finite. tau is piecewise linear in the
// normalised value u between the table's nodes, and constant beyond [0, 1]
// (the transfer function clamps).
//
// Opacity, exact for any length: along a segment of length L whose value goes
// linearly from u0 to u1, the optical depth is L times the mean of tau over
// [u0, u1], and the mean is (C(u1) - C(u0)) / (u1 - u0) with C the integral
// of tau (Max, Hanrahan & Crawfis, "Area and volume coherence for efficient
// visualization of 3D scalar functions", 1990; Engel, Kraus & Ertl,
// "High-quality pre-integrated volume rendering using hardware-accelerated
// pixel shading", Graphics Hardware 2001). So alpha = 1 - exp(-L * mean_tau)
// needs only a 1D table.
//
// Colour: the emitted colour c(u) tau(u) attenuated inside the segment does
// depend on L (Röttger, Kraus & Ertl, "Hardware-accelerated volume and
// isosurface rendering based on cell-projection", IEEE Visualization 2000,
// tabulate it over (u0, u1, L)). Here a 2D table holds, for one reference
// length L_ref (half the mesh's mean edge length, a typical segment), the
// opacity-weighted mean colour of the segment, C_ref / alpha_ref; a segment of
// length L gets premultiplied colour alpha_L * that mean. This is exact when
// the colour does not vary along the segment or L = L_ref, and its error
// grows with |L - L_ref| * (change of colour over the segment) * alpha.
#pragma once

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "tsubu/render/transfer_function.hpp"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace tsubu::detail {

// exp(x) as std::exp.
struct StdExp {
  float operator()(float x) const { return std::exp(x); }
};
#if defined(__x86_64__)
// Whether FmaExp is glibc's expf on this CPU (and may be used): glibc takes
// its FMA form (__expf_fma) where the CPU has FMA and AVX2, and on first use
// FmaExp is compared with the process's std::exp bit for bit on 4,000-odd
// arguments (off if one differs: another C library); set_fma_exp(false)
// turns FmaExp off (for tests: then the callers use StdExp).
bool fma_exp();
void set_fma_exp(bool on);
// glibc's __exp2f_data: tab[i] = bits(2^(i/32)) - (i << 47) (FmaExp, and
// SweepLanes::segments8 in lanes).
inline constexpr std::uint64_t kExp2fTable[32] = {
    0x3ff0000000000000, 0x3fefd9b0d3158574, 0x3fefb5586cf9890f, 0x3fef9301d0125b51,
    0x3fef72b83c7d517b, 0x3fef54873168b9aa, 0x3fef387a6e756238, 0x3fef1e9df51fdee1,
    0x3fef06fe0a31b715, 0x3feef1a7373aa9cb, 0x3feedea64c123422, 0x3feece086061892d,
    0x3feebfdad5362a27, 0x3feeb42b569d4f82, 0x3feeab07dd485429, 0x3feea47eb03a5585,
    0x3feea09e667f3bcd, 0x3fee9f75e8ec5f74, 0x3feea11473eb0187, 0x3feea589994cce13,
    0x3feeace5422aa0db, 0x3feeb737b0cdc5e5, 0x3feec49182a3f090, 0x3feed503b23e255d,
    0x3feee89f995ad3ad, 0x3feeff76f2fb5e47, 0x3fef199bdd85529c, 0x3fef3720dcef9069,
    0x3fef5818dcfba487, 0x3fef7c97337b9b5f, 0x3fefa4afa2a490da, 0x3fefd0765b6e4540};
// Its constants: 32 / ln 2, the shift 1.5 2^52 and the cubic's coefficients.
inline constexpr std::uint64_t kExp2fInvLn2 = 0x40471547652b82fe, kExp2fShift = 0x4338000000000000,
                               kExp2fC0 = 0x3ebc6af84b912394, kExp2fC1 = 0x3f2ebfce50fac4f3,
                               kExp2fC2 = 0x3f962e42ff0c52d6;
// exp(x) for x in [-88, 0] by the operations of glibc's __expf_fma (2.27 and
// later: x / ln 2 in 32nds rounded by a shift, 2^(k/32) from a table, a cubic
// in double, FMA where it uses FMA), so the same bits, inline; only in code
// compiled for FMA (target("avx2,fma")). Below -88 (and for -inf) the value
// at -88, below 2^-126: 1 - exp(x) is 1 either way, which is all that
// opacity_of_depth asks. Not for x > 0 or a NaN.
struct FmaExp {
  __attribute__((target("avx2,fma"))) float operator()(float x) const {
    const auto d = [](std::uint64_t b) {
      return _mm_castsi128_pd(_mm_cvtsi64_si128(std::int64_t(b)));
    };
    const __m128d inv_ln2 = d(kExp2fInvLn2), shift = d(kExp2fShift), c0 = d(kExp2fC0),
                  c1 = d(kExp2fC1), c2 = d(kExp2fC2), one = d(0x3ff0000000000000);
    const __m128d xd =
        _mm_cvtss_sd(_mm_setzero_pd(), _mm_max_ss(_mm_set_ss(x), _mm_set_ss(-88.0f)));
    const __m128d z = _mm_fmadd_sd(inv_ln2, xd, shift);
    const auto ki = std::uint64_t(_mm_cvtsi128_si64(_mm_castpd_si128(z)));
    const __m128d kd = _mm_sub_sd(z, shift);
    const __m128d r = _mm_fmsub_sd(inv_ln2, xd, kd);
    const __m128d sc = d(kExp2fTable[ki % 32] + (ki << 47));
    const __m128d p = _mm_fmadd_sd(r, c0, c1), r2 = _mm_mul_sd(r, r), q = _mm_fmadd_sd(r, c2, one);
    const __m128d y = _mm_mul_sd(_mm_fmadd_sd(p, r2, q), sc);
    return _mm_cvtss_f32(_mm_cvtsd_ss(_mm_setzero_ps(), y));
  }
};
#endif

class PreIntegration {
 public:
  PreIntegration(const TransferFunction& tf, float unit_distance, float reference_length,
                 int color_resolution = 128);

  float extinction(float u) const;

  // One end of a segment on the table: what mean_extinction derives from its
  // value u alone. A walk's consecutive segments share an end (the exit of
  // one is the entry of the next), so Sweep keeps the last one. C(u) is not
  // kept: whether the last segment had computed it changed from segment to
  // segment, and the branch on it mispredicted more (68 k times in 188 k
  // differences of C at 128^2) than a second C costs.
  struct End {
    float u = 0.0f;
    float f = 0.0f;                       // clamp(u, 0, 1) (n - 1)
    int i = 0;                            // the table interval min(int(f), n - 2)
    bool finite = false, inside = false;  // inside: 0 <= u <= 1
  };
  // Written field by field in place: a copy of a freshly built End was read
  // as one 16-byte load of several smaller stores, which the CPU cannot
  // forward (13% of an exact frame's time stalled there).
  void set_end(End& e, float u) const {
    e.u = u;
    e.finite = std::isfinite(u);
    if (!e.finite) return;  // int(f) of a NaN would be undefined
    e.f = clamp01(u) * last_node_;
    e.i = std::min(int(e.f), last_interval_);
    e.inside = (u >= 0.0f) & (u <= 1.0f);
  }
  // The values u whose table interval lies in the run of zero-extinction
  // intervals around e's, [lo, hi) (an empty range if e's interval has
  // extinction or e is not finite): for e0 = e and any finite u1 in it,
  // mean_extinction gives 0 by its first test.
  void zero_run(const End& e, float& lo, float& hi) const {
    run_at(e, zero_run_lo_.data(), zero_run_hi_.data(), lo, hi);
  }
  // The same from the bounds run_lo, run_hi per interval (zero_run's or ValueRuns').
  static void run_at(const End& e, const float* run_lo, const float* run_hi, float& lo, float& hi) {
    lo = INFINITY, hi = -INFINITY;
    if (!e.finite) return;
    lo = run_lo[std::size_t(e.i)], hi = run_hi[std::size_t(e.i)];
  }
  // The mean extinction over a linear segment from u0 to u1 (any order).
  // Inline: it runs once per cell step of both renderers.
  float mean_extinction(float u0, float u1) const {
    End e0, e1;
    set_end(e0, u0);
    set_end(e1, u1);
    return mean_extinction(e0, e1);
  }
  // The same from the two ends.
  float mean_extinction(const End& e0, const End& e1) const {
    if (!e0.finite || !e1.finite) return 0.0f;
    // Empty space first: no extinction on any table interval the segment
    // spans (two loads of a prefix count instead of the integral). The ends'
    // order by values, not std::min/max: those return a reference, and GCC
    // chose between the two fields' addresses by branches, mispredicted
    // 0.5 times per step.
    const int i0 = e0.i, i1 = e1.i;
    const bool up = i0 < i1;
    const int lo = up ? i0 : i1, hi = up ? i1 : i0;
    if (nonzero_before_[std::size_t(hi) + 1] == nonzero_before_[std::size_t(lo)]) return 0.0f;
    // Both ends inside one table interval, where tau is linear: its mean is
    // tau at the mean position, exact (and no difference of C losing digits).
    if (e0.i == e1.i && e0.inside && e1.inside) {
      const auto i = std::size_t(e0.i);
      const float x = 0.5f * (e0.f + e1.f) - float(e0.i);
      return tau_[i] + x * (tau_[i + 1] - tau_[i]);
    }
    const double du = double(e1.u) - double(e0.u);
    // Below one table step the difference of C loses digits: Simpson's rule is
    // exact for tau linear over the segment, and close when a node lies inside.
    if (std::abs(du) < h_)
      return (extinction(e0.u) + 4.0f * extinction(0.5f * (e0.u + e1.u)) + extinction(e1.u)) *
             (1.0f / 6.0f);
    return float(std::max((cumulative(e1.u) - cumulative(e0.u)) / du, 0.0));
  }

  // The table interval of a finite u (set_end's i).
  int interval(float u) const { return std::min(int(clamp01(u) * last_node_), last_interval_); }
  // An upper bound of mean_extinction(e0, e1) from the ends' intervals
  // (e0.i, e1.i; both ends finite): the largest tau at the nodes of the
  // intervals spanned (two loads of a table of range maxima), times
  // 1 + 2^-18, plus 2^-18 of the table's largest tau. The margins are above
  // the rounding of every form of mean_extinction (a few ulps of that
  // maximum; C's difference, whose interval in double may be one off the
  // End's: below 2^-20 of the largest tau), so a computed mean never
  // exceeds the bound, and xi >= bound L implies xi >= tau L (a product
  // rounded monotonically; L >= 0).
  float extinction_bound(int i0, int i1) const {
    const int lo = i0 < i1 ? i0 : i1, hi = i0 < i1 ? i1 : i0;
    const int k = std::bit_width(unsigned(hi - lo + 1)) - 1;
    const int level = k * (last_interval_ + 1);
    return bound_of(level + lo, level + hi + 1 - (1 << k));
  }
  // The same from the two range maxima's entries (ia, ib).
  float bound_of(int ia, int ib) const {
    const float a = range_max_[std::size_t(ia)], b = range_max_[std::size_t(ib)];
    return (a < b ? b : a) * (1.0f + 0x1p-18f) + bound_floor_;
  }

  // The segments of one ray, in order: the end of one segment's u1 serves
  // the next segment's u0 when the two values have the same bits (the walk's
  // segments join), so each step evaluates one new end. The same results as
  // PreIntegration's own functions.
  class Sweep {
   public:
    explicit Sweep(const PreIntegration& table) : t_(&table) {}
    float mean_extinction(float u0, float u1) { return in_zero_run(u0, u1) ? 0.0f : integrate(u1); }
    glm::vec4 segment(float u0, float u1, float length) {
      if (in_zero_run(u0, u1)) return glm::vec4(0.0f);
      return t_->segment_of(integrate(u1), u0, u1, length);
    }

   private:
    // The new end on the same zero-extinction run of table intervals as the
    // last: the segment is empty (mean_extinction's first test), found by two
    // compares of u1 instead of its table interval (most steps of a walk; the
    // run stays the same, the end's fields are derived when a segment needs
    // them). One branch: the two compares as bits.
    bool in_zero_run(float u0, float u1) {
      if (!has_last_ || std::bit_cast<std::uint32_t>(u0) != std::bit_cast<std::uint32_t>(u_)) {
        t_->set_end(last_, u0);
        u_ = u0;
        stale_ = false;
        t_->zero_run(last_, run_lo_, run_hi_);
        has_last_ = true;
      }
      if ((unsigned(u1 >= run_lo_) & unsigned(u1 < run_hi_)) == 0u) return false;
      u_ = u1;
      stale_ = true;
      return true;
    }
    // The segment from the last end to u1, not in its zero run.
    [[gnu::noinline]] float integrate(float u1) {
      const float tau = t_->advance(last_, u_, stale_, u1, run_lo_, run_hi_,
                                    t_->zero_run_lo_.data(), t_->zero_run_hi_.data());
      u_ = u1;
      stale_ = false;
      return tau;
    }

    const PreIntegration* t_;
    End last_;                             // the last segment's u1 end, unless stale_
    float u_ = 0.0f;                       // the last segment's u1
    float run_lo_ = 0.0f, run_hi_ = 0.0f;  // the zero run of u_'s interval (see zero_run)
    bool has_last_ = false, stale_ = false;
  };

  // The zero runs (zero_run) in the raw values v of a frame whose normalised
  // value is u = (v - offset) * scale: lo[i] and hi[i] are the least v with
  // u >= zero_run's lo and hi of interval i (by bisection over the ordered
  // floats; u is monotone in v), so that lo[i] <= v < hi[i] exactly when
  // lo <= u < hi, and a segment's end is tested before it is normalised.
  // Empty runs everywhere unless offset is finite and scale positive and
  // finite (then u could be NaN or not monotone; the runs are only a shortcut).
  struct ValueRuns {
    std::vector<float> lo, hi;
    float offset = 0.0f, scale = 1.0f;
    float normalize(float v) const { return (v - offset) * scale; }
  };
  ValueRuns value_runs(float offset, float scale) const;

  // The sweeps of up to eight rays side by side (kLanes), one per lane of
  // the walk in lanes (walk_rays_in_lanes), over raw values: Sweep's results
  // for the normalised values, segment by segment. The state the zero-run
  // test reads (the last end's raw value, its zero run in raw values) is kept
  // in lanes, so that take_zero_runs tests four lanes' segments at once; a
  // segment it does not take goes to segment(), one lane at a time.
  class SweepLanes {
   public:
    static constexpr int kLanes = 8;  // kTetWideLanes (tet_packet.hpp)
    SweepLanes(const PreIntegration& table, const ValueRuns& runs)
        : t_(&table),
          run_lo_(runs.lo.data()),
          run_hi_(runs.hi.data()),
          offset_(runs.offset),
          scale_(runs.scale) {
      for (int l = 0; l < kLanes; ++l) reset(l);
    }
    // A new ray in lane l. The last end is a NaN (finite false, an empty zero
    // run): what set_end and zero_run give for that value, so a first v0
    // with the same bits may skip the reset.
    void reset(int l) {
      last_[l] = std::numeric_limits<float>::quiet_NaN();
      lo_[l] = INFINITY, hi_[l] = -INFINITY;
      stale_[l] = 0;
      end_[l] = End{};
    }
    // Lane l's segment from raw v0 to v1 of length L: premultiplied colour
    // (rgb) and opacity (a), as Sweep::segment of the normalised values.
    template <class Exp = StdExp>
    [[gnu::always_inline]] glm::vec4 segment(int l, float v0, float v1, float length,
                                             Exp exp = {}) {
      float u0, u1;
      const float tau = mean_extinction(l, v0, v1, u0, u1);
      return t_->segment_of(tau, u0, u1, length, exp);
    }
    // Its mean extinction, as Sweep::mean_extinction of the normalised values
    // u0, u1 (given; in the zero run, where it is 0, u1 is u0).
    [[gnu::always_inline]] float mean_extinction(int l, float v0, float v1, float& u0, float& u1) {
      u0 = normalize(v0);
      if (std::bit_cast<std::uint32_t>(v0) != std::bit_cast<std::uint32_t>(last_[l])) {
        t_->set_end(end_[l], u0);
        run_at(end_[l], run_lo_, run_hi_, lo_[l], hi_[l]);
        last_[l] = v0;
        stale_[l] = 0;
      }
      if ((unsigned(v1 >= lo_[l]) & unsigned(v1 < hi_[l])) != 0u) {
        last_[l] = v1;
        stale_[l] = -1;
        u1 = u0;
        return 0.0f;
      }
      u1 = normalize(v1);
      const float tau = t_->advance(end_[l], normalize(last_[l]), stale_[l] != 0, u1, lo_[l],
                                    hi_[l], run_lo_, run_hi_);
      last_[l] = v1;
      stale_[l] = 0;
      return tau;
    }
#if defined(__x86_64__)
    // What may_reach needs of eight lanes' segments from raw v0[l] to
    // v1[l], in AVX2 lanes (only in code compiled for AVX2): both ends'
    // intervals (interval()) and extinction_bound's two entries, lane l at
    // bit l of the masks.
    struct Bounds8 {
      alignas(32) std::int32_t ia[kLanes], ib[kLanes], i1[kLanes];
      int finite = 0, finite1 = 0;  // both ends finite; v1's end finite
    };
    __attribute__((target("avx2"))) void bounds8(const float* v0, const float* v1,
                                                 Bounds8& b) const {
      const __m256 offset = _mm256_set1_ps(offset_), scale = _mm256_set1_ps(scale_);
      const __m256 u0 = _mm256_mul_ps(_mm256_sub_ps(_mm256_loadu_ps(v0), offset), scale),
                   u1 = _mm256_mul_ps(_mm256_sub_ps(_mm256_loadu_ps(v1), offset), scale);
      const __m256 abs_mask = _mm256_castsi256_ps(_mm256_set1_epi32(0x7fffffff)),
                   inf = _mm256_set1_ps(INFINITY);
      const __m256 finite0 = _mm256_cmp_ps(_mm256_and_ps(u0, abs_mask), inf, _CMP_LT_OQ),
                   finite1 = _mm256_cmp_ps(_mm256_and_ps(u1, abs_mask), inf, _CMP_LT_OQ);
      const __m256 last_node = _mm256_set1_ps(t_->last_node_);
      const __m256i last_interval = _mm256_set1_epi32(t_->last_interval_);
      // interval(u) (clamp01's order), 0 where u is not finite.
      const auto interval = [&](__m256 u, __m256 finite) __attribute__((target("avx2"))) {
        const __m256 f = _mm256_mul_ps(
            _mm256_min_ps(_mm256_set1_ps(1.0f), _mm256_max_ps(_mm256_setzero_ps(), u)), last_node);
        return _mm256_and_si256(_mm256_min_epi32(_mm256_cvttps_epi32(f), last_interval),
                                _mm256_castps_si256(finite));
      };
      const __m256i i0 = interval(u0, finite0), i1 = interval(u1, finite1);
      const __m256i lo = _mm256_min_epi32(i0, i1), hi = _mm256_max_epi32(i0, i1);
      const __m256i one = _mm256_set1_epi32(1);
      // bit_width(hi - lo + 1) - 1: the exponent of the count as a float (exact below 2^24).
      const __m256i k =
          _mm256_sub_epi32(_mm256_srli_epi32(_mm256_castps_si256(_mm256_cvtepi32_ps(
                                                 _mm256_add_epi32(_mm256_sub_epi32(hi, lo), one))),
                                             23),
                           _mm256_set1_epi32(127));
      const __m256i level = _mm256_mullo_epi32(k, _mm256_add_epi32(last_interval, one));
      _mm256_store_si256(reinterpret_cast<__m256i*>(b.ia), _mm256_add_epi32(level, lo));
      _mm256_store_si256(reinterpret_cast<__m256i*>(b.ib),
                         _mm256_sub_epi32(_mm256_add_epi32(_mm256_add_epi32(level, hi), one),
                                          _mm256_sllv_epi32(one, k)));
      _mm256_store_si256(reinterpret_cast<__m256i*>(b.i1), i1);
      b.finite = _mm256_movemask_ps(_mm256_and_ps(finite0, finite1));
      b.finite1 = _mm256_movemask_ps(finite1);
    }
    // Whether lane l's segment to raw v1 of length L (its bounds8 in b) may
    // pass xi < tau L (tau: mean_extinction's): false where xi >=
    // extinction_bound L, or where an end is not finite (tau 0), the same
    // decision as xi < tau L without tau; then the segment is taken (the
    // state as mean_extinction leaves it: the last end v1, its End to be set
    // when needed, its zero run that of v1's interval). True: nothing
    // changed, the segment is still to be given to mean_extinction.
    [[gnu::always_inline]] bool may_reach(int l, const Bounds8& b, float v1, float length,
                                          float xi) {
      if ((b.finite >> l & 1) != 0 && xi < t_->bound_of(b.ia[l], b.ib[l]) * length) return true;
      const bool finite1 = (b.finite1 >> l & 1) != 0;
      const auto i1 = std::size_t(b.i1[l]);
      last_[l] = v1;
      stale_[l] = -1;
      lo_[l] = finite1 ? run_lo_[i1] : INFINITY, hi_[l] = finite1 ? run_hi_[i1] : -INFINITY;
      return false;
    }
#endif
#if defined(__SSE2__)
    // Of lanes first .. first + 3 (first 0 or 4), those among `candidates`
    // (all bits set) whose segment from v0 to v1 starts at the lane's last
    // end (same bits) and ends in its zero run: empty segments, taken here
    // (segment() would return 0 for them and leave the same state). Returned
    // as bits, lane first + l at bit l.
    int take_zero_runs(int first, __m128i candidates, __m128 v0, __m128 v1) {
      float* const last_at = last_ + first;
      float* const stale_at = reinterpret_cast<float*>(stale_ + first);
      const __m128 last = _mm_load_ps(last_at);
      const __m128 in = _mm_and_ps(_mm_cmpge_ps(v1, _mm_load_ps(lo_ + first)),
                                   _mm_cmplt_ps(v1, _mm_load_ps(hi_ + first)));
      const __m128 take = _mm_and_ps(
          _mm_and_ps(_mm_castsi128_ps(candidates), in),
          _mm_castsi128_ps(_mm_cmpeq_epi32(_mm_castps_si128(v0), _mm_castps_si128(last))));
      _mm_store_ps(last_at, _mm_or_ps(_mm_and_ps(take, v1), _mm_andnot_ps(take, last)));
      _mm_store_ps(stale_at, _mm_or_ps(_mm_load_ps(stale_at), take));
      return _mm_movemask_ps(take);
    }
#endif
#if defined(__x86_64__)
    // All eight lanes at once in AVX2 registers (the eight-lane walk's
    // batch; only in code compiled for AVX2): take_zero_runs on lanes 0-3
    // and on lanes 4-7, the same compares and state, lane l at bit l.
    // PreIntegration.SweepLanesTakeTheSameInBothForms compares the two.
    [[gnu::always_inline]] __attribute__((target("avx2"))) int take_zero_runs8(__m256i candidates,
                                                                               __m256 v0,
                                                                               __m256 v1) {
      const __m256 last = _mm256_load_ps(last_);
      const __m256 in = _mm256_and_ps(_mm256_cmp_ps(v1, _mm256_load_ps(lo_), _CMP_GE_OQ),
                                      _mm256_cmp_ps(v1, _mm256_load_ps(hi_), _CMP_LT_OQ));
      const __m256 take = _mm256_and_ps(_mm256_and_ps(_mm256_castsi256_ps(candidates), in),
                                        _mm256_castsi256_ps(_mm256_cmpeq_epi32(
                                            _mm256_castps_si256(v0), _mm256_castps_si256(last))));
      _mm256_store_ps(last_, _mm256_blendv_ps(last, v1, take));
      float* const stale = reinterpret_cast<float*>(stale_);
      _mm256_store_ps(stale, _mm256_or_ps(_mm256_load_ps(stale), take));
      return _mm256_movemask_ps(take);
    }
    // The segments of the lanes in `lanes` (bits, lane l at bit l), each
    // from raw v0[l] to v1[l] over [t0[l], t1[l]], in AVX2 lanes (the
    // eight-lane walk's whole segments the zero-run batch left; only where
    // fma_exp()): for each, segment(l, v0[l], v1[l], t1[l] - t0[l], FmaExp{})
    // bit for bit, and the same state after. A lane's mean extinction is a
    // function of its (u0, u1) alone (the state is a cache of its first end),
    // so both ends' table intervals, the empty-space test, the same-interval
    // form, Simpson's rule and C(u) in double (two halves of four) are
    // computed for all eight lanes by the scalar operations in their order
    // and selected by masks, then the opacity (FmaExp's cubic in double
    // lanes). The table values are loaded lane by lane for the lanes asked
    // (a hardware gather of eight costs ~12 cycles on Zen 3, and ~2.5 lanes
    // a step are asked), and the colour is blended lane by lane (SSE) for the
    // lanes whose opacity is > 0: c[l] gets their premultiplied colour and
    // opacity, and they are returned as bits (segment() gives the others
    // a = 0). PreIntegration.SegmentsInLanesAreTheSweepsSegments compares.
    __attribute__((target("avx2,fma"))) int segments8(int lanes, const float* t0, const float* t1,
                                                      const float* v0, const float* v1,
                                                      glm::vec4* c);
#endif

   private:
#if defined(__x86_64__)
    // segments8's lanes: the table indices, then what is loaded at them (for
    // the lanes asked; the others hold values of earlier calls, unused).
    struct alignas(32) Loads8 {
      std::int32_t lo[kLanes] = {}, hi1[kLanes] = {};  // the intervals spanned (hi1: one past)
      std::int32_t i0[kLanes] = {}, i1[kLanes] = {}, im[kLanes] = {};  // u0, u1, the midpoint
      std::int32_t d0[kLanes] = {}, d1[kLanes] = {};                   // C's intervals (in double)
      std::uint32_t nz_lo[kLanes] = {}, nz_hi1[kLanes] = {};
      float a0[kLanes] = {}, b0[kLanes] = {}, a1[kLanes] = {}, b1[kLanes] = {};  // tau at i, i + 1
      float am[kLanes] = {}, bm[kLanes] = {}, ca0[kLanes] = {}, cb0[kLanes] = {};
      float ca1[kLanes] = {}, cb1[kLanes] = {}, run_lo[kLanes] = {}, run_hi[kLanes] = {};
      double cum0[kLanes] = {}, cum1[kLanes] = {};
      float alpha[kLanes] = {}, x[kLanes] = {}, y[kLanes] = {};  // the colour's weights
      std::int32_t row[kLanes] = {};                             // and its table entry
    };
    Loads8 loads_;
#endif
    alignas(32) float last_[kLanes];             // the last end's raw value
    alignas(32) float lo_[kLanes], hi_[kLanes];  // its zero run in raw values
    alignas(32) std::int32_t stale_[kLanes];     // all bits: end_ is not the last end's
    End end_[kLanes];
    const PreIntegration* t_;
    const float *run_lo_, *run_hi_;  // the ValueRuns' bounds
    float offset_, scale_;           // and its normalisation, as ValueRuns::normalize
    float normalize(float v) const {
      return (v - offset_) * scale_;
    }
  };

  // 1 - exp(-x) for x >= 0 (0 otherwise): a Taylor polynomial below 1/32
  // (relative error below x^6 / 720 < 1.4e-12), 1 - expf(-x) above, where the
  // absolute error of expf (half an ulp of 1) is below 2e-6 of the result.
  // Half the cost of expm1f (measured 6.7 against 14.4 ns).
  // Both forms are computed and one is selected without a branch: which one
  // applies changes from segment to segment (a third of the branches
  // mispredicted, 91 k of 253 k segments with extinction at 128^2).
  template <class Exp = StdExp>
  [[gnu::always_inline]] static float opacity_of_depth(float x, Exp exp = {}) {
    if (!(x > 0.0f)) return 0.0f;
    const float series =
        x * (1.0f - x * (0.5f - x * (1.0f / 6.0f - x * (1.0f / 24.0f - x * (1.0f / 120.0f)))));
    const float complement = 1.0f - exp(-x);
    // By a mask of bits: GCC compiles a ternary on floats into a branch.
    const std::uint32_t small = 0u - std::uint32_t(x < 0.03125f);
    return std::bit_cast<float>((std::bit_cast<std::uint32_t>(series) & small) |
                                (std::bit_cast<std::uint32_t>(complement) & ~small));
  }
  // Premultiplied colour (rgb) and opacity (a) of a segment of length L.
  glm::vec4 segment(float u0, float u1, float length) const {
    return segment_of(mean_extinction(u0, u1), u0, u1, length);
  }
  // ... whose mean extinction is tau.
  template <class Exp = StdExp>
  [[gnu::always_inline]] glm::vec4 segment_of(float tau, float u0, float u1, float length,
                                              Exp exp = {}) const {
    if (!(tau > 0.0f) || !(length > 0.0f)) return glm::vec4(0.0f);
    // tau * length >= 0 and finite: the opacity is in [0, 1].
    const float alpha = opacity_of_depth(tau * length, exp);
    return premultiply(alpha, mean_color4(u0, u1));
  }
  // (alpha * colour.rgb, alpha).
  [[gnu::always_inline]] static glm::vec4 premultiply(float alpha, const glm::vec4& color) {
#if defined(__SSE2__)
    // glm's alpha * colour in one register, alpha put in lane 3 by two shuffles.
    const __m128 a = _mm_set1_ps(alpha), c = _mm_mul_ps(a, _mm_loadu_ps(&color.x));
    glm::vec4 out;
    _mm_storeu_ps(&out.x, _mm_shuffle_ps(c, _mm_shuffle_ps(c, a, _MM_SHUFFLE(0, 0, 2, 2)),
                                         _MM_SHUFFLE(2, 0, 1, 0)));
    return out;
#else
    glm::vec4 c = alpha * color;
    c.a = alpha;
    return c;
#endif
  }
  glm::vec3 mean_color(float u0, float u1) const {
    return glm::vec3(mean_color4(u0, u1));
  }
  // The same in the first three of four lanes (the table rows are 16 B, so
  // that the compiler can do the four channels at once; the fourth is 0).
  glm::vec4 mean_color4(float u0, float u1) const {
#if defined(__SSE2__)
    // Both ends at once, the same operations: clamp01's, then min(int(f),
    // nc - 2) as int(min(f, nc - 2)) (f >= 0), and f - float(i).
    const __m128 u = _mm_unpacklo_ps(_mm_set_ss(u0), _mm_set_ss(u1));
    const __m128 f = _mm_mul_ps(_mm_min_ps(_mm_set1_ps(1.0f), _mm_max_ps(_mm_setzero_ps(), u)),
                                _mm_set1_ps(last_color_));
    const __m128i ij = _mm_cvttps_epi32(_mm_min_ps(f, _mm_set1_ps(last_color_ - 1.0f)));
    const __m128 xy = _mm_sub_ps(f, _mm_cvtepi32_ps(ij));
    const int i = _mm_cvtsi128_si32(ij), j = _mm_cvtsi128_si32(_mm_shuffle_epi32(ij, 1));
    const float x = _mm_cvtss_f32(xy), y = _mm_cvtss_f32(_mm_shuffle_ps(xy, xy, 1));
    const glm::vec4* row0 = &color_[std::size_t(j) * std::size_t(nc_)];
    return blend(row0 + i, row0 + nc_ + i, x, y);
#else
    return mean_color4_scalar(u0, u1);
#endif
  }
  glm::vec4 mean_color4_scalar(float u0, float u1) const {
    const float f0 = std::clamp(u0, 0.0f, 1.0f) * float(nc_ - 1),
                f1 = std::clamp(u1, 0.0f, 1.0f) * float(nc_ - 1);
    const int i = std::min(int(f0), nc_ - 2), j = std::min(int(f1), nc_ - 2);
    const float x = f0 - float(i), y = f1 - float(j);
    const glm::vec4* row0 = &color_[std::size_t(j) * std::size_t(nc_)];
    return blend(row0 + i, row0 + nc_ + i, x, y);
  }
  // std::clamp(u, 0, 1) without a branch (GCC branches on the references of
  // its std::min(std::max(u, 0), 1)): maxss and minss in the operand order
  // of those (0 > u ? 0 : u, then 1 < m ? 1 : m), a NaN and -0 included.
  static float clamp01(float u) {
#if defined(__SSE2__)
    return _mm_cvtss_f32(_mm_min_ss(_mm_set_ss(1.0f), _mm_max_ss(_mm_setzero_ps(), _mm_set_ss(u))));
#else
    return std::clamp(u, 0.0f, 1.0f);
#endif
  }
  // (1 - y) ((1 - x) a[0] + x a[1]) + y ((1 - x) b[0] + x b[1]) per channel,
  // as glm's vec4 arithmetic computes it (blend_scalar); on SSE2 in one
  // register instead of four scalar operations per step (~45 instructions),
  // the same bytes (no FMA contraction in this build).
  static glm::vec4 blend(const glm::vec4* a, const glm::vec4* b, float x, float y) {
#if defined(__SSE2__)
    const __m128 x1 = _mm_set1_ps(1.0f - x), x0 = _mm_set1_ps(x);
    const auto lerp = [&](const glm::vec4* r) {
      return _mm_add_ps(_mm_mul_ps(x1, _mm_loadu_ps(&r[0].x)),
                        _mm_mul_ps(x0, _mm_loadu_ps(&r[1].x)));
    };
    glm::vec4 c;
    _mm_storeu_ps(&c.x, _mm_add_ps(_mm_mul_ps(_mm_set1_ps(1.0f - y), lerp(a)),
                                   _mm_mul_ps(_mm_set1_ps(y), lerp(b))));
    return c;
#else
    return blend_scalar(a, b, x, y);
#endif
  }
  static glm::vec4 blend_scalar(const glm::vec4* a, const glm::vec4* b, float x, float y) {
    return (1.0f - y) * ((1.0f - x) * a[0] + x * a[1]) + y * ((1.0f - x) * b[0] + x * b[1]);
  }
  // The fraction x in [0, 1] of the segment at which the optical depth from
  // its start reaches `depth` (inverse-transform sampling of the depth):
  // C inverted in closed form on its quadratic piece (a search over the table
  // and one square root).
  float fraction_at_depth(float u0, float u1, float length, float depth) const;
  // The same, for several depths in one segment: what does not depend on the
  // depth, computed once (mean_tau = mean_extinction(u0, u1)).
  struct DepthInverse {
    double u0 = 0, du = 0, total = 0, c0 = 0, scale = 0;
    std::size_t lo = 0, hi = 0;
    bool linear = true;
  };
  DepthInverse depth_inverse(float u0, float u1, float length, float mean_tau) const;
  float fraction(const DepthInverse& s, float depth) const;

  float reference_length() const {
    return reference_length_;
  }
  float unit_distance() const {
    return unit_distance_;
  }

 private:
  // The segment from the last end (its value u_last; `last` holds its End
  // unless stale) to u1, outside the last end's zero run: its mean
  // extinction; `last` becomes u1's End and [lo, hi) u1's zero run, read
  // from the bounds run_lo, run_hi (zero_run's, or ValueRuns').
  [[gnu::always_inline]] float advance(End& last, float u_last, bool stale, float u1, float& lo,
                                       float& hi, const float* run_lo, const float* run_hi) const {
    if (stale) set_end(last, u_last);
    End e1;
    set_end(e1, u1);
    const float tau = mean_extinction(last, e1);
    last = e1;
    run_at(e1, run_lo, run_hi, lo, hi);
    return tau;
  }
  // C(u), the integral of tau from 0 (linear beyond [0, 1], where tau clamps).
  double cumulative(double u) const {
    if (!(u > 0.0)) return u * tau_.front();  // u <= 0; NaN gives NaN, never used
    if (u >= 1.0) return cum_.back() + (u - 1.0) * tau_.back();
    const double f = u * last_node_d_;
    const int i = std::min(int(f), last_interval_);
    const double x = f - i;
    const double t0 = tau_[std::size_t(i)], t1 = tau_[std::size_t(i) + 1];
    return cum_[std::size_t(i)] + h_ * x * (t0 + 0.5 * x * (t1 - t0));
  }
  // The u with C(u) = c, searching the table nodes [lo, hi] first.
  double inverse_cumulative(double c, std::size_t lo, std::size_t hi) const;

  float unit_distance_, reference_length_;
  int n_;
  float last_node_;     // float(n_ - 1)
  double last_node_d_;  // double(n_ - 1)
  int last_interval_;   // n_ - 2
  double h_;
  std::vector<float> tau_;
  std::vector<double> cum_;
  std::vector<std::uint32_t> nonzero_before_;
  // range_max_[k (n - 1) + i]: the largest tau at the nodes of intervals
  // i .. i + 2^k - 1 (where those exist); bound_floor_: 2^-18 of the
  // largest tau (extinction_bound).
  std::vector<float> range_max_;
  float bound_floor_ = 0.0f;
  std::vector<float> zero_run_lo_, zero_run_hi_;  // zero_run's bounds per table interval
  int nc_;
  float last_color_;  // float(nc_ - 1)
  std::vector<glm::vec4> color_;
};

}  // namespace tsubu::detail
