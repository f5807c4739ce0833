// The uniform sampler's particles of one set in the axis-aligned cells of a
// uniform grid, a block at a time: the fill loop gathers each particle's key
// and its cell's corner values into a UniformBlock, and sample_uniform_block
// makes their positions and values eight at a time (the keys' hashes in
// 64-bit lanes, the rest in float lanes), with the bits of the cell-by-cell
// definition (AxisAlignedCells::sample of CellRandom::draw3). One particle's
// chain of two hashes, a position and a trilinear value was ~260 instructions
// per particle cell by cell (docs/particles.md). AVX2 at run time, else the
// same lanes in SSE2. Internal to the library.
#pragma once

#include <cstddef>
#include <cstdint>

#include <glm/vec3.hpp>

#include "mapper/cell_random.hpp"
#include "mapper/hash_lanes.hpp"

namespace tsubu::detail {

// Trilinear interpolation of corner values u[i + 2j + 4k] at (x, y, z),
// along x, then y, then z, with the partial results the gradient reuses. F is
// float or a vector of floats: the same operations in the same order, so the
// same bits per lane.
template <class F>
struct Trilinear {
  F u00, u10, u01, u11, u0, u1, u;
};
template <class F>
[[gnu::always_inline]] inline Trilinear<F> trilinear(const F* u, F x, F y, F z) {
  Trilinear<F> t;
  t.u00 = u[0] + x * (u[1] - u[0]);
  t.u10 = u[2] + x * (u[3] - u[2]);
  t.u01 = u[4] + x * (u[5] - u[4]);
  t.u11 = u[6] + x * (u[7] - u[6]);
  t.u0 = t.u00 + y * (t.u10 - t.u00);
  t.u1 = t.u01 + y * (t.u11 - t.u01);
  t.u = t.u0 + z * (t.u1 - t.u0);
  return t;
}

// Particle q of a block: draw draw[q] of cell cell[q] (CellRandom's keys for
// prefix), in the box p0[.][q] + [0, size), with corner values u[.][q].
struct UniformBlock {
  static constexpr std::size_t kSize = 256;  // a multiple of 8
  std::uint64_t prefix = 0;
  glm::vec3 size{0.0f};
  std::size_t n = 0;
  alignas(32) std::uint64_t cell[kSize];
  alignas(32) std::uint64_t draw[kSize];
  alignas(32) float p0[3][kSize];
  alignas(32) float u[8][kSize];
};

// Particle q's position and value, the definition the lanes reproduce.
[[gnu::always_inline]] inline void sample_uniform_one(const UniformBlock& b, std::size_t q,
                                                      glm::vec3* pos, float* value) {
  const glm::vec3 r = CellRandom(b.prefix, b.cell[q]).draw3(std::uint32_t(b.draw[q]));
  pos[q] = glm::vec3(b.p0[0][q], b.p0[1][q], b.p0[2][q]) + r * b.size;
  const float u[8] = {b.u[0][q], b.u[1][q], b.u[2][q], b.u[3][q],
                      b.u[4][q], b.u[5][q], b.u[6][q], b.u[7][q]};
  value[q] = trilinear(u, r.x, r.y, r.z).u;
}

// pos[q] and value[q] for q < b.n. Scalar: sample_uniform_one per particle.
void sample_uniform_block(const UniformBlock& b, glm::vec3* pos, float* value, LaneIsa isa);

}  // namespace tsubu::detail
