// Cell sources (see cell_by_cell_kernel.hpp) for structured volumes: axis-aligned
// cells of uniform and rectilinear grids (trilinear, exact uniform sampling)
// and the hexahedra of curvilinear grids (isoparametric). Internal.
#pragma once

#include "mapper/iso_cells.hpp"
#include "tsubu/object/structured_volume_object.hpp"

namespace tsubu::detail {

// Maps raw node values to the transfer function's [0, 1] coordinate.
struct ValueMap {
  float scale = 1.0f, offset = 0.0f;
  float operator()(float v) const { return v * scale + offset; }
};

template <class T>
class AxisAlignedCells {
 public:
  struct Cell {
    float u[8];  // corner i + 2j + 4k
    glm::vec3 p0, size;
  };

  AxisAlignedCells(const StructuredVolumeObject& v, const T* values, ValueMap map,
                   const ParticleDensityTable& rho)
      : v_(v),
        values_(values),
        map_(map),
        rho_(rho),
        nx_(v.dims.x),
        ny_(v.dims.y),
        cx_(v.dims.x - 1),
        cy_(v.dims.y - 1),
        cz_(v.dims.z - 1) {}

  std::size_t cell_count() const {
    return v_.dims.x < 2 || v_.dims.y < 2 || v_.dims.z < 2 ? 0 : cx_ * cy_ * cz_;
  }

  bool load(std::size_t c, Cell& cell, CellInfo& info) const {
    const std::size_t i = c % cx_, j = (c / cx_) % cy_, k = c / (cx_ * cy_);
    const std::size_t base = (k * ny_ + j) * nx_ + i, sx = 1, sy = nx_, sz = nx_ * ny_;
    const std::size_t off[8] = {0, sx, sy, sx + sy, sz, sz + sx, sz + sy, sz + sx + sy};
    float lo = 2.0f, hi = -2.0f;
    for (int n = 0; n < 8; ++n) {
      const float u = map_(float(values_[base + off[n]]));
      cell.u[n] = u;
      lo = std::min(lo, u);
      hi = std::max(hi, u);
    }
    info.max_density = rho_.max_over(lo, hi);
    if (!(info.max_density > 0.0f)) return false;
    float sum = 0.0f;
    for (int n = 0; n < 8; ++n) sum += rho_.at(cell.u[n]);
    info.mean_density = 0.125f * sum;
    if (v_.grid == GridType::Uniform) {
      cell.p0 = v_.origin + v_.spacing * glm::vec3(float(i), float(j), float(k));
      cell.size = v_.spacing;
    } else {
      cell.p0 = {v_.coords[0][i], v_.coords[1][j], v_.coords[2][k]};
      cell.size =
          glm::vec3(v_.coords[0][i + 1], v_.coords[1][j + 1], v_.coords[2][k + 1]) - cell.p0;
    }
    info.volume = double(cell.size.x) * cell.size.y * cell.size.z;
    info.affine = true;
    return true;
  }

  PointSample sample(const Cell& c, const glm::vec3& r, bool gradient) const {
    PointSample s;
    s.position = c.p0 + r * c.size;
    const float* u = c.u;
    // Trilinear interpolation along x, then y, then z.
    const float u00 = u[0] + r.x * (u[1] - u[0]), u10 = u[2] + r.x * (u[3] - u[2]);
    const float u01 = u[4] + r.x * (u[5] - u[4]), u11 = u[6] + r.x * (u[7] - u[6]);
    const float u0 = u00 + r.y * (u10 - u00), u1 = u01 + r.y * (u11 - u01);
    s.u = u0 + r.z * (u1 - u0);
    if (gradient) {
      const float gx0 = (u[1] - u[0]) + r.y * ((u[3] - u[2]) - (u[1] - u[0]));
      const float gx1 = (u[5] - u[4]) + r.y * ((u[7] - u[6]) - (u[5] - u[4]));
      s.gradient = glm::vec3(gx0 + r.z * (gx1 - gx0),
                             (u10 - u00) + r.z * ((u11 - u01) - (u10 - u00)), u1 - u0) /
                   c.size;
    }
    return s;
  }

 private:
  const StructuredVolumeObject& v_;
  const T* values_;
  ValueMap map_;
  const ParticleDensityTable& rho_;
  std::size_t nx_, ny_, cx_, cy_, cz_;
};

template <class T>
class CurvilinearCells {
 public:
  using Cell = IsoCell;

  CurvilinearCells(const StructuredVolumeObject& v, const T* values, ValueMap map,
                   const ParticleDensityTable& rho)
      : v_(v), values_(values), map_(map), rho_(rho) {}

  std::size_t cell_count() const {
    const glm::uvec3 d = v_.dims;
    return d.x < 2 || d.y < 2 || d.z < 2 ? 0 : std::size_t(d.x - 1) * (d.y - 1) * (d.z - 1);
  }

  bool load(std::size_t c, Cell& cell, CellInfo& info) const {
    const std::size_t cx = v_.dims.x - 1, cy = v_.dims.y - 1;
    const unsigned i = unsigned(c % cx), j = unsigned((c / cx) % cy), k = unsigned(c / (cx * cy));
    // VTK hexahedron order.
    static constexpr unsigned o[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                         {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
    float lo = 2.0f, hi = -2.0f, sum = 0.0f;
    cell.type = CellType::Hexahedra;
    cell.nodes = 8;
    for (int n = 0; n < 8; ++n) {
      const std::size_t id = v_.index(i + o[n][0], j + o[n][1], k + o[n][2]);
      cell.u[n] = map_(float(values_[id]));
      lo = std::min(lo, cell.u[n]);
      hi = std::max(hi, cell.u[n]);
    }
    info.max_density = rho_.max_over(lo, hi);
    if (!(info.max_density > 0.0f)) return false;
    for (int n = 0; n < 8; ++n) {
      const std::size_t id = v_.index(i + o[n][0], j + o[n][1], k + o[n][2]);
      cell.p[n] = v_.points[id];
      sum += rho_.at(cell.u[n]);
    }
    info.mean_density = sum / 8.0f;
    info.volume = finish_iso_cell(cell);
    info.affine = false;
    return info.volume > 0.0;
  }

  PointSample sample(const Cell& c, const glm::vec3& r, bool gradient) const {
    return iso_sample(c, r, gradient);
  }

 private:
  const StructuredVolumeObject& v_;
  const T* values_;
  ValueMap map_;
  const ParticleDensityTable& rho_;
};

}  // namespace tsubu::detail
