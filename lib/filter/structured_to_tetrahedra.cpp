#include "tsubu/filter/structured_to_tetrahedra.hpp"

#include "filter/cell_split.hpp"

namespace tsubu {

namespace {

glm::vec3 node_position(const StructuredVolumeObject& g, unsigned i, unsigned j, unsigned k) {
  switch (g.grid) {
    case GridType::Uniform:
      return g.origin + g.spacing * glm::vec3(i, j, k);
    case GridType::Rectilinear:
      return {g.coords[0][i], g.coords[1][j], g.coords[2][k]};
    case GridType::Curvilinear:
      return g.points[g.index(i, j, k)];
  }
  return {};
}

// The two tetrahedra sets of the 5-split, in VTK hexahedron corner order
// (0 = (0,0,0), 1 = (1,0,0), 2 = (1,1,0), 3 = (0,1,0), 4..7 the same at z = 1).
// Even cells cut the bottom face along 0-2, odd cells along 1-3; every face
// diagonal of an even cell is the mirror of its odd neighbour's.
constexpr std::uint8_t kFiveEven[5][4] = {
    {0, 2, 5, 7}, {1, 0, 2, 5}, {3, 0, 7, 2}, {4, 0, 5, 7}, {6, 2, 7, 5}};
constexpr std::uint8_t kFiveOdd[5][4] = {
    {1, 3, 4, 6}, {0, 1, 4, 3}, {2, 1, 3, 6}, {5, 1, 6, 4}, {7, 3, 6, 4}};

}  // namespace

UnstructuredVolumeObject structured_to_tetrahedra(const StructuredVolumeObject& grid,
                                                  TetrahedraSplit split) {
  if (auto e = grid.validate()) throw *e;
  const glm::uvec3 n = grid.dims;
  if (n.x < 2 || n.y < 2 || n.z < 2)
    throw invalid_argument("structured_to_tetrahedra needs at least 2 nodes per axis");
  UnstructuredVolumeObject out;
  out.cell_type = CellType::Tetrahedra;
  out.values = grid.values;
  out.veclen = grid.veclen;
  out.value_range = grid.value_range;
  out.xform = grid.xform;
  out.positions = Array<glm::vec3>(grid.node_count());
  for (unsigned k = 0; k < n.z; ++k)
    for (unsigned j = 0; j < n.y; ++j)
      for (unsigned i = 0; i < n.x; ++i)
        out.positions[grid.index(i, j, k)] = node_position(grid, i, j, k);
  const std::size_t cells = std::size_t(n.x - 1) * (n.y - 1) * (n.z - 1);
  auto& conn = out.connectivity.vector();
  conn.reserve(cells * (split == TetrahedraSplit::Five ? 20 : 24));
  for (unsigned k = 0; k + 1 < n.z; ++k)
    for (unsigned j = 0; j + 1 < n.y; ++j)
      for (unsigned i = 0; i + 1 < n.x; ++i) {
        const std::uint32_t c[8] = {std::uint32_t(grid.index(i, j, k)),
                                    std::uint32_t(grid.index(i + 1, j, k)),
                                    std::uint32_t(grid.index(i + 1, j + 1, k)),
                                    std::uint32_t(grid.index(i, j + 1, k)),
                                    std::uint32_t(grid.index(i, j, k + 1)),
                                    std::uint32_t(grid.index(i + 1, j, k + 1)),
                                    std::uint32_t(grid.index(i + 1, j + 1, k + 1)),
                                    std::uint32_t(grid.index(i, j + 1, k + 1))};
        if (split == TetrahedraSplit::Five) {
          const auto& set = ((i + j + k) & 1) ? kFiveOdd : kFiveEven;
          for (const auto& t : set)
            for (int v = 0; v < 4; ++v) conn.push_back(c[t[v]]);
        } else {
          detail::split_cell_by_cone(std::span<const std::uint32_t>(c, 8), detail::kHexFaces,
                                     [&](const glm::uvec4& t) {
                                       for (int v = 0; v < 4; ++v) conn.push_back(t[v]);
                                     });
        }
      }
  return out;
}

}  // namespace tsubu
