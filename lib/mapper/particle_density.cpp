#include "tsubu/mapper/particle_density.hpp"

#include <bit>
#include <cmath>
#include <limits>

namespace tsubu {

float particle_density(float alpha, float l, float step) {
  if (!(l > 0.0f) || !std::isfinite(l))
    throw invalid_argument("particle length must be finite and positive");
  if (!(step > 0.0f) || !std::isfinite(step))
    throw invalid_argument("sampling step must be finite and positive");
  const double cap = 1.0 / (double(l) * l * l);
  if (!(alpha > 0.0f)) return 0.0f;
  // alpha -> 1 would make -ln(1 - alpha) infinite: beyond the opacity where
  // rho reaches 1/l^3 the density is the cap. Computed in double so that the
  // comparison and log1p see alpha exactly.
  const double a_cap = -std::expm1(-double(step) / double(l));
  if (double(alpha) >= a_cap)
    return float(std::min(cap, double(std::numeric_limits<float>::max())));
  const double rho = -std::log1p(-double(alpha)) / (double(l) * l * step);
  return float(std::min(rho, cap));
}

float particle_length(const Bounds& bounds, const glm::mat4& xform, const Camera& camera,
                      float subpixel_level) {
  if (auto e = camera.validate()) throw *e;
  if (!(subpixel_level >= 1.0f) || !(subpixel_level <= 64.0f))
    throw invalid_argument("subpixel level must be in [1, 64]");
  const CameraFrame cam(camera);
  const Bounds world = bounds.transformed(xform);
  float z = world.empty() ? 1.0f : glm::dot(world.center() - cam.eye, cam.forward);
  const float floor_z = 0.01f * std::max(world.diagonal(), 1e-6f);
  if (!(z > floor_z)) z = floor_z;
  const float scale = std::cbrt(std::abs(glm::determinant(glm::mat3(xform))));
  if (!(scale > 0.0f) || !std::isfinite(scale))
    throw invalid_argument("the object's xform is singular: no object-space length");
  return cam.pixel_length_at(z) / scale / subpixel_level;
}

ParticleDensityTable::ParticleDensityTable(const TransferFunction& tf, float l, float step)
    : length_(l), step_(step) {
  const std::vector<float>& alpha = tf.opacity_table();
  table_.resize(alpha.size());
  for (std::size_t i = 0; i < alpha.size(); ++i) {
    table_[i] = particle_density(alpha[i], l, step);
    if (table_[i] > 0.0f) all_zero_ = false;
  }
  cap_ = particle_density(1.0f, l, step);
  last_ = float(table_.size() - 1);
  // Sparse table for range maxima (Bentley's RMQ): level k holds maxima of 2^k entries.
  sparse_.push_back(table_);
  for (std::size_t w = 2; w <= table_.size(); w *= 2) {
    const std::vector<float>& prev = sparse_.back();
    std::vector<float> next(table_.size() - w + 1);
    for (std::size_t i = 0; i < next.size(); ++i) next[i] = std::max(prev[i], prev[i + w / 2]);
    sparse_.push_back(std::move(next));
  }
}

float ParticleDensityTable::max_over(float u0, float u1) const {
  if (std::isnan(u0) || std::isnan(u1)) return 0.0f;
  if (u0 > u1) std::swap(u0, u1);
  return max_over_entries(first_entry(u0), last_entry(u1));
}

}  // namespace tsubu
