// The particle density that reproduces a transfer function's opacity, as in
// particle-based volume rendering (Sakamoto, Nonaka, Koyamada & Tanaka,
// "Particle-based volume rendering", APVIS 2007, eq. 9; KVS's
// CellByCellParticleGenerator).
//
// A ray-caster composites opacity alpha per sampling step dt. Opaque particles
// of projected area A placed at density rho (a Poisson process) hide a ray
// segment of length dt with probability 1 - exp(-rho A dt); equating the two
// gives rho = -ln(1 - alpha) / (A dt). With A = l^2, l the length of one
// particle (one pixel, or one sub-pixel at subpixel level L) in object space at
// the object's depth:
//
//     rho(alpha) = -ln(1 - alpha) / (l^2 dt),   capped at rho_max = 1 / l^3.
//
// The cap (KVS's) is the density at which particles of size l touch; it is
// reached at alpha_cap = 1 - exp(-dt / l) and keeps alpha -> 1 finite.
#pragma once

#include <algorithm>
#include <bit>
#include <cmath>
#include <vector>

#include "tsubu/core/math.hpp"
#include "tsubu/render/camera.hpp"
#include "tsubu/render/transfer_function.hpp"

namespace tsubu {

// rho(alpha) for one opacity: 0 for alpha <= 0 or NaN, 1/l^3 for alpha at or
// above the cap (including alpha >= 1). Throws Error for l <= 0 or step <= 0.
float particle_density(float alpha, float particle_length, float step);

// The object-space length of one pixel at the depth of the object's bounding-box
// centre (object space `bounds`, placed in the world by `xform`), divided by the
// subpixel level. An object-space length is a world length divided by the
// xform's mean scale, cbrt|det|. When the centre is at or behind the eye
// (perspective), the depth is taken as 1% of the box diagonal, so that l stays
// positive; a camera inside a volume sees its nearest particles too large then.
float particle_length(const Bounds& bounds, const glm::mat4& xform, const Camera& camera,
                      float subpixel_level = 1.0f);

// rho over the transfer function's table: entry i is rho(alpha_i) with alpha_i
// the opacity table's entry i. Between entries rho is interpolated linearly, as
// the transfer function interpolates opacity (so rho(u) is the density of the
// interpolated table, not of the interpolated opacity: they differ by less
// than one table step).
class ParticleDensityTable {
 public:
  ParticleDensityTable(const TransferFunction& tf, float particle_length, float step);

  int size() const { return int(table_.size()); }
  float particle_length() const { return length_; }
  float step() const { return step_; }
  float cap() const { return cap_; }
  const std::vector<float>& table() const { return table_; }

  // rho at a normalised value u (clamped to [0, 1]; NaN gives 0).
  float at(float u) const {
    if (std::isnan(u)) return 0.0f;
    const float f = std::clamp(u, 0.0f, 1.0f) * last_;
    const int i = std::min(int(f), int(table_.size()) - 2);
    const float t = f - float(i);
    return table_[i] + t * (table_[i + 1] - table_[i]);
  }
  // An upper bound of rho over [u0, u1] (the largest table entry the interval
  // touches), in O(1) from a sparse table. 0 means rho is 0 on all of it.
  float max_over(float u0, float u1) const;
  // The same over table entries [i0, i1] (0 <= i0 <= i1 < size()).
  float max_over_entries(int i0, int i1) const {
    const int k = 31 - std::countl_zero(unsigned(i1 - i0 + 1));
    return std::max(sparse_[k][i0], sparse_[k][i1 - (1 << k) + 1]);
  }
  // The entries max_over(u0, u1) looks at: [first_entry(u0), last_entry(u1)].
  // floor and ceil of the scaled value without the library calls (calls on
  // x86-64's baseline): it lies in [0, last_], where truncation is the floor
  // exactly, and the ceiling is the truncation plus one where it is below.
  int first_entry(float u) const { return std::clamp(int(scaled(u)), 0, size() - 1); }
  int last_entry(float u) const {
    const float f = scaled(u);
    const int t = int(f);
    return std::clamp(t + (float(t) < f ? 1 : 0), 0, size() - 1);
  }
  // True when every table entry is 0: no particle anywhere.
  bool all_zero() const { return all_zero_; }

 private:
  float scaled(float u) const { return std::clamp(u, 0.0f, 1.0f) * last_; }

  std::vector<float> table_;
  std::vector<std::vector<float>> sparse_;  // sparse_[k][i] = max of table_[i .. i + 2^k)
  float length_ = 1.0f, step_ = 1.0f, cap_ = 1.0f, last_ = 1.0f;
  bool all_zero_ = true;
};

}  // namespace tsubu
