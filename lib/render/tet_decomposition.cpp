#include "render/tet_decomposition.hpp"

#include <array>
#include <cmath>
#include <unordered_map>

#include "filter/cell_split.hpp"

namespace tsubu::detail {

namespace {

// Parametric coordinates of VTK_QUADRATIC_HEXAHEDRON's nodes: corners 0-7,
// then edge midpoints 8-11 (bottom), 12-15 (top), 16-19 (vertical).
constexpr std::array<glm::ivec3, 20> kQuadHexNodes{
    {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1},  {-1, 1, -1}, {-1, -1, 1}, {1, -1, 1}, {1, 1, 1},
     {-1, 1, 1},   {0, -1, -1}, {1, 0, -1},  {0, 1, -1},  {-1, 0, -1}, {0, -1, 1}, {1, 0, 1},
     {0, 1, 1},    {-1, 0, 1},  {-1, -1, 0}, {1, -1, 0},  {1, 1, 0},   {-1, 1, 0}}};

float node_value(const UnstructuredVolumeObject& v, std::size_t node) {
  if (v.veclen == 1) return float(v.values.at(node));
  const double x = v.values.at(3 * node), y = v.values.at(3 * node + 1),
               z = v.values.at(3 * node + 2);
  return float(std::sqrt(x * x + y * y + z * z));
}

struct Builder {
  LinearTetrahedra& out;
  bool values;

  std::uint32_t add_node(const glm::vec3& p, float value) {
    out.positions.push_back(p);
    if (values) out.values.push_back(value);
    return std::uint32_t(out.positions.size() - 1);
  }
  void add_tet(const glm::uvec4& t, std::uint32_t cell) {
    out.tets.push_back(t);
    out.source.push_back(cell);
  }
};

void split_quadratic_tet(std::span<const std::uint32_t> g, const LinearTetrahedra& m, Builder& b,
                         std::uint32_t cell) {
  // VTK_QUADRATIC_TETRA: corners 0-3, midpoints 4 (01), 5 (12), 6 (02), 7 (03), 8 (13), 9 (23).
  constexpr std::uint8_t corners[4][4] = {{0, 4, 6, 7}, {4, 1, 5, 8}, {6, 5, 2, 9}, {7, 8, 9, 3}};
  for (const auto& t : corners) b.add_tet({g[t[0]], g[t[1]], g[t[2]], g[t[3]]}, cell);
  // The inner octahedron's three diagonals and, for each, the ring of the
  // other four midpoints in order around it.
  constexpr std::uint8_t diag[3][2] = {{4, 9}, {5, 7}, {6, 8}};
  constexpr std::uint8_t ring[3][4] = {{5, 8, 7, 6}, {4, 6, 9, 8}, {4, 5, 9, 7}};
  int best = 0;
  float best_len = INFINITY;
  for (int d = 0; d < 3; ++d) {
    const float len = glm::length(m.positions[g[diag[d][0]]] - m.positions[g[diag[d][1]]]);
    if (len < best_len) best_len = len, best = d;
  }
  for (int k = 0; k < 4; ++k)
    b.add_tet({g[diag[best][0]], g[diag[best][1]], g[ring[best][k]], g[ring[best][(k + 1) & 3]]},
              cell);
}

struct FaceKey {
  std::uint64_t lo, hi;
  bool operator==(const FaceKey&) const = default;
};
struct FaceKeyHash {
  std::size_t operator()(const FaceKey& k) const {
    return std::size_t(k.lo * 0x9e3779b97f4a7c15ULL ^ k.hi);
  }
};

void split_quadratic_hex(std::span<const std::uint32_t> g, const UnstructuredVolumeObject& v,
                         Builder& b, std::uint32_t cell,
                         std::unordered_map<FaceKey, std::uint32_t, FaceKeyHash>& face_centres) {
  std::uint32_t lattice[27];
  auto at = [](int i, int j, int k) { return (k * 3 + j) * 3 + i; };
  for (int n = 0; n < 20; ++n) {
    const glm::ivec3 p = kQuadHexNodes[std::size_t(n)] + 1;
    lattice[at(p.x, p.y, p.z)] = g[std::size_t(n)];
  }
  auto evaluate = [&](const glm::vec3& rst) {
    float w[20];
    quadratic_hex_weights(rst, w);
    glm::vec3 p(0.0f);
    float value = 0.0f;
    for (int n = 0; n < 20; ++n) {
      p += w[n] * b.out.positions[g[std::size_t(n)]];
      if (b.values) value += w[n] * b.out.values[g[std::size_t(n)]];
    }
    return b.add_node(p, value);
  };
  (void)v;
  // Face centres: one zero and one ±1 coordinate pattern per face.
  for (int axis = 0; axis < 3; ++axis)
    for (int side = -1; side <= 1; side += 2) {
      glm::ivec3 c(0);
      c[axis] = side;
      // The face's four corner ids, sorted, name it across cells.
      std::array<std::uint32_t, 4> ids{};
      int k = 0;
      for (int n = 0; n < 8; ++n)
        if (kQuadHexNodes[std::size_t(n)][axis] == side) ids[std::size_t(k++)] = g[std::size_t(n)];
      std::sort(ids.begin(), ids.end());
      const FaceKey key{(std::uint64_t(ids[0]) << 32) | ids[1],
                        (std::uint64_t(ids[2]) << 32) | ids[3]};
      auto it = face_centres.find(key);
      std::uint32_t id;
      if (it != face_centres.end()) {
        id = it->second;
      } else {
        id = evaluate(glm::vec3(c));
        face_centres.emplace(key, id);
      }
      lattice[at(c.x + 1, c.y + 1, c.z + 1)] = id;
    }
  lattice[at(1, 1, 1)] = evaluate(glm::vec3(0.0f));
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i) {
        const std::uint32_t c[8] = {lattice[at(i, j, k)],
                                    lattice[at(i + 1, j, k)],
                                    lattice[at(i + 1, j + 1, k)],
                                    lattice[at(i, j + 1, k)],
                                    lattice[at(i, j, k + 1)],
                                    lattice[at(i + 1, j, k + 1)],
                                    lattice[at(i + 1, j + 1, k + 1)],
                                    lattice[at(i, j + 1, k + 1)]};
        split_cell_by_cone(std::span<const std::uint32_t>(c, 8), kHexFaces,
                           [&](const glm::uvec4& t) { b.add_tet(t, cell); });
      }
}

}  // namespace

void quadratic_hex_weights(const glm::vec3& rst, float w[20]) {
  for (int n = 0; n < 20; ++n) {
    const glm::vec3 q = glm::vec3(kQuadHexNodes[std::size_t(n)]);
    float f = 1.0f;
    if (n < 8) {
      // Corner: 1/8 (1 + r ri)(1 + s si)(1 + t ti)(r ri + s si + t ti - 2).
      for (int a = 0; a < 3; ++a) f *= 1.0f + rst[a] * q[a];
      w[n] = 0.125f * f * (rst.x * q.x + rst.y * q.y + rst.z * q.z - 2.0f);
    } else {
      // Edge midpoint with qa = 0: 1/4 (1 - ra^2) prod over the other axes (1 + rb qb).
      for (int a = 0; a < 3; ++a) f *= q[a] == 0.0f ? 1.0f - rst[a] * rst[a] : 1.0f + rst[a] * q[a];
      w[n] = 0.25f * f;
    }
  }
}

LinearTetrahedra decompose_to_tetrahedra(const UnstructuredVolumeObject& v) {
  LinearTetrahedra out;
  const std::size_t cells = v.cell_count();
  out.positions.assign(v.positions.begin(), v.positions.end());
  Builder b{out, !v.values.empty()};
  if (b.values) {
    out.values.resize(v.node_count());
    for (std::size_t i = 0; i < v.node_count(); ++i) out.values[i] = node_value(v, i);
  }
  out.tets.reserve(cells * (v.cell_type == CellType::Tetrahedra ? 1 : 6));
  out.source.reserve(out.tets.capacity());
  std::unordered_map<FaceKey, std::uint32_t, FaceKeyHash> face_centres;
  for (std::size_t c = 0; c < cells; ++c) {
    const std::span<const std::uint32_t> g = v.cell(c);
    const auto cell = std::uint32_t(c);
    auto emit = [&](const glm::uvec4& t) { b.add_tet(t, cell); };
    switch (v.type_of(c)) {
      case CellType::Tetrahedra:
        b.add_tet({g[0], g[1], g[2], g[3]}, cell);
        break;
      case CellType::Hexahedra:
        split_cell_by_cone(g, kHexFaces, emit);
        break;
      case CellType::Prism:
        split_cell_by_cone(g, kPrismFaces, emit);
        break;
      case CellType::Pyramid:
        split_cell_by_cone(g, kPyramidFaces, emit);
        break;
      case CellType::QuadraticTetrahedra:
        split_quadratic_tet(g, out, b, cell);
        break;
      case CellType::QuadraticHexahedra:
        split_quadratic_hex(g, v, b, cell, face_centres);
        break;
      case CellType::Mixed:
        break;  // validate() rules it out per cell
    }
  }
  return out;
}

}  // namespace tsubu::detail
