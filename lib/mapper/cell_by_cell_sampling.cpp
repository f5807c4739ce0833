#include "tsubu/mapper/cell_by_cell_sampling.hpp"

#include <type_traits>

#include "mapper/cell_by_cell_kernel.hpp"
#include "mapper/structured_cells.hpp"
#include "mapper/unstructured_cells.hpp"

namespace tsubu {

namespace {

void check_params(const ParticleSamplingParams& p) {
  if (!(p.step > 0.0f) || !std::isfinite(p.step))
    throw invalid_argument("particle sampling step must be finite and positive");
  if (p.repetitions == 0 || p.repetitions > 65536)
    throw invalid_argument("repetitions must be in [1, 65536]");
  if (p.max_trials < 1) throw invalid_argument("max_trials must be at least 1");
}

// The transfer function's value range: its own when set, else the volume's.
detail::ValueMap value_map(const TransferFunction& tf, ValueRange r) {
  double lo = r.min, hi = r.max;
  if (tf.has_range()) lo = tf.min_value(), hi = tf.max_value();
  detail::ValueMap m;
  const double span = hi - lo;
  m.scale = span > 0.0 ? float(1.0 / span) : 0.0f;
  m.offset = span > 0.0 ? float(-lo / span) : 0.0f;
  return m;
}

struct Prepared {
  float length = 1.0f;
  ParticleDensityTable density;
};

template <class V>
Prepared prepare(const V& volume, const TransferFunction& tf, const Camera& camera,
                 const ParticleSamplingParams& params) {
  check_params(params);
  if (auto e = volume.validate()) throw *e;
  if (auto e = tf.validate()) throw *e;
  // particle_length works in the volume's object space: undo its xform.
  const Bounds local = volume.bounds().transformed(glm::inverse(volume.xform));
  const float l = particle_length(local, volume.xform, camera, params.subpixel_level);
  return {l, ParticleDensityTable(tf, l, params.step)};
}

// Vectors become magnitudes: what a scalar transfer function maps.
Array<float> magnitudes(const ValueArray& values, std::size_t n) {
  Array<float> m(n);
  for (std::size_t i = 0; i < n; ++i) {
    double s = 0.0;
    for (int c = 0; c < 3; ++c) s += values.at(3 * i + c) * values.at(3 * i + c);
    m[i] = float(std::sqrt(s));
  }
  return m;
}

template <class Fn>
auto with_structured_source(const StructuredVolumeObject& v, const TransferFunction& tf,
                            const ParticleDensityTable& rho, const Threading& threading, Fn&& fn) {
  const ValueArray values =
      v.veclen == 3 ? ValueArray(magnitudes(v.values, v.node_count())) : v.values;
  const detail::ValueMap map = value_map(tf, v.range());
  return std::visit(
      [&](const auto& a) {
        using T = typename std::decay_t<decltype(a)>::value_type;
        if (v.grid == GridType::Curvilinear)
          return fn(detail::CurvilinearCells<T>(v, a.data(), map, rho));
        return fn(detail::AxisAlignedCells<T>(v, a.data(), map, rho, threading));
      },
      values.variant());
}

detail::UnstructuredValues normalised_values(const UnstructuredVolumeObject& v,
                                             const TransferFunction& tf) {
  const detail::ValueMap map = value_map(tf, v.range());
  const bool nodes = !v.values.empty();
  const ValueArray& src = nodes ? v.values : v.cell_values;
  if (src.empty()) throw invalid_argument("the unstructured volume has no values to map");
  const std::size_t n = nodes ? v.node_count() : v.cell_count();
  const ValueArray values = v.veclen == 3 ? ValueArray(magnitudes(src, n)) : src;
  detail::UnstructuredValues u;
  std::vector<float>& out = nodes ? u.node_u : u.cell_u;
  out.resize(n);
  for (std::size_t i = 0; i < n; ++i) out[i] = map(float(values.at(i)));
  return u;
}

detail::KernelSettings settings(ParticleSampler s, const Prepared& p, const TransferFunction& tf,
                                const ParticleSamplingParams& params) {
  detail::KernelSettings k;
  k.sampler = s;
  k.density = &p.density;
  k.tf = &tf;
  k.params = params;
  return k;
}

// A transfer function that is transparent everywhere makes no particle.
PointObject empty_sets(std::uint32_t sets) {
  PointObject out;
  out.set_offsets = Array<std::uint64_t>(std::size_t(sets) + 1, 0);
  return out;
}

PointObject finish(PointObject out, const glm::mat4& xform, float length) {
  out.xform = xform;
  out.size = length;
  return out;
}

}  // namespace

PointObject cell_by_cell_sampling(ParticleSampler sampler, const StructuredVolumeObject& volume,
                                  const TransferFunction& tf, const Camera& camera,
                                  const ParticleSamplingParams& params) {
  if (sampler == ParticleSampler::Layered)
    throw Error(ErrorKind::Unsupported,
                "CellByCellLayeredSampling samples tetrahedra; a structured volume needs "
                "uniform, Metropolis or rejection sampling");
  const Prepared p = prepare(volume, tf, camera, params);
  const detail::KernelSettings k = settings(sampler, p, tf, params);
  PointObject out = p.density.all_zero()
                        ? empty_sets(params.repetitions)
                        : with_structured_source(
                              volume, tf, p.density, params.threading,
                              [&](const auto& src) { return detail::run_cell_by_cell(src, k); });
  return finish(std::move(out), volume.xform, p.length);
}

PointObject cell_by_cell_sampling(ParticleSampler sampler, const UnstructuredVolumeObject& volume,
                                  const TransferFunction& tf, const Camera& camera,
                                  const ParticleSamplingParams& params) {
  const Prepared p = prepare(volume, tf, camera, params);
  const detail::KernelSettings k = settings(sampler, p, tf, params);
  const detail::UnstructuredValues u = normalised_values(volume, tf);
  PointObject out;
  if (p.density.all_zero()) {
    out = empty_sets(params.repetitions);
  } else if (volume.cell_type == CellType::Tetrahedra) {
    out = detail::run_cell_by_cell(
        detail::TetrahedronCells(volume, u, p.density, sampler == ParticleSampler::Layered,
                                 params.shading),
        k);
  } else if (sampler == ParticleSampler::Layered) {
    throw Error(ErrorKind::Unsupported,
                "CellByCellLayeredSampling samples linear tetrahedra, not " +
                    std::string(to_string(volume.cell_type)));
  } else {
    out = detail::run_cell_by_cell(detail::IsoparametricCells(volume, u, p.density), k);
  }
  return finish(std::move(out), volume.xform, p.length);
}

double expected_particle_count(const StructuredVolumeObject& volume, const TransferFunction& tf,
                               const Camera& camera, const ParticleSamplingParams& params) {
  const Prepared p = prepare(volume, tf, camera, params);
  if (p.density.all_zero()) return 0.0;
  return with_structured_source(volume, tf, p.density, params.threading, [&](const auto& src) {
    return detail::expected_count(src, params.threading);
  });
}

double expected_particle_count(ParticleSampler sampler, const UnstructuredVolumeObject& volume,
                               const TransferFunction& tf, const Camera& camera,
                               const ParticleSamplingParams& params) {
  const Prepared p = prepare(volume, tf, camera, params);
  if (p.density.all_zero()) return 0.0;
  const detail::UnstructuredValues u = normalised_values(volume, tf);
  if (volume.cell_type == CellType::Tetrahedra)
    return detail::expected_count(
        detail::TetrahedronCells(volume, u, p.density, sampler == ParticleSampler::Layered, false),
        params.threading);
  return detail::expected_count(detail::IsoparametricCells(volume, u, p.density), params.threading);
}

}  // namespace tsubu
