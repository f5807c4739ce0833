// Layered sampling of a linear tetrahedron (CellByCellLayeredSampling).
// Internal.
//
// The value s is linear in a tetrahedron, so the value of a uniform point has
// the distribution of a linear functional over a simplex: its density is the
// quadratic B-spline with knots at the four node values t_0..t_3 (Curry &
// Schoenberg 1966), and its distribution function is
//     G(s) = sum_i (s - t_i)_+^3 / prod_{j != i} (t_j - t_i)
// (the truncated-power form of the B-spline's integral). The cell's mean
// density is then the integral of rho(s) dG(s), taken over the transfer
// function's table intervals inside [t_0, t_3] (rho is linear on each; the
// trapezoid rule within an interval is the only approximation). A particle
// draws an interval by its mass, a value in it by inverting G, and then a
// point uniform on the iso-surface slice s = const, which is a triangle or a
// quadrilateral (points at one value are uniform on the slice because the
// gradient is constant in the cell).
#pragma once

#include <algorithm>
#include <cmath>

#include "mapper/cell_by_cell_kernel.hpp"

namespace tsubu::detail {

struct TetLayers {
  static constexpr int kMaxEdges = 258;
  int bins = 0;
  float edge[kMaxEdges];       // value at the bins' edges, increasing
  float G[kMaxEdges];          // the distribution function at each edge
  float cdf[kMaxEdges];        // cumulative particle mass, cdf[bins] = mean density
  double t[4] = {0, 0, 0, 0};  // sorted knots, separated by at least a small gap
  bool constant = false;       // all node values equal: uniform sampling
};

inline double tet_value_cdf(const double t[4], double s) {
  if (s <= t[0]) return 0.0;
  if (s >= t[3]) return 1.0;
  double g = 0.0;
  const bool low = s < 0.5 * (t[1] + t[2]);
  for (int i = 0; i < 4; ++i) {
    // The lower half from below, the upper half as 1 - (the same from above):
    // fewer terms, less cancellation.
    const double d = low ? s - t[i] : t[i] - s;
    if (!(d > 0.0)) continue;
    double p = 1.0;
    for (int j = 0; j < 4; ++j)
      if (j != i) p *= low ? t[j] - t[i] : t[i] - t[j];
    g += d * d * d / p;
  }
  return std::clamp(low ? g : 1.0 - g, 0.0, 1.0);
}

// Builds the layers; returns the mean density over the tetrahedron.
inline float build_tet_layers(const float u[4], const ParticleDensityTable& rho, TetLayers& L) {
  double t[4] = {u[0], u[1], u[2], u[3]};
  std::sort(t, t + 4);
  const double span = t[3] - t[0];
  L.constant = !(span > 1e-6);
  if (L.constant) {
    std::copy(t, t + 4, L.t);
    L.edge[0] = float(t[0]);
    L.bins = 0;
    return rho.at(float(t[0]));
  }
  // Coincident knots would divide by zero: keep them apart by 1e-4 of the span
  // (a shift of the value far below one table step).
  const double gap = 1e-4 * span;
  for (int i = 1; i < 4; ++i) t[i] = std::max(t[i], t[i - 1] + gap);
  std::copy(t, t + 4, L.t);
  const double last = double(rho.size() - 1);
  const int j0 = int(std::floor(t[0] * last)) + 1, j1 = int(std::ceil(t[3] * last)) - 1;
  int n = 0;
  L.edge[n++] = float(t[0]);
  for (int j = std::max(j0, 0); j <= j1 && n < TetLayers::kMaxEdges - 1; ++j)
    if (double(j) / last > t[0] && double(j) / last < t[3]) L.edge[n++] = float(double(j) / last);
  L.edge[n++] = float(t[3]);
  L.bins = n - 1;
  L.cdf[0] = 0.0f;
  L.G[0] = 0.0f;
  float rho_prev = rho.at(L.edge[0]);
  for (int b = 0; b < L.bins; ++b) {
    L.G[b + 1] = float(tet_value_cdf(L.t, L.edge[b + 1]));
    const float r = rho.at(L.edge[b + 1]);
    L.cdf[b + 1] = L.cdf[b] + std::max(L.G[b + 1] - L.G[b], 0.0f) * 0.5f * (rho_prev + r);
    rho_prev = r;
  }
  return L.cdf[L.bins];
}

// A value drawn from rho(s) dG(s), from two uniforms.
inline float sample_tet_value(const TetLayers& L, float r1, float r2) {
  if (L.constant || L.bins == 0) return L.edge[0];
  const float target = r1 * L.cdf[L.bins];
  const int b = int(std::upper_bound(L.cdf + 1, L.cdf + L.bins + 1, target) - (L.cdf + 1));
  const int bin = std::min(b, L.bins - 1);
  // Invert G inside the bin by bisection (G is increasing).
  const double g = L.G[bin] + double(r2) * (L.G[bin + 1] - L.G[bin]);
  double lo = L.edge[bin], hi = L.edge[bin + 1];
  for (int it = 0; it < 24; ++it) {
    const double mid = 0.5 * (lo + hi);
    (tet_value_cdf(L.t, mid) < g ? lo : hi) = mid;
  }
  return float(0.5 * (lo + hi));
}

// A point uniform on the slice {x : s(x) = s} of the tetrahedron (p, u), from
// three uniforms; false when the slice is empty (s outside the node values).
inline bool sample_tet_slice(const glm::vec3 p[4], const float u[4], float s, float r1, float r2,
                             float r3, glm::vec3& out) {
  int below[4], above[4], nb = 0, na = 0;
  for (int i = 0; i < 4; ++i) (u[i] <= s ? below[nb++] : above[na++]) = i;
  if (nb == 0 || na == 0) return false;
  auto cut = [&](int a, int b) {
    const float d = u[b] - u[a];
    const float t = d != 0.0f ? std::clamp((s - u[a]) / d, 0.0f, 1.0f) : 0.5f;
    return p[a] + t * (p[b] - p[a]);
  };
  glm::vec3 q[4];
  int nq = 0;
  if (nb == 1) {
    for (int k = 0; k < 3; ++k) q[nq++] = cut(below[0], above[k]);
  } else if (na == 1) {
    for (int k = 0; k < 3; ++k) q[nq++] = cut(below[k], above[0]);
  } else {  // two below, two above: the quadrilateral in cyclic order
    q[0] = cut(below[0], above[0]);
    q[1] = cut(below[0], above[1]);
    q[2] = cut(below[1], above[1]);
    q[3] = cut(below[1], above[0]);
    nq = 4;
  }
  glm::vec3 a = q[0], b = q[1], c = q[2];
  if (nq == 4) {
    const float a1 = glm::length(glm::cross(q[1] - q[0], q[2] - q[0]));
    const float a2 = glm::length(glm::cross(q[2] - q[0], q[3] - q[0]));
    const float sum = a1 + a2;
    if (sum > 0.0f && r1 * sum >= a1) b = q[2], c = q[3];
  }
  // Uniform in a triangle (Osada et al. 2002): sqrt of one uniform.
  const float sr = std::sqrt(r2);
  out = (1.0f - sr) * a + sr * (1.0f - r3) * b + sr * r3 * c;
  return true;
}

}  // namespace tsubu::detail
