// Cell-by-cell particle generation: volume + transfer function + camera ->
// PointObject, as KVS's CellByCellUniformSampling, CellByCellMetropolisSampling,
// CellByCellRejectionSampling and CellByCellLayeredSampling (docs/particles.md).
//
// Every cell gets N particles per set, N = rho_mean * V rounded stochastically
// (floor, plus one with the probability of the fraction), rho from
// particle_density.hpp and rho_mean the mean of the cell's node densities
// (exact for a density linear in the cell; the layered sampler integrates
// rho exactly over a tetrahedron instead). Where the particles go:
//   Uniform     uniform in the cell (in physical space);
//   Rejection   proportional to rho(x) inside the cell (exact, by rejection);
//   Metropolis  a density-following chain inside the cell that keeps the
//               accepted moves (KVS's variant: no repeated particles);
//   Layered     tetrahedra only: the value is linear in a tetrahedron, so the
//               value of a uniform point has a known distribution (a quadratic
//               B-spline whose knots are the node values); the count integrates
//               rho against it exactly and each particle lies on the
//               iso-surface slice of a value drawn from rho times it.
//
// The output holds exactly the particles generated, set k being the points
// [set_offsets[k], set_offsets[k+1]), within a set in cell order. It is
// identical for any thread count: every random number is a hash of
// RandomKey{seed, pass = set, pixel = 0, object, primitive = cell,
// dimension = n}, n = 1, 2, ... counting the draws of the cell (a position's
// three coordinates are the three 21-bit fields of one draw); the count's
// number is the top 24 bits of the same key's hash without its dimension.
// Positions are in the volume's object space, xform copied; colours come from
// the transfer function at each particle's value; packed normals (the unit
// gradient, pointing down the gradient) only when `shading` is set; `size` is
// the particle length l, the object-space diameter ParticleBasedRenderer draws.
#pragma once

#include <cstdint>

#include "tsubu/core/parallel.hpp"
#include "tsubu/object/point_object.hpp"
#include "tsubu/object/structured_volume_object.hpp"
#include "tsubu/object/unstructured_volume_object.hpp"
#include "tsubu/render/camera.hpp"
#include "tsubu/render/transfer_function.hpp"

namespace tsubu {

enum class ParticleSampler : std::uint8_t { Uniform, Metropolis, Rejection, Layered };

struct ParticleSamplingParams {
  float step = 0.5f;              // dt: the ray-casting step the particles reproduce (object units)
  std::uint32_t repetitions = 1;  // R independent particle sets, one per ensemble pass
  float subpixel_level = 1.0f;    // L: particles of one sub-pixel, L^2 times as many
  std::uint64_t seed = 0;
  std::uint32_t object = 0;  // the RandomKey object field: different volumes, different streams
  bool shading = false;      // write packed normals from the gradient
  // Write colour (RGB565) and normal (8+8-bit octahedral) packed into one
  // 32-bit word per particle (PointObject::packed_color_normals) instead of
  // `colors` and `packed_normals`: 16 bytes per particle, shaded or not.
  bool compact = false;
  // Proposals per particle before Rejection/Metropolis (and Uniform on a curved
  // cell) give up and keep the last one: bounds the work of a cell whose
  // density has a narrow peak, at a bias that docs/particles.md measures.
  int max_trials = 64;
  // Particles per set above which exec throws instead of allocating.
  std::uint64_t max_particles = std::uint64_t(1) << 31;
  Threading threading;
};

// The sampler as a function: the four classes below call it.
PointObject cell_by_cell_sampling(ParticleSampler sampler, const StructuredVolumeObject& volume,
                                  const TransferFunction& tf, const Camera& camera,
                                  const ParticleSamplingParams& params);
PointObject cell_by_cell_sampling(ParticleSampler sampler, const UnstructuredVolumeObject& volume,
                                  const TransferFunction& tf, const Camera& camera,
                                  const ParticleSamplingParams& params);

// The expected particle count of one set (sum over cells of rho_mean V): what
// the stochastic rounding preserves on average.
double expected_particle_count(const StructuredVolumeObject& volume, const TransferFunction& tf,
                               const Camera& camera, const ParticleSamplingParams& params);
// The same for an unstructured volume (the layered sampler's count integrates
// rho exactly over each tetrahedron, the others average the node densities).
double expected_particle_count(ParticleSampler sampler, const UnstructuredVolumeObject& volume,
                               const TransferFunction& tf, const Camera& camera,
                               const ParticleSamplingParams& params);

template <ParticleSampler S>
class CellByCellSampling {
 public:
  using Params = ParticleSamplingParams;
  CellByCellSampling() = default;
  explicit CellByCellSampling(Params p) : params_(p) {}
  const Params& params() const { return params_; }

  PointObject exec(const StructuredVolumeObject& v, const TransferFunction& tf,
                   const Camera& camera) const {
    return cell_by_cell_sampling(S, v, tf, camera, params_);
  }
  PointObject exec(const UnstructuredVolumeObject& v, const TransferFunction& tf,
                   const Camera& camera) const {
    return cell_by_cell_sampling(S, v, tf, camera, params_);
  }

 private:
  Params params_;
};

using CellByCellUniformSampling = CellByCellSampling<ParticleSampler::Uniform>;
using CellByCellMetropolisSampling = CellByCellSampling<ParticleSampler::Metropolis>;
using CellByCellRejectionSampling = CellByCellSampling<ParticleSampler::Rejection>;
// Tetrahedra only (throws Unsupported for other cells and structured volumes).
using CellByCellLayeredSampling = CellByCellSampling<ParticleSampler::Layered>;

}  // namespace tsubu
