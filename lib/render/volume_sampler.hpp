// Trilinear reconstruction on a structured grid, and the maps from object space
// to the grid's index space (uniform and rectilinear). Internal to the library:
// the ray integrator (volume_ray_integrator.hpp) is templated on both, so the
// inner loop has no virtual call and no per-sample type switch.
//
// Index space: node (i, j, k) sits at (i, j, k); the grid box is [0, n-1] per
// axis. An axis with a single node is given a thickness of one voxel centred on
// the node (index [-0.5, 0.5]), and values are constant along it, so that a
// 1x1xN volume is a visible column rather than a box of zero volume.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

#include "tsubu/core/math.hpp"

// The per-sample helpers must inline into the march loop; GCC's heuristics
// left some out of line (VolumeClassifier::color, slab_exit), a call per sample.
#define TSUBU_HOT_INLINE [[gnu::always_inline]] inline

namespace tsubu::detail {

// Where a point falls in the grid: the cell's first node and the fractions.
struct GridCell {
  glm::ivec3 i;
  glm::vec3 f;
};

template <class T>
struct GridSampler {
  const T* values = nullptr;
  glm::ivec3 dims{0};
  std::ptrdiff_t stride_y = 0, stride_z = 0;
  // Offset from a cell's first node to its +1 neighbour per axis: 0 on an axis
  // with one node, so both "corners" are the same node there.
  std::ptrdiff_t ox = 0, oy = 0, oz = 0;
  glm::vec3 hi{0.0f};      // n - 1 per axis: the clamp for positions
  glm::ivec3 cell_max{0};  // max(n - 2, 0): the last cell's first node

  GridSampler() = default;
  GridSampler(const T* v, glm::ivec3 n) : GridSampler(v, n, n.x, std::ptrdiff_t(n.x) * n.y) {}
  // Rows `sy` and slices `sz` nodes apart (at least n.x and sy n.y).
  GridSampler(const T* v, glm::ivec3 n, std::ptrdiff_t sy, std::ptrdiff_t sz) : values(v), dims(n) {
    stride_y = sy;
    stride_z = sz;
    ox = n.x > 1 ? 1 : 0;
    oy = n.y > 1 ? stride_y : 0;
    oz = n.z > 1 ? stride_z : 0;
    hi = glm::vec3(n - 1);
    cell_max = glm::max(n - 2, glm::ivec3(0));
  }

  // Positions outside the box (rounding at its faces, the half-voxel shell of
  // a single-node axis) clamp to it: the box's value extends to its surface.
  // Scalar per axis on purpose: glm's component-wise min/max on ivec3 were left
  // as out-of-line calls in the big packet loop.
  TSUBU_HOT_INLINE GridCell locate(glm::vec3 p) const {
    GridCell c;
    for (int a = 0; a < 3; ++a) {
      const float x = std::min(std::max(p[a], 0.0f), hi[a]);
      const int i = std::min(int(x), cell_max[a]);
      c.i[a] = i;
      c.f[a] = x - float(i);
    }
    return c;
  }

  float node(std::ptrdiff_t at) const { return static_cast<float>(values[at]); }

  TSUBU_HOT_INLINE float value(const GridCell& c) const {
    const T* v = values + (c.i.x + c.i.y * stride_y + c.i.z * stride_z);
    const float v000 = float(v[0]), v100 = float(v[ox]);
    const float v010 = float(v[oy]), v110 = float(v[ox + oy]);
    const float v001 = float(v[oz]), v101 = float(v[ox + oz]);
    const float v011 = float(v[oy + oz]), v111 = float(v[ox + oy + oz]);
    const float x00 = v000 + c.f.x * (v100 - v000), x10 = v010 + c.f.x * (v110 - v010);
    const float x01 = v001 + c.f.x * (v101 - v001), x11 = v011 + c.f.x * (v111 - v011);
    const float y0 = x00 + c.f.y * (x10 - x00), y1 = x01 + c.f.y * (x11 - x01);
    return y0 + c.f.z * (y1 - y0);
  }

  TSUBU_HOT_INLINE float sample(glm::vec3 p) const { return value(locate(p)); }

  // The gradient in index units by central differences of the interpolated
  // field one voxel either side; where a side leaves the box the difference is
  // one-sided (taken over the part inside), never against a zero outside.
  TSUBU_HOT_INLINE glm::vec3 gradient(glm::vec3 p) const {
    for (int a = 0; a < 3; ++a) p[a] = std::min(std::max(p[a], 0.0f), hi[a]);
    glm::vec3 g(0.0f);
    for (int a = 0; a < 3; ++a) {
      glm::vec3 lo = p, up = p;
      lo[a] = std::max(p[a] - 1.0f, 0.0f);
      up[a] = std::min(p[a] + 1.0f, hi[a]);
      const float h = up[a] - lo[a];
      // A single-node axis has no extent: its derivative is 0.
      if (h > 0.0f) g[a] = (sample(up) - sample(lo)) / h;
    }
    return g;
  }
};

// (GridSampler continued) The same gradient from the sample's cell when the
// cell is at least one cell from every face (then p ± 1 stays inside the box
// and lands in the neighbouring cell with the same fractions): the six
// interpolations reuse the cell's fractions and differ only by a node offset,
// instead of six locates. Equal to gradient(p) up to the rounding of p ± 1
// (docs/structured_volumes.md); anywhere else it is gradient(p).
template <class T>
TSUBU_HOT_INLINE glm::vec3 cell_gradient(const GridSampler<T>& g, const GridCell& c,
                                         const glm::vec3& p) {
  const bool inside = c.i.x >= 1 && c.i.y >= 1 && c.i.z >= 1 && c.i.x + 3 <= g.dims.x &&
                      c.i.y + 3 <= g.dims.y && c.i.z + 3 <= g.dims.z;
  if (!inside) return g.gradient(p);
  const std::ptrdiff_t base = c.i.x + c.i.y * g.stride_y + c.i.z * g.stride_z;
  const auto at = [&](std::ptrdiff_t off) {
    const T* v = g.values + (base + off);
    const std::ptrdiff_t ox = 1, oy = g.stride_y, oz = g.stride_z;
    const float v000 = float(v[0]), v100 = float(v[ox]);
    const float v010 = float(v[oy]), v110 = float(v[ox + oy]);
    const float v001 = float(v[oz]), v101 = float(v[ox + oz]);
    const float v011 = float(v[oy + oz]), v111 = float(v[ox + oy + oz]);
    const float x00 = v000 + c.f.x * (v100 - v000), x10 = v010 + c.f.x * (v110 - v010);
    const float x01 = v001 + c.f.x * (v101 - v001), x11 = v011 + c.f.x * (v111 - v011);
    const float y0 = x00 + c.f.y * (x10 - x00), y1 = x01 + c.f.y * (x11 - x01);
    return y0 + c.f.z * (y1 - y0);
  };
  return glm::vec3((at(1) - at(-1)) * 0.5f, (at(g.stride_y) - at(-g.stride_y)) * 0.5f,
                   (at(g.stride_z) - at(-g.stride_z)) * 0.5f);
}

// The grid box in index space (see the file comment for single-node axes).
inline Bounds index_box(glm::ivec3 dims) {
  Bounds b;
  for (int a = 0; a < 3; ++a) {
    b.min[a] = dims[a] > 1 ? 0.0f : -0.5f;
    b.max[a] = dims[a] > 1 ? float(dims[a] - 1) : 0.5f;
  }
  return b;
}

// The distance along a ray (origin o, direction d, both in the space of the
// box) at which it leaves the box [lo, hi]; axes flagged in `free` do not bound.
TSUBU_HOT_INLINE float slab_exit(const glm::vec3& o, const glm::vec3& inv_d, const glm::vec3& lo,
                                 const glm::vec3& hi, const glm::bvec3& free) {
  float t = std::numeric_limits<float>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (free[a] || !std::isfinite(inv_d[a])) continue;
    const float far = ((inv_d[a] > 0.0f ? hi[a] : lo[a]) - o[a]) * inv_d[a];
    t = std::min(t, far);
  }
  return t;
}

// Uniform grid: index = (object - origin) / spacing, an affine map, so a ray's
// index position is linear in the distance along it.
struct UniformMap {
  glm::vec3 origin{0.0f}, inv_spacing{1.0f};
  glm::ivec3 dims{1};

  struct Ray {
    glm::vec3 o, d, inv_d;  // index space; d per unit object distance
    glm::ivec3 dims;
    TSUBU_HOT_INLINE glm::vec3 index_at(float s) const { return o + s * d; }
    // Where the ray leaves the index box [lo, hi] (node indices).
    float exit(const glm::ivec3& lo, const glm::ivec3& hi) const {
      return slab_exit(o, inv_d, glm::vec3(lo), glm::vec3(hi),
                       glm::lessThanEqual(dims, glm::ivec3(1)));
    }
  };
  Ray start(const glm::vec3& o_obj, const glm::vec3& d_obj) const {
    Ray r;
    r.o = (o_obj - origin) * inv_spacing;
    r.d = d_obj * inv_spacing;
    r.inv_d = 1.0f / r.d;
    r.dims = dims;
    return r;
  }
  // Index units per object unit along each axis at a cell (for gradients).
  glm::vec3 inv_width(const glm::ivec3&) const { return inv_spacing; }
};

// Rectilinear grid: per axis a strictly increasing coordinate array; index is
// piecewise affine per axis. Along a ray each axis coordinate is monotone, so a
// cursor per axis walks forward (amortised O(1) per sample).
struct RectilinearMap {
  const float* coords[3] = {nullptr, nullptr, nullptr};
  glm::ivec3 dims{1};
  float half_voxel = 0.5f;  // object half-thickness of a single-node axis

  struct Ray {
    glm::vec3 o, d, inv_d;  // object space
    const float* c[3];
    glm::ivec3 n;
    glm::ivec3 cur;
    glm::vec3 index_at(float s) {
      const glm::vec3 p = o + s * d;
      glm::vec3 idx(0.0f);
      for (int a = 0; a < 3; ++a) {
        if (n[a] < 2) continue;
        const float* ca = c[a];
        int i = cur[a];
        while (i > 0 && p[a] < ca[i]) --i;
        while (i < n[a] - 2 && p[a] >= ca[i + 1]) ++i;
        cur[a] = i;
        idx[a] = float(i) + (p[a] - ca[i]) / (ca[i + 1] - ca[i]);
      }
      return idx;
    }
    float exit(const glm::ivec3& lo, const glm::ivec3& hi) const {
      glm::vec3 l, h;
      for (int a = 0; a < 3; ++a) {
        l[a] = c[a][lo[a]];
        h[a] = c[a][hi[a]];
      }
      return slab_exit(o, inv_d, l, h, glm::lessThanEqual(n, glm::ivec3(1)));
    }
  };
  Ray start(const glm::vec3& o_obj, const glm::vec3& d_obj) const {
    Ray r;
    r.o = o_obj;
    r.d = d_obj;
    r.inv_d = 1.0f / d_obj;
    r.n = dims;
    for (int a = 0; a < 3; ++a) {
      r.c[a] = coords[a];
      // Start the cursor by bisection at the ray origin's coordinate.
      const float* first = coords[a];
      const float* last = coords[a] + dims[a];
      const int i = int(std::upper_bound(first, last, o_obj[a]) - first) - 1;
      r.cur[a] = std::clamp(i, 0, std::max(dims[a] - 2, 0));
    }
    return r;
  }
  glm::vec3 inv_width(const glm::ivec3& cell) const {
    glm::vec3 w(0.0f);
    for (int a = 0; a < 3; ++a)
      if (dims[a] > 1) w[a] = 1.0f / (coords[a][cell[a] + 1] - coords[a][cell[a]]);
    return w;
  }
};

}  // namespace tsubu::detail
