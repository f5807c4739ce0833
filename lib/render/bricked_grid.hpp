// A copy of a grid's values in bricks, for locality: bricks of 8³ cells, each
// stored with its 9³ nodes (one node of overlap with the next brick), so the 8
// corners of any cell lie in one 2916-byte block (for floats) instead of four
// cache lines 64 KB to 256 KB apart in a 256³ volume. A ray crossing a brick
// then touches a few consecutive lines and one or two pages, where the x-major
// layout touches new lines and new pages at every step along y or z (the
// bound measured by BM_TrilinearFetch, docs/structured_volumes.md).
//
// Same values, same fractions and the same arithmetic as GridSampler::value, so
// a bricked sample is bit-identical to the x-major one. Nodes past the grid's
// last node (the padding of the last brick, and the +1 corner of a single-node
// axis) repeat the last node, which is what GridSampler reads there (its +1
// offset is 0 on a single-node axis). Internal to the library.
#pragma once

#include <algorithm>
#include <cstddef>
#include <memory>
#include <vector>

#include "render/volume_sampler.hpp"
#include "tsubu/core/parallel.hpp"

namespace tsubu::detail {

inline constexpr int kBrickShift = 3;
inline constexpr int kBrickCells = 1 << kBrickShift;  // cells per brick edge
inline constexpr int kBrickNodes = kBrickCells + 1;   // nodes per brick edge
inline constexpr int kBrickSize = kBrickNodes * kBrickNodes * kBrickNodes;

template <class T>
struct BrickedValues {
  glm::ivec3 bricks{0};   // per axis
  std::vector<T> values;  // brick after brick (x fastest), each 9³ nodes x fastest
};

// Bricks per axis for `dims` nodes: enough to hold every cell (at least one).
inline glm::ivec3 brick_counts(glm::ivec3 dims) {
  glm::ivec3 b;
  for (int a = 0; a < 3; ++a) b[a] = std::max(dims[a] - 2, 0) / kBrickCells + 1;
  return b;
}

template <class T>
std::shared_ptr<const BrickedValues<T>> build_bricked(const T* src, glm::ivec3 dims,
                                                      const Threading& threading) {
  auto out = std::make_shared<BrickedValues<T>>();
  out->bricks = brick_counts(dims);
  const glm::ivec3 b = out->bricks;
  out->values.resize(std::size_t(b.x) * b.y * b.z * kBrickSize);
  const std::ptrdiff_t sy = dims.x, sz = std::ptrdiff_t(dims.x) * dims.y;
  // One brick slab (fixed z brick, all y and x) per task.
  parallel_for(std::size_t(b.z) * b.y, 1, threading, [&](std::size_t r0, std::size_t r1) {
    for (std::size_t row = r0; row < r1; ++row) {
      const int bz = int(row / std::size_t(b.y)), by = int(row % std::size_t(b.y));
      for (int bx = 0; bx < b.x; ++bx) {
        T* dst = out->values.data() + ((std::size_t(bz) * b.y + by) * b.x + bx) * kBrickSize;
        for (int lz = 0; lz < kBrickNodes; ++lz) {
          const int z = std::min(bz * kBrickCells + lz, dims.z - 1);
          for (int ly = 0; ly < kBrickNodes; ++ly) {
            const int y = std::min(by * kBrickCells + ly, dims.y - 1);
            const T* line = src + y * sy + z * sz;
            for (int lx = 0; lx < kBrickNodes; ++lx)
              *dst++ = line[std::min(bx * kBrickCells + lx, dims.x - 1)];
          }
        }
      }
    }
  });
  return out;
}

// Trilinear reconstruction from the bricked copy: GridSampler::value's sum.
template <class T>
struct BrickedSampler {
  const T* values = nullptr;
  int bricks_x = 0, bricks_xy = 0;

  BrickedSampler() = default;
  explicit BrickedSampler(const BrickedValues<T>& b)
      : values(b.values.data()), bricks_x(b.bricks.x), bricks_xy(b.bricks.x * b.bricks.y) {}

  TSUBU_HOT_INLINE float value(const GridCell& c) const {
    constexpr int m = kBrickCells - 1, n = kBrickNodes, nn = kBrickNodes * kBrickNodes;
    const std::size_t brick =
        std::size_t((c.i.z >> kBrickShift) * bricks_xy + (c.i.y >> kBrickShift) * bricks_x +
                    (c.i.x >> kBrickShift));
    const T* v = values + brick * kBrickSize + ((c.i.x & m) + (c.i.y & m) * n + (c.i.z & m) * nn);
    const float v000 = float(v[0]), v100 = float(v[1]);
    const float v010 = float(v[n]), v110 = float(v[1 + n]);
    const float v001 = float(v[nn]), v101 = float(v[1 + nn]);
    const float v011 = float(v[n + nn]), v111 = float(v[1 + n + nn]);
    const float x00 = v000 + c.f.x * (v100 - v000), x10 = v010 + c.f.x * (v110 - v010);
    const float x01 = v001 + c.f.x * (v101 - v001), x11 = v011 + c.f.x * (v111 - v011);
    const float y0 = x00 + c.f.y * (x10 - x00), y1 = x01 + c.f.y * (x11 - x01);
    return y0 + c.f.z * (y1 - y0);
  }
};

}  // namespace tsubu::detail
