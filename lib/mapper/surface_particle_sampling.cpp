#include "tsubu/mapper/surface_particle_sampling.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "mapper/cell_by_cell_kernel.hpp"
#include "tsubu/mapper/particle_density.hpp"

namespace tsubu {

float surface_particle_density(float alpha, float l, float max_optical_depth) {
  if (!(l > 0.0f) || !std::isfinite(l))
    throw invalid_argument("particle length must be finite and positive");
  if (!(max_optical_depth > 0.0f) || !std::isfinite(max_optical_depth))
    throw invalid_argument("max optical depth must be finite and positive");
  if (!(alpha > 0.0f)) return 0.0f;
  // alpha -> 1 would make -ln(1 - alpha) infinite: cap the optical depth.
  const double tau = alpha >= 1.0f
                         ? double(max_optical_depth)
                         : std::min(-std::log1p(-double(alpha)), double(max_optical_depth));
  return float(tau / (double(l) * l));
}

namespace {

struct Faces {
  std::vector<double> prefix;  // prefix[f + 1] = expected particles on faces 0..f
  float length = 1.0f;
};

float face_opacity(const PolygonObject& s, std::size_t f) {
  switch (s.opacity_binding) {
    case ColorBinding::Object:
      return s.opacity;
    case ColorBinding::Primitive:
      return s.opacities[f];
    case ColorBinding::Vertex: {
      const glm::uvec3 t = s.triangles[f];
      return (s.opacities[t.x] + s.opacities[t.y] + s.opacities[t.z]) / 3.0f;
    }
  }
  return s.opacity;
}

Faces weigh_faces(const PolygonObject& s, const Camera& camera, const SurfaceParticleParams& p) {
  if (auto e = s.validate()) throw *e;
  if (p.repetitions == 0 || p.repetitions > 65536)
    throw invalid_argument("repetitions must be in [1, 65536]");
  Faces out;
  const Bounds local = s.bounds().transformed(glm::inverse(s.xform));
  out.length = particle_length(local, s.xform, camera, p.subpixel_level);
  const std::size_t n = s.triangle_count();
  out.prefix.assign(n + 1, 0.0);
  for (std::size_t f = 0; f < n; ++f) {
    const glm::uvec3 t = s.triangles[f];
    const glm::vec3 a = s.positions[t.x], b = s.positions[t.y], c = s.positions[t.z];
    const double area = 0.5 * double(glm::length(glm::cross(b - a, c - a)));
    const double rho =
        surface_particle_density(face_opacity(s, f), out.length, p.max_optical_depth);
    out.prefix[f + 1] = out.prefix[f] + (std::isfinite(area) ? area * rho : 0.0);
  }
  return out;
}

}  // namespace

double SurfaceParticleSampling::expected_count(const PolygonObject& s, const Camera& camera) const {
  return weigh_faces(s, camera, params_).prefix.back();
}

PointObject SurfaceParticleSampling::exec(const PolygonObject& s, const Camera& camera) const {
  const Faces faces = weigh_faces(s, camera, params_);
  const double total = faces.prefix.back();
  const std::uint32_t sets = params_.repetitions;
  Array<std::uint64_t> offsets(std::size_t(sets) + 1);
  std::vector<std::uint64_t> prefix(sets);
  std::uint64_t n = 0;
  for (std::uint32_t k = 0; k < sets; ++k) {
    prefix[k] = detail::set_prefix(params_.seed, k, params_.object);
    offsets[k] = n;
    const std::uint64_t count = detail::stochastic_round(
        total, to_unit_float(hash_combine(hash_combine(prefix[k], ~0ull), 0)));
    if (count > params_.max_particles)
      throw invalid_argument("surface particle set would hold " + std::to_string(count) +
                             " particles, above max_particles");
    n += count;
  }
  offsets[sets] = n;

  PointObject out;
  out.positions = Array<glm::vec3>(n);
  out.colors = Array<glm::u8vec3>(n);
  if (params_.shading) out.packed_normals = Array<std::uint32_t>(n);
  out.set_offsets = offsets;
  out.xform = s.xform;
  out.size = faces.length;
  if (n == 0) return out;

  const double* pre = faces.prefix.data();
  const std::size_t nf = s.triangle_count();
  parallel_for(n, 1 << 14, params_.threading, [&](std::size_t b, std::size_t e) {
    // The set of the first particle, advanced as the chunk crosses set ends.
    std::uint32_t k =
        std::uint32_t(std::upper_bound(offsets.begin(), offsets.end(), b) - offsets.begin()) - 1;
    for (std::size_t i = b; i < e; ++i) {
      while (i >= offsets[k + 1]) ++k;
      const std::uint64_t j = i - offsets[k];
      const std::uint64_t h = hash_combine(prefix[k], j);
      const double target = to_unit_double(hash_combine(h, 0)) * pre[nf];
      std::size_t f = std::size_t(std::upper_bound(pre + 1, pre + nf + 1, target) - (pre + 1));
      f = std::min(f, nf - 1);
      while (f > 0 && !(pre[f + 1] > pre[f])) --f;  // never a face of zero weight
      const float sr = std::sqrt(to_unit_float(hash_combine(h, 1)));
      const float r = to_unit_float(hash_combine(h, 2));
      const glm::vec3 w(1.0f - sr, sr * (1.0f - r), sr * r);
      const glm::uvec3 t = s.triangles[f];
      const glm::vec3 a = s.positions[t.x], bb = s.positions[t.y], c = s.positions[t.z];
      out.positions[i] = w.x * a + w.y * bb + w.z * c;
      glm::u8vec3 col = s.color;
      if (s.color_binding == ColorBinding::Primitive) {
        col = s.colors[f];
      } else if (s.color_binding == ColorBinding::Vertex) {
        const glm::vec3 cf = w.x * glm::vec3(s.colors[t.x]) + w.y * glm::vec3(s.colors[t.y]) +
                             w.z * glm::vec3(s.colors[t.z]);
        col = glm::u8vec3(glm::clamp(glm::round(cf), 0.0f, 255.0f));
      }
      out.colors[i] = col;
      if (params_.shading) {
        glm::vec3 nrm = glm::cross(bb - a, c - a);
        if (s.normal_binding == NormalBinding::Face) nrm = s.normals[f];
        if (s.normal_binding == NormalBinding::Vertex)
          nrm = w.x * s.normals[t.x] + w.y * s.normals[t.y] + w.z * s.normals[t.z];
        out.packed_normals[i] = pack_normal(nrm);
      }
    }
  });
  return out;
}

}  // namespace tsubu
