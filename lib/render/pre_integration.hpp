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
#include <cmath>
#include <cstdint>
#include <vector>

#include "tsubu/render/transfer_function.hpp"

namespace tsubu::detail {

class PreIntegration {
 public:
  PreIntegration(const TransferFunction& tf, float unit_distance, float reference_length,
                 int color_resolution = 128);

  float extinction(float u) const;
  // The mean extinction over a linear segment from u0 to u1 (any order).
  // Inline: it runs once per cell step of both renderers.
  float mean_extinction(float u0, float u1) const {
    if (!std::isfinite(u0) || !std::isfinite(u1)) return 0.0f;
    // Empty space first: no extinction on any table interval the segment
    // spans (two loads of a prefix count instead of the integral).
    const float s = float(n_ - 1);
    const float f0 = std::clamp(u0, 0.0f, 1.0f) * s, f1 = std::clamp(u1, 0.0f, 1.0f) * s;
    const int i0 = std::min(int(f0), n_ - 2), i1 = std::min(int(f1), n_ - 2);
    if (nonzero_before_[std::size_t(std::max(i0, i1)) + 1] ==
        nonzero_before_[std::size_t(std::min(i0, i1))])
      return 0.0f;
    // Both ends inside one table interval, where tau is linear: its mean is
    // tau at the mean position, exact (and no difference of C losing digits).
    if (i0 == i1 && u0 >= 0.0f && u0 <= 1.0f && u1 >= 0.0f && u1 <= 1.0f) {
      const auto i = std::size_t(i0);
      const float x = 0.5f * (f0 + f1) - float(i0);
      return tau_[i] + x * (tau_[i + 1] - tau_[i]);
    }
    return mean_extinction_spanning(u0, u1);
  }
  // 1 - exp(-x) for x >= 0 (0 otherwise): a Taylor polynomial below 1/32
  // (relative error below x^6 / 720 < 1.4e-12), 1 - expf(-x) above, where the
  // absolute error of expf (half an ulp of 1) is below 2e-6 of the result.
  // Half the cost of expm1f (measured 6.7 against 14.4 ns).
  static float opacity_of_depth(float x) {
    if (!(x > 0.0f)) return 0.0f;
    if (x < 0.03125f)
      return x * (1.0f - x * (0.5f - x * (1.0f / 6.0f - x * (1.0f / 24.0f - x * (1.0f / 120.0f)))));
    return 1.0f - std::exp(-x);
  }
  // Premultiplied colour (rgb) and opacity (a) of a segment of length L.
  glm::vec4 segment(float u0, float u1, float length) const {
    const float tau = mean_extinction(u0, u1);
    if (!(tau > 0.0f) || !(length > 0.0f)) return glm::vec4(0.0f);
    // tau * length >= 0 and finite: the opacity is in [0, 1].
    const float alpha = opacity_of_depth(tau * length);
    return glm::vec4(alpha * mean_color(u0, u1), alpha);
  }
  glm::vec3 mean_color(float u0, float u1) const {
    const float f0 = std::clamp(u0, 0.0f, 1.0f) * float(nc_ - 1),
                f1 = std::clamp(u1, 0.0f, 1.0f) * float(nc_ - 1);
    const int i = std::min(int(f0), nc_ - 2), j = std::min(int(f1), nc_ - 2);
    const float x = f0 - float(i), y = f1 - float(j);
    const glm::vec3* row0 = &color_[std::size_t(j) * std::size_t(nc_)];
    const glm::vec3* row1 = row0 + nc_;
    return (1.0f - y) * ((1.0f - x) * row0[i] + x * row0[i + 1]) +
           y * ((1.0f - x) * row1[i] + x * row1[i + 1]);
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

  float reference_length() const { return reference_length_; }
  float unit_distance() const { return unit_distance_; }

 private:
  // mean_extinction for ends in different table intervals or outside [0, 1].
  float mean_extinction_spanning(float u0, float u1) const;
  double cumulative(double u) const;
  // The u with C(u) = c, searching the table nodes [lo, hi] first.
  double inverse_cumulative(double c, std::size_t lo, std::size_t hi) const;

  float unit_distance_, reference_length_;
  int n_;
  double h_;
  std::vector<float> tau_;
  std::vector<double> cum_;
  std::vector<std::uint32_t> nonzero_before_;
  int nc_;
  std::vector<glm::vec3> color_;
};

}  // namespace tsubu::detail
