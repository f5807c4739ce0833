#include "mapper/uniform_block.hpp"

#include <cstring>

#include "core/lanes8.hpp"

namespace tsubu::detail {

namespace {

#pragma GCC diagnostic ignored "-Wpsabi"

// The low 32 bits of four lanes of a and four of b, in order (each field
// below is under 2^21).
TSUBU_LANES_INLINE V8i low_words(V4u a, V4u b) {
  V8u wa, wb;
  std::memcpy(&wa, &a, sizeof wa);
  std::memcpy(&wb, &b, sizeof wb);
  return V8i(__builtin_shufflevector(wa, wb, 0, 2, 4, 6, 8, 10, 12, 14));
}

// Four particles' positions, x, y and z lanes, stored as 12-byte vec3s.
TSUBU_LANES_INLINE void store_xyz(float* out, V4f x, V4f y, V4f z) {
  const V4f xy_lo = __builtin_shufflevector(x, y, 0, 4, 1, 5);   // x0 y0 x1 y1
  const V4f xy_hi = __builtin_shufflevector(x, y, 2, 6, 3, 7);   // x2 y2 x3 y3
  const V4f a = __builtin_shufflevector(xy_lo, z, 0, 1, 4, 2);   // x0 y0 z0 x1
  const V4f yz = __builtin_shufflevector(xy_lo, z, 3, 5, 3, 5);  // y1 z1 . .
  const V4f b = __builtin_shufflevector(yz, xy_hi, 0, 1, 4, 5);  // y1 z1 x2 y2
  const V4f c = __builtin_shufflevector(z, xy_hi, 2, 6, 7, 3);   // z2 x3 y3 z3
  std::memcpy(out, &a, sizeof a);
  std::memcpy(out + 4, &b, sizeof b);
  std::memcpy(out + 8, &c, sizeof c);
}

// Eight particles from q on.
TSUBU_LANES_INLINE void sample_lanes(const UniformBlock& b, std::size_t q, glm::vec3* pos,
                                     float* value) {
  // CellRandom(prefix, cell): hash_combine(prefix, cell) = mix64(prefix ^
  // (cell + k)), k fixed by the prefix; draw3(d) hashes it with d.
  const std::uint64_t k = 0x9e3779b97f4a7c15ULL + (b.prefix << 6) + (b.prefix >> 2);
  const V4u pre = splat_u(b.prefix), kk = splat_u(k);
  const V4u h0 = combine_lanes(mix_lanes(pre ^ (load_u(b.cell + q) + kk)), load_u(b.draw + q));
  const V4u h1 =
      combine_lanes(mix_lanes(pre ^ (load_u(b.cell + q + 4) + kk)), load_u(b.draw + q + 4));
  // draw3's bits 63-43, 42-22 and 21-1, exact in int32 and in float.
  const V4u m21 = splat_u(0x1fffff);
  const V8f unit = splat_of(CellRandom::kUnit21);
  const V8f rx = __builtin_convertvector(low_words(h0 >> 43, h1 >> 43), V8f) * unit;
  const V8f ry = __builtin_convertvector(low_words((h0 >> 22) & m21, (h1 >> 22) & m21), V8f) * unit;
  const V8f rz = __builtin_convertvector(low_words((h0 >> 1) & m21, (h1 >> 1) & m21), V8f) * unit;
  // p0 + r * size, as sample_uniform_one.
  const V8f x = load_lanes(b.p0[0] + q) + rx * splat_of(b.size.x);
  const V8f y = load_lanes(b.p0[1] + q) + ry * splat_of(b.size.y);
  const V8f z = load_lanes(b.p0[2] + q) + rz * splat_of(b.size.z);
  float* out = &pos[q].x;
  store_xyz(out, __builtin_shufflevector(x, x, 0, 1, 2, 3),
            __builtin_shufflevector(y, y, 0, 1, 2, 3), __builtin_shufflevector(z, z, 0, 1, 2, 3));
  store_xyz(out + 12, __builtin_shufflevector(x, x, 4, 5, 6, 7),
            __builtin_shufflevector(y, y, 4, 5, 6, 7), __builtin_shufflevector(z, z, 4, 5, 6, 7));
  V8f u[8];
  for (int c = 0; c < 8; ++c) u[c] = load_lanes(b.u[c] + q);
  const V8f v = trilinear(u, rx, ry, rz).u;
  std::memcpy(value + q, &v, sizeof v);
}

TSUBU_LANES_INLINE void sample_block(const UniformBlock& b, glm::vec3* pos, float* value) {
  std::size_t q = 0;
  for (; q + 8 <= b.n; q += 8) sample_lanes(b, q, pos, value);
  for (; q < b.n; ++q) sample_uniform_one(b, q, pos, value);
}

void sample_block_lanes(const UniformBlock& b, glm::vec3* pos, float* value) {
  sample_block(b, pos, value);
}

__attribute__((target("avx2"))) void sample_block_avx2(const UniformBlock& b, glm::vec3* pos,
                                                       float* value) {
  sample_block(b, pos, value);
}

}  // namespace

void sample_uniform_block(const UniformBlock& b, glm::vec3* pos, float* value, LaneIsa isa) {
  switch (isa) {
    case LaneIsa::Scalar:
      for (std::size_t q = 0; q < b.n; ++q) sample_uniform_one(b, q, pos, value);
      return;
    case LaneIsa::Lanes:
      sample_block_lanes(b, pos, value);
      return;
    case LaneIsa::Avx2:
      sample_block_avx2(b, pos, value);
      return;
  }
}

}  // namespace tsubu::detail
