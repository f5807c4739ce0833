#include "render/pre_integration.hpp"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstdint>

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
