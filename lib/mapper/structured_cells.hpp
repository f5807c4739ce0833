// Cell sources (see cell_by_cell_kernel.hpp) for structured volumes: axis-aligned
// cells of uniform and rectilinear grids (trilinear, exact uniform sampling)
// and the hexahedra of curvilinear grids (isoparametric). Internal.
#pragma once

#include <limits>
#include <type_traits>
#include <vector>

#include "mapper/iso_cells.hpp"
#include "tsubu/object/structured_volume_object.hpp"

namespace tsubu::detail {

// Maps raw node values to the transfer function's [0, 1] coordinate.
struct ValueMap {
  float scale = 1.0f, offset = 0.0f;
  float operator()(float v) const { return v * scale + offset; }
};

// n / d by a multiply (Lemire, Kaser & Kurz, "Faster remainder by direct
// computation", 2019): exact for n, d < 2^32; a plain division otherwise. A
// division per cell index would cost more than the empty-cell test.
class FastDivider {
 public:
  explicit FastDivider(std::size_t d) : d_(std::max<std::size_t>(d, 1)) {
    small_ = d_ < (std::size_t(1) << 32);
    m_ = small_ ? ~std::uint64_t(0) / d_ + 1 : 0;
  }
  std::size_t operator()(std::size_t n) const {
    if (small_ && n < (std::size_t(1) << 32)) {
      __extension__ using U128 = unsigned __int128;
      return std::size_t((U128(m_) * n) >> 64);
    }
    return n / d_;
  }

 private:
  std::size_t d_;
  std::uint64_t m_ = 0;
  bool small_ = true;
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
        cz_(v.dims.z - 1),
        div_x_(cx_),
        div_xy_(cx_ * cy_) {
    if constexpr (kTabulated) {
      const std::size_t n = std::size_t(1) << (8 * sizeof(T));
      u_tab_.resize(n);
      rho_tab_.resize(n);
      first_tab_.resize(n);
      last_tab_.resize(n);
      for (std::size_t r = 0; r < n; ++r) {
        const T raw = T(std::int64_t(r) + std::int64_t(std::numeric_limits<T>::min()));
        u_tab_[r] = map_(float(raw));
        rho_tab_[r] = rho_.at(u_tab_[r]);
        first_tab_[r] = rho_.first_entry(u_tab_[r]);
        last_tab_[r] = rho_.last_entry(u_tab_[r]);
      }
    }
  }

  std::size_t cell_count() const {
    return v_.dims.x < 2 || v_.dims.y < 2 || v_.dims.z < 2 ? 0 : cx_ * cy_ * cz_;
  }

  bool load(std::size_t c, Cell& cell, CellInfo& info) const {
    const std::size_t k = div_xy_(c), r = c - k * cx_ * cy_;
    const std::size_t j = div_x_(r), i = r - j * cx_;
    const std::size_t base = (k * ny_ + j) * nx_ + i, sx = 1, sy = nx_, sz = nx_ * ny_;
    const std::size_t off[8] = {0, sx, sy, sx + sy, sz, sz + sx, sz + sy, sz + sx + sy};
    if constexpr (kTabulated) {
      // Small integer types: table lookups by raw value instead of
      // conversions. A cell whose node densities are all 0 gets no particle
      // (its count is their mean): that test comes first and is all most
      // cells of a real volume need.
      T raw[8];
      float sum = 0.0f;
      for (int n = 0; n < 8; ++n) {
        raw[n] = values_[base + off[n]];
        sum += rho_tab_[slot(raw[n])];
      }
      if (!(sum > 0.0f)) return false;
      info.mean_density = 0.125f * sum;
      T lo = raw[0], hi = raw[0];
      for (int n = 0; n < 8; ++n) {
        lo = std::min(lo, raw[n]);
        hi = std::max(hi, raw[n]);
        cell.u[n] = u_tab_[slot(raw[n])];
      }
      info.max_density = rho_.max_over_entries(first_tab_[slot(lo)], last_tab_[slot(hi)]);
    } else {
      float lo = 2.0f, hi = -2.0f;
      for (int n = 0; n < 8; ++n) {
        const float u = map_(float(values_[base + off[n]]));
        cell.u[n] = u;
        lo = std::min(lo, u);
        hi = std::max(hi, u);
      }
      float sum = 0.0f;
      for (int n = 0; n < 8; ++n) sum += rho_.at(cell.u[n]);
      if (!(sum > 0.0f)) return false;
      info.mean_density = 0.125f * sum;
      info.max_density = rho_.max_over(lo, hi);
    }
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
  static constexpr bool kTabulated = std::is_integral_v<T> && sizeof(T) <= 2;
  static std::size_t slot(T raw) {
    return std::size_t(std::int64_t(raw) - std::int64_t(std::numeric_limits<T>::min()));
  }
  std::size_t nx_, ny_, cx_, cy_, cz_;
  std::vector<float> u_tab_, rho_tab_;  // by raw value, for kTabulated types
  std::vector<int> first_tab_, last_tab_;
  FastDivider div_x_, div_xy_;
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
