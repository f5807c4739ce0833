// The transfer function as the ray integrator reads it: per table entry the
// colour and the opacity already corrected for the step,
//   α' = 1 - (1 - α)^(Δt/Δt₀)
// (Max, "Optical models for direct volume rendering", IEEE TVCG 1(2), 1995:
// the transmittance of a homogeneous segment is exp(-σΔt), so an opacity given
// for the unit length Δt₀ becomes 1 - (1 - α)^(Δt/Δt₀) over Δt). Colour and
// opacity are in separate arrays so that the opacity, needed for every sample,
// is one small array; the SIMD march reads both from entry_rows, where one
// 32-byte row per entry holds everything a lookup lerps. Internal to the
// library.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "render/volume_sampler.hpp"
#include "tsubu/render/transfer_function.hpp"

namespace tsubu::detail {

class VolumeClassifier {
 public:
  struct Lookup {
    int i;    // table entry below the value
    float t;  // fraction towards entry i + 1
  };

  VolumeClassifier() = default;
  // `lo`, `hi`: the value range the table spans; `step_ratio` = Δt/Δt₀ > 0.
  VolumeClassifier(const TransferFunction& tf, double lo, double hi, float step_ratio) {
    const std::vector<float>& a = tf.opacity_table();
    const std::size_t n = a.size();
    alpha_.resize(n);
    color_ = tf.color_table();
    nonzero_before_.resize(n + 1, 0);
    raw_ = a;
    step_ratio_ = step_ratio;
    for (std::size_t i = 0; i < n; ++i) {
      alpha_[i] = corrected(a[i], double(step_ratio));
      // Counted on the uncorrected α, which partial steps use too.
      nonzero_before_[i + 1] = nonzero_before_[i] + (a[i] > 0.0f ? 1u : 0u);
    }
    // Rows of 8 floats for the SIMD march, 32-byte aligned within the vector
    // (8 floats of slack): entry i's and i + 1's α', r, g and b.
    rows_.assign(8 * (n > 1 ? n - 1 : 0) + 8, 0.0f);
    float* row = entry_rows_at(rows_.data());
    for (std::size_t i = 0; i + 1 < n; ++i, row += 8) {
      const float q[8] = {alpha_[i],   alpha_[i + 1],   color_[i].r, color_[i + 1].r,
                          color_[i].g, color_[i + 1].g, color_[i].b, color_[i + 1].b};
      std::copy(q, q + 8, row);
    }
    lo_ = float(lo);
    hi_ = float(std::max(lo, hi));
    last_ = int(n) - 1;
    // A range of zero width maps every value to the first entry (as
    // TransferFunction::normalize does): no division by zero.
    scale_ = hi_ > lo_ ? float(last_) / (hi_ - lo_) : 0.0f;
  }

  // `v` must not be NaN (the integrator drops NaN samples first). Values out
  // of the range, infinities included, clamp to its ends.
  TSUBU_HOT_INLINE Lookup locate(float v) const {
    v = std::min(std::max(v, lo_), hi_);
    const float f = (v - lo_) * scale_;
    const int i = std::min(int(f), last_ - 1);
    return {i, f - float(i)};
  }
  TSUBU_HOT_INLINE float opacity(const Lookup& l) const {
    return alpha_[l.i] + l.t * (alpha_[l.i + 1] - alpha_[l.i]);
  }
  // The opacity of a partial step of `fraction` (in (0, 1)) of a full step,
  // corrected from the uncorrected α: a full step's α' may have rounded to 1
  // (a very large step) and would lose what the partial step needs.
  float partial_opacity(const Lookup& l, float fraction) const {
    const float a = raw_[l.i] + l.t * (raw_[l.i + 1] - raw_[l.i]);
    return corrected(a, double(fraction) * double(step_ratio_));
  }
  TSUBU_HOT_INLINE glm::vec3 color(const Lookup& l) const {
    return color_[l.i] + l.t * (color_[l.i + 1] - color_[l.i]);
  }

  // True when every value a sample can interpolate from nodes in [vmin, vmax]
  // gets opacity exactly 0. A value interpolated in float may stray a few ulps
  // past the nodes' range, so the range is widened by a relative 1e-5 (far
  // more than three nested lerps can round) before it is looked up; an entry
  // counts only if a value can give it non-zero weight (the upper end's entry
  // i + 1 has weight t). An empty range (vmin > vmax: a brick of NaN only) is
  // transparent.
  bool transparent(float vmin, float vmax) const {
    if (vmin > vmax) return true;
    // Equal nodes interpolate exactly (a + f(a - a) = a): no widening then.
    const float m = vmin == vmax ? 0.0f
                                 : 1e-5f * std::max(std::abs(vmin), std::abs(vmax)) +
                                       std::numeric_limits<float>::denorm_min() * 8.0f;
    int i0 = 0, i1 = last_;
    if (std::isfinite(m)) {  // else: infinities, the whole table
      const Lookup a = locate(vmin - m), b = locate(vmax + m);
      i0 = a.i;
      i1 = b.i + (b.t > 0.0f ? 1 : 0);
    }
    return nonzero_before_[std::size_t(i1) + 1] == nonzero_before_[std::size_t(i0)];
  }
  bool all_transparent() const { return nonzero_before_.back() == 0; }

  // 1 - (1 - α)^x as -expm1(x log1p(-α)), in double: exact for small α and
  // small x, where 1 - pow(1 - α, x) in float would cancel. α >= 1 is opaque
  // for any x > 0 (guarded: log1p(-1) is -inf).
  static float corrected(float alpha, double x) {
    if (!(alpha > 0.0f)) return 0.0f;
    if (alpha >= 1.0f) return 1.0f;
    return float(std::clamp(-std::expm1(x * std::log1p(-double(alpha))), 0.0, 1.0));
  }

  const std::vector<float>& alpha_table() const { return alpha_; }
  // For the SIMD march: per entry i < last() a row of 8 floats, 32-byte
  // aligned: α'[i], α'[i + 1], r[i], r[i + 1], g[i], g[i + 1], b[i], b[i + 1]
  // (the two entries a lookup lerps, one 32-byte load per lane).
  const float* entry_rows() const { return entry_rows_at(rows_.data()); }
  // For the SIMD march: the scale from value to table position and the last
  // entry.
  float scale() const { return scale_; }
  int last() const { return last_; }
  float lo() const { return lo_; }
  float hi() const { return hi_; }

 private:
  std::vector<float> alpha_;  // corrected for a full step
  std::vector<float> raw_;    // the transfer function's α (per voxel)
  float step_ratio_ = 1.0f;
  std::vector<glm::vec3> color_;
  std::vector<std::uint32_t> nonzero_before_;  // entries with α' > 0 before index i
  std::vector<float> rows_;                    // entry_rows, from its first 32-byte boundary
  // Aligned where used: the vector's storage moves with copies.
  template <class F>
  static F* entry_rows_at(F* p) {
    const auto a = reinterpret_cast<std::uintptr_t>(p);
    return p + ((32 - a % 32) % 32) / sizeof(float);
  }
  float lo_ = 0.0f, hi_ = 1.0f, scale_ = 0.0f;
  int last_ = 1;
};

}  // namespace tsubu::detail
