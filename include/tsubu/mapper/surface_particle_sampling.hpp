// Surface particles: a PolygonObject -> PointObject, so that a semi-transparent
// surface fuses with particle volumes in one particle-based rendering
// (particle-based surface rendering; docs/particles.md).
//
// Density: opaque particles of projected area l^2 spread uniformly over a
// surface at n particles per unit area cover a pixel of it (a Poisson
// process) with probability 1 - exp(-n l^2). Equating that with the face's
// opacity alpha gives
//
//     n(alpha) = -ln(1 - alpha) / l^2   particles per unit area,
//
// l the particle length (as for volumes: one pixel, or sub-pixel, in object
// space at the depth of the object's bounding-box centre). alpha -> 1 would be
// infinite: the optical depth -ln(1 - alpha) is capped at `max_optical_depth`
// (5 by default: an opaque surface covers 1 - e^-5 = 99.3% of its pixels per
// pass). Seen at an angle theta the same particles cover
// 1 - (1 - alpha)^(1 / cos theta), the opacity of a thin slab seen obliquely.
//
// Placement: the set's count N = sum_f n(alpha_f) A_f is rounded
// stochastically once per set; particle j picks its triangle by area times
// density (binary search of a prefix sum with one hashed uniform) and a
// uniform point in it (two more: sqrt-barycentric, Osada et al. 2002). Every
// number is RandomKey{seed, pass = set, 0, object, primitive = j, dimension};
// the count's is primitive 2^64 - 1. Colours and normals are interpolated as
// the object binds them; face normals when it has none. Opacity per vertex is
// averaged per face.
#pragma once

#include "tsubu/core/parallel.hpp"
#include "tsubu/object/point_object.hpp"
#include "tsubu/object/polygon_object.hpp"
#include "tsubu/render/camera.hpp"

namespace tsubu {

struct SurfaceParticleParams {
  std::uint32_t repetitions = 1;
  float subpixel_level = 1.0f;
  float max_optical_depth = 5.0f;
  std::uint64_t seed = 0;
  std::uint32_t object = 0;
  bool shading = false;  // packed normals
  std::uint64_t max_particles = std::uint64_t(1) << 31;
  Threading threading;
};

// Particles per unit area for opacity alpha and particle length l.
float surface_particle_density(float alpha, float particle_length, float max_optical_depth = 5.0f);

class SurfaceParticleSampling {
 public:
  using Params = SurfaceParticleParams;
  SurfaceParticleSampling() = default;
  explicit SurfaceParticleSampling(Params p) : params_(p) {}
  const Params& params() const { return params_; }

  PointObject exec(const PolygonObject& surface, const Camera& camera) const;
  // The expected particle count of one set.
  double expected_count(const PolygonObject& surface, const Camera& camera) const;

 private:
  Params params_;
};

}  // namespace tsubu
