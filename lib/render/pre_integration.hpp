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
  float mean_extinction(float u0, float u1) const;
  // Premultiplied colour (rgb) and opacity (a) of a segment of length L.
  glm::vec4 segment(float u0, float u1, float length) const;
  glm::vec3 mean_color(float u0, float u1) const;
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
