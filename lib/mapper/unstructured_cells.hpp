// Cell sources (see cell_by_cell_kernel.hpp) for unstructured volumes: linear
// tetrahedra (the fast path, and the layered sampler) and every other cell
// type, or a Mixed mesh, through isoparametric cells. Internal.
#pragma once

#include <vector>

#if defined(__SSE__)
#include <xmmintrin.h>
#endif

#include "mapper/iso_cells.hpp"
#include "mapper/layered_tetrahedra.hpp"

namespace tsubu::detail {

// Normalised values of an unstructured volume: per node, or per cell when the
// volume has only cell values (then constant in each cell).
struct UnstructuredValues {
  std::vector<float> node_u;
  std::vector<float> cell_u;
  float at(std::size_t cell, std::uint32_t node) const {
    return node_u.empty() ? cell_u[cell] : node_u[node];
  }
};

class TetrahedronCells {
 public:
  struct Cell {
    glm::vec3 p[4];
    float u[4];
    float du[3];  // u1 - u0, u2 - u0, u3 - u0 (once per cell, not per particle)
    glm::mat3 m;  // columns p1 - p0, p2 - p0, p3 - p0
    glm::vec3 gradient{0.0f};
    TetLayers layers;
  };

  TetrahedronCells(const UnstructuredVolumeObject& v, const UnstructuredValues& u,
                   const ParticleDensityTable& rho, bool layered, bool gradient)
      : v_(v), u_(u), rho_(rho), layered_(layered), gradient_(gradient) {}

  std::size_t cell_count() const { return v_.cell_count(); }

  // bound false: the caller needs no info.max_density and knows that the
  // cell holds particles (the fill pass of a marked cell, where rho > 0 at some
  // node, so the bound is positive too): the bound's lookup is skipped.
  bool load(std::size_t c, Cell& cell, CellInfo& info, bool bound = true) const {
    const std::uint32_t* n = v_.connectivity.data() + 4 * c;
    float sum = 0.0f;
    for (int i = 0; i < 4; ++i) cell.u[i] = u_.at(c, n[i]);
    if (bound) {
      float lo = 2.0f, hi = -2.0f;
      for (int i = 0; i < 4; ++i) {
        lo = std::min(lo, cell.u[i]);
        hi = std::max(hi, cell.u[i]);
      }
      info.max_density = rho_.max_over(lo, hi);
      if (!(info.max_density > 0.0f)) return false;
    }
    for (int i = 0; i < 4; ++i) {
      cell.p[i] = v_.positions[n[i]];
      sum += rho_.at(cell.u[i]);
    }
    for (int i = 0; i < 3; ++i) cell.du[i] = cell.u[i + 1] - cell.u[0];
    cell.m = glm::mat3(cell.p[1] - cell.p[0], cell.p[2] - cell.p[0], cell.p[3] - cell.p[0]);
    const float det = glm::determinant(cell.m);
    info.volume = std::abs(double(det)) / 6.0;
    if (!(info.volume > 0.0)) return false;  // a flat tetrahedron holds no volume
    info.affine = true;
    info.mean_density = layered_ ? build_tet_layers(cell.u, rho_, cell.layers) : 0.25f * sum;
    if (gradient_) {
      const glm::vec3 du(cell.du[0], cell.du[1], cell.du[2]);
      cell.gradient = glm::transpose(glm::inverse(cell.m)) * du;
    }
    return true;
  }

  // reference_point(CellType::Tetrahedra, r) with SSE masks for its two
  // tests: the same operations on the same values, so the same point. Each
  // test goes either way about as often as not: as branches they were
  // mispredicted about once per proposal, a fifth of the Metropolis fill's
  // profile (docs/particles.md).
  [[gnu::always_inline]] static glm::vec3 fold(const glm::vec3& r) {
#if !defined(__SSE__)
    return reference_point(CellType::Tetrahedra, r);  // the same point, by branches
#else
    auto sel = [](__m128 m, __m128 a, __m128 b) __attribute__((always_inline)) {
      return _mm_or_ps(_mm_and_ps(m, a), _mm_andnot_ps(m, b));  // m ? a : b
    };
    const __m128 one = _mm_set_ss(1.0f);
    __m128 s = _mm_set_ss(r.x), u = _mm_set_ss(r.y), v = _mm_set_ss(r.z);
    const __m128 a = _mm_cmpgt_ss(_mm_add_ss(s, u), one);  // s + u > 1: both flip
    s = sel(a, _mm_sub_ss(one, s), s);
    u = sel(a, _mm_sub_ss(one, u), u);
    const __m128 su = _mm_add_ss(s, u);
    const __m128 b = _mm_cmpgt_ss(_mm_add_ss(u, v), one);  // u + v > 1
    const __m128 suv = _mm_add_ss(su, v);
    const __m128 c = _mm_andnot_ps(b, _mm_cmpgt_ss(suv, one));  // else s + u + v > 1
    const __m128 sc = _mm_sub_ss(_mm_sub_ss(one, u), v);
    const __m128 vb = _mm_sub_ss(_mm_sub_ss(one, s), u);
    const __m128 vc = _mm_sub_ss(suv, one);
    const __m128 ub = _mm_sub_ss(one, v);
    return {_mm_cvtss_f32(sel(c, sc, s)), _mm_cvtss_f32(sel(b, ub, u)),
            _mm_cvtss_f32(sel(b, vb, sel(c, vc, v)))};
#endif
  }

  PointSample sample(const Cell& c, const glm::vec3& r, bool) const {
    const glm::vec3 b = fold(r);
    PointSample s;
    s.position = c.p[0] + c.m * b;
    s.u = c.u[0] + b.x * c.du[0] + b.y * c.du[1] + b.z * c.du[2];
    s.gradient = c.gradient;
    return s;
  }

  PointSample sample_layered(const Cell& c, CellRandom& rng, bool) const {
    const float r1 = rng.next(), r2 = rng.next();
    const glm::vec3 r = rng.next3();
    PointSample s;
    s.gradient = c.gradient;
    if (!c.layers.constant) {
      s.u = sample_tet_value(c.layers, r1, r2);
      if (sample_tet_slice(c.p, c.u, s.u, r.x, r.y, r.z, s.position)) return s;
    }
    return sample(c, r, false);  // a constant cell: uniform
  }

 private:
  const UnstructuredVolumeObject& v_;
  const UnstructuredValues& u_;
  const ParticleDensityTable& rho_;
  bool layered_, gradient_;
};

// Any cell type, including Mixed meshes: isoparametric cells.
class IsoparametricCells {
 public:
  using Cell = IsoCell;

  IsoparametricCells(const UnstructuredVolumeObject& v, const UnstructuredValues& u,
                     const ParticleDensityTable& rho)
      : v_(v), u_(u), rho_(rho) {}

  std::size_t cell_count() const { return v_.cell_count(); }

  bool load(std::size_t c, Cell& cell, CellInfo& info) const {
    const std::span<const std::uint32_t> n = v_.cell(c);
    cell.type = v_.type_of(c);
    cell.nodes = int(n.size());
    float lo = 2.0f, hi = -2.0f, sum = 0.0f;
    for (int i = 0; i < cell.nodes; ++i) {
      cell.u[i] = u_.at(c, n[i]);
      lo = std::min(lo, cell.u[i]);
      hi = std::max(hi, cell.u[i]);
    }
    // Quadratic interpolation can leave the node range: widen the bound.
    if (cell.type == CellType::QuadraticTetrahedra || cell.type == CellType::QuadraticHexahedra) {
      const float m = 0.5f * (hi - lo);
      lo -= m;
      hi += m;
    }
    info.max_density = rho_.max_over(lo, hi);
    if (!(info.max_density > 0.0f)) return false;
    for (int i = 0; i < cell.nodes; ++i) {
      cell.p[i] = v_.positions[n[i]];
      sum += rho_.at(cell.u[i]);
    }
    info.mean_density = sum / float(cell.nodes);
    info.volume = finish_iso_cell(cell);
    info.affine = cell.type == CellType::Tetrahedra;
    return info.volume > 0.0;
  }

  PointSample sample(const Cell& c, const glm::vec3& r, bool gradient) const {
    return iso_sample(c, r, gradient);
  }

 private:
  const UnstructuredVolumeObject& v_;
  const UnstructuredValues& u_;
  const ParticleDensityTable& rho_;
};

}  // namespace tsubu::detail
