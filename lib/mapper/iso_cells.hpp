// Isoparametric cells: shape functions and their derivatives for the six cell
// types (VTK node order, as UnstructuredVolumeObject stores them), a uniform
// sampler of each reference domain, and the sample a mapper needs (position,
// value, gradient, Jacobian weight). Internal to the library.
//
// Reference domains: hexahedra and pyramids (collapsed cube) [0,1]^3, prisms
// triangle x [0,1], tetrahedra the unit simplex. Quadratic hexahedra use the
// 20-node serendipity functions on [-1,1]^3 (Zienkiewicz & Taylor, The Finite
// Element Method, vol. 1, sec. 6.5), quadratic tetrahedra the 10-node
// functions L_i(2L_i - 1), 4 L_i L_j.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>

#include "mapper/cell_by_cell_kernel.hpp"
#include "tsubu/object/unstructured_volume_object.hpp"

namespace tsubu::detail {

constexpr int kMaxCellNodes = 20;

struct IsoCell {
  CellType type = CellType::Hexahedra;
  int nodes = 8;
  glm::vec3 p[kMaxCellNodes];
  float u[kMaxCellNodes];
  float jmax = 1.0f;  // the largest |det J| found at the reference nodes and centre
};

// A uniform point of the cell type's reference domain from r in [0,1)^3.
inline glm::vec3 reference_point(CellType t, glm::vec3 r) {
  auto fold_triangle = [](float a, float b) {  // uniform in {a, b >= 0, a + b <= 1}
    return a + b > 1.0f ? glm::vec2(1.0f - a, 1.0f - b) : glm::vec2(a, b);
  };
  switch (t) {
    case CellType::Tetrahedra:
    case CellType::QuadraticTetrahedra: {
      // Rocchini & Cignoni, "Generating random points in a tetrahedron", JGT 5(4), 2000.
      float s = r.x, u = r.y, v = r.z;
      if (s + u > 1.0f) {
        s = 1.0f - s;
        u = 1.0f - u;
      }
      if (u + v > 1.0f) {
        const float tmp = v;
        v = 1.0f - s - u;
        u = 1.0f - tmp;
      } else if (s + u + v > 1.0f) {
        const float tmp = v;
        v = s + u + v - 1.0f;
        s = 1.0f - u - tmp;
      }
      return {s, u, v};
    }
    case CellType::Prism: {
      const glm::vec2 a = fold_triangle(r.x, r.y);
      return {a.x, a.y, r.z};
    }
    case CellType::QuadraticHexahedra:
      return 2.0f * r - 1.0f;
    default:
      return r;
  }
}

// Shape functions N and derivatives dN/dxi at reference point x.
inline void shape_functions(CellType t, const glm::vec3& x, float* N, glm::vec3* dN) {
  const float r = x.x, s = x.y, q = x.z;
  switch (t) {
    case CellType::Hexahedra: {
      for (int i = 0; i < 8; ++i) {
        // VTK order: 0 (000) 1 (100) 2 (110) 3 (010), then the same at z = 1.
        const int bx = (i == 1 || i == 2 || i == 5 || i == 6),
                  by = (i == 2 || i == 3 || i == 6 || i == 7), bz = i >= 4;
        const float fx = bx ? r : 1.0f - r, fy = by ? s : 1.0f - s, fz = bz ? q : 1.0f - q;
        const float gx = bx ? 1.0f : -1.0f, gy = by ? 1.0f : -1.0f, gz = bz ? 1.0f : -1.0f;
        N[i] = fx * fy * fz;
        dN[i] = {gx * fy * fz, fx * gy * fz, fx * fy * gz};
      }
      return;
    }
    case CellType::Tetrahedra: {
      N[0] = 1.0f - r - s - q, N[1] = r, N[2] = s, N[3] = q;
      dN[0] = {-1, -1, -1}, dN[1] = {1, 0, 0}, dN[2] = {0, 1, 0}, dN[3] = {0, 0, 1};
      return;
    }
    case CellType::Prism: {
      const float a = 1.0f - r - s;
      N[0] = a * (1 - q), N[1] = r * (1 - q), N[2] = s * (1 - q);
      N[3] = a * q, N[4] = r * q, N[5] = s * q;
      dN[0] = {-(1 - q), -(1 - q), -a}, dN[1] = {1 - q, 0, -r}, dN[2] = {0, 1 - q, -s};
      dN[3] = {-q, -q, a}, dN[4] = {q, 0, r}, dN[5] = {0, q, s};
      return;
    }
    case CellType::Pyramid: {
      const float w = 1.0f - q;
      N[0] = (1 - r) * (1 - s) * w, N[1] = r * (1 - s) * w, N[2] = r * s * w,
      N[3] = (1 - r) * s * w;
      N[4] = q;
      dN[0] = {-(1 - s) * w, -(1 - r) * w, -(1 - r) * (1 - s)};
      dN[1] = {(1 - s) * w, -r * w, -r * (1 - s)};
      dN[2] = {s * w, r * w, -r * s};
      dN[3] = {-s * w, (1 - r) * w, -(1 - r) * s};
      dN[4] = {0, 0, 1};
      return;
    }
    case CellType::QuadraticTetrahedra: {
      const float L[4] = {1.0f - r - s - q, r, s, q};
      const glm::vec3 dL[4] = {{-1, -1, -1}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
      for (int i = 0; i < 4; ++i) {
        N[i] = L[i] * (2.0f * L[i] - 1.0f);
        dN[i] = (4.0f * L[i] - 1.0f) * dL[i];
      }
      static constexpr int e[6][2] = {{0, 1}, {1, 2}, {2, 0}, {0, 3}, {1, 3}, {2, 3}};
      for (int k = 0; k < 6; ++k) {
        const int a = e[k][0], b = e[k][1];
        N[4 + k] = 4.0f * L[a] * L[b];
        dN[4 + k] = 4.0f * (L[a] * dL[b] + L[b] * dL[a]);
      }
      return;
    }
    case CellType::QuadraticHexahedra: {
      // Node reference coordinates in [-1,1]^3, VTK_QUADRATIC_HEXAHEDRON order.
      static constexpr float c[20][3] = {
          {-1, -1, -1}, {1, -1, -1}, {1, 1, -1},  {-1, 1, -1}, {-1, -1, 1}, {1, -1, 1}, {1, 1, 1},
          {-1, 1, 1},   {0, -1, -1}, {1, 0, -1},  {0, 1, -1},  {-1, 0, -1}, {0, -1, 1}, {1, 0, 1},
          {0, 1, 1},    {-1, 0, 1},  {-1, -1, 0}, {1, -1, 0},  {1, 1, 0},   {-1, 1, 0}};
      for (int i = 0; i < 20; ++i) {
        const float xi = c[i][0], eta = c[i][1], ze = c[i][2];
        const float a = 1 + r * xi, b = 1 + s * eta, d = 1 + q * ze;
        if (i < 8) {
          const float m = r * xi + s * eta + q * ze - 2.0f;
          N[i] = 0.125f * a * b * d * m;
          dN[i] = {0.125f * xi * b * d * (m + a), 0.125f * eta * a * d * (m + b),
                   0.125f * ze * a * b * (m + d)};
        } else if (xi == 0.0f) {
          N[i] = 0.25f * (1 - r * r) * b * d;
          dN[i] = {-0.5f * r * b * d, 0.25f * (1 - r * r) * eta * d, 0.25f * (1 - r * r) * b * ze};
        } else if (eta == 0.0f) {
          N[i] = 0.25f * (1 - s * s) * a * d;
          dN[i] = {0.25f * (1 - s * s) * xi * d, -0.5f * s * a * d, 0.25f * (1 - s * s) * a * ze};
        } else {
          N[i] = 0.25f * (1 - q * q) * a * b;
          dN[i] = {0.25f * (1 - q * q) * xi * b, 0.25f * (1 - q * q) * a * eta, -0.5f * q * a * b};
        }
      }
      return;
    }
    case CellType::Mixed:
      return;
  }
}

struct IsoEval {
  glm::vec3 x{0.0f};
  float u = 0.0f;
  glm::mat3 J{0.0f};   // columns dx/dxi
  glm::vec3 du{0.0f};  // du/dxi
};

inline IsoEval iso_eval(const IsoCell& c, const glm::vec3& xi) {
  float N[kMaxCellNodes];
  glm::vec3 dN[kMaxCellNodes];
  shape_functions(c.type, xi, N, dN);
  IsoEval e;
  for (int i = 0; i < c.nodes; ++i) {
    e.x += N[i] * c.p[i];
    e.u += N[i] * c.u[i];
    e.J[0] += dN[i].x * c.p[i];
    e.J[1] += dN[i].y * c.p[i];
    e.J[2] += dN[i].z * c.p[i];
    e.du += c.u[i] * dN[i];
  }
  return e;
}

// Reference points where |det J| is looked at for its maximum, and a
// quadrature of the reference domain (points, weights summing to its volume).
struct Quadrature {
  std::array<glm::vec3, 27> x;
  std::array<float, 27> w;
  int n = 0;
};

inline Quadrature cell_quadrature(CellType t) {
  Quadrature q;
  auto gauss_cube = [&](float lo, float hi, int m) {
    // m-point Gauss-Legendre on [lo, hi] per axis (m = 2 or 3).
    const float g2[2] = {-0.5773502692f, 0.5773502692f}, w2[2] = {1, 1};
    const float g3[3] = {-0.7745966692f, 0.0f, 0.7745966692f},
                w3[3] = {5.0f / 9, 8.0f / 9, 5.0f / 9};
    const float* g = m == 2 ? g2 : g3;
    const float* w = m == 2 ? w2 : w3;
    const float h = 0.5f * (hi - lo), mid = 0.5f * (hi + lo);
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < m; ++j)
        for (int k = 0; k < m; ++k) {
          q.x[q.n] = {mid + h * g[i], mid + h * g[j], mid + h * g[k]};
          q.w[q.n++] = w[i] * w[j] * w[k] * h * h * h;
        }
  };
  switch (t) {
    case CellType::Tetrahedra:
    case CellType::QuadraticTetrahedra: {
      // The 4-point degree-2 rule (a = (5 + 3 sqrt 5) / 20).
      const float a = 0.5854101966f, b = 0.1381966011f;
      const glm::vec3 pts[4] = {{b, b, b}, {a, b, b}, {b, a, b}, {b, b, a}};
      for (const auto& p : pts) q.x[q.n] = p, q.w[q.n++] = 1.0f / 24.0f;
      return q;
    }
    case CellType::Prism: {
      // 3-point triangle rule (midpoints) x 2-point Gauss in z.
      const glm::vec2 tri[3] = {{0.5f, 0.0f}, {0.5f, 0.5f}, {0.0f, 0.5f}};
      const float z[2] = {0.2113248654f, 0.7886751346f};
      for (const auto& p : tri)
        for (float zz : z) q.x[q.n] = {p.x, p.y, zz}, q.w[q.n++] = 1.0f / 12.0f;
      return q;
    }
    case CellType::QuadraticHexahedra:
      gauss_cube(-1.0f, 1.0f, 3);
      return q;
    default:  // hexahedra, pyramids (|det J| has degree 2 in z there)
      gauss_cube(0.0f, 1.0f, 2);
      return q;
  }
}

// Fills volume and jmax of a loaded cell; returns the volume.
inline double finish_iso_cell(IsoCell& c) {
  const Quadrature q = cell_quadrature(c.type);
  double v = 0.0;
  float jm = 0.0f;
  for (int i = 0; i < q.n; ++i) {
    const float d = std::abs(glm::determinant(iso_eval(c, q.x[i]).J));
    v += double(q.w[i]) * d;
    jm = std::max(jm, d);
  }
  // The largest |det J| also at the corners: with the quadrature points they
  // bound it on the cells tsubu meets (exact for affine cells).
  static constexpr float corners[8][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1},
                                          {1, 1, 0}, {1, 0, 1}, {0, 1, 1}, {1, 1, 1}};
  for (const auto& k : corners) {
    glm::vec3 xi(k[0], k[1], k[2]);
    if (c.type == CellType::QuadraticHexahedra) xi = 2.0f * xi - 1.0f;
    if ((c.type == CellType::Tetrahedra || c.type == CellType::QuadraticTetrahedra) &&
        xi.x + xi.y + xi.z > 1.0f)
      continue;
    if (c.type == CellType::Prism && xi.x + xi.y > 1.0f) continue;
    if (c.type == CellType::Pyramid && xi.z > 0.0f && (xi.x > 0.0f || xi.y > 0.0f)) continue;
    jm = std::max(jm, std::abs(glm::determinant(iso_eval(c, xi).J)));
  }
  c.jmax = jm > 0.0f ? jm : 1.0f;
  return v;
}

inline PointSample iso_sample(const IsoCell& c, const glm::vec3& r, bool gradient) {
  const IsoEval e = iso_eval(c, reference_point(c.type, r));
  PointSample s;
  s.position = e.x;
  s.u = e.u;
  const float det = glm::determinant(e.J);
  s.weight = std::min(std::abs(det) / c.jmax, 1.0f);
  // grad u = J^-T du/dxi; a degenerate point (det 0, a pyramid's apex) gets none.
  if (gradient && std::abs(det) > 0.0f) s.gradient = glm::transpose(glm::inverse(e.J)) * e.du;
  return s;
}

}  // namespace tsubu::detail
