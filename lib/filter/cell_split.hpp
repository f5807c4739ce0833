// Cutting cells into tetrahedra so that a quadrilateral face shared by two
// cells is cut the same way in both (internal; used by the structured-grid
// filter and by the unstructured renderers' preparation).
//
// The rule (Dompierre, Labbé, Vallet & Camarero, "How to subdivide pyramids,
// prisms and hexahedra into tetrahedra", 8th Int. Meshing Roundtable, 1999):
// every quadrilateral face is cut along the diagonal through its vertex of
// lowest *global* index. Both cells that share the face see the same global
// indices, so they choose the same diagonal. A cell is then coned from its own
// lowest-index vertex v0: every face not touching v0 is triangulated by the
// rule and joined to v0. The faces touching v0 are cut through v0, which is
// also their lowest vertex, so the cone agrees with the rule on every face.
// For a convex cell the cone is a valid tetrahedralisation: hexahedron 6
// tetrahedra, prism 3, pyramid 2.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include <glm/glm.hpp>

namespace tsubu::detail {

// One polygonal face of a cell, as local vertex indices (3 or 4 of them).
struct CellFace {
  std::uint8_t count;
  std::array<std::uint8_t, 4> v;
};

// Faces of the linear cells in VTK's node order (VTK_HEXAHEDRON, VTK_WEDGE,
// VTK_PYRAMID). Orientation does not matter to the cone.
inline constexpr std::array<CellFace, 6> kHexFaces{{{4, {0, 3, 2, 1}},
                                                    {4, {4, 5, 6, 7}},
                                                    {4, {0, 1, 5, 4}},
                                                    {4, {1, 2, 6, 5}},
                                                    {4, {2, 3, 7, 6}},
                                                    {4, {3, 0, 4, 7}}}};
inline constexpr std::array<CellFace, 5> kPrismFaces{{{3, {0, 1, 2, 0}},
                                                      {3, {3, 5, 4, 0}},
                                                      {4, {0, 3, 4, 1}},
                                                      {4, {1, 4, 5, 2}},
                                                      {4, {2, 5, 3, 0}}}};
inline constexpr std::array<CellFace, 5> kPyramidFaces{{{4, {0, 3, 2, 1}},
                                                        {3, {0, 1, 4, 0}},
                                                        {3, {1, 2, 4, 0}},
                                                        {3, {2, 3, 4, 0}},
                                                        {3, {3, 0, 4, 0}}}};

// Cones the cell with global node ids `g` (indexed by local vertex) from its
// lowest-id vertex; calls emit(glm::uvec4) once per tetrahedron (global ids).
template <class Emit>
void split_cell_by_cone(std::span<const std::uint32_t> g, std::span<const CellFace> faces,
                        Emit&& emit) {
  std::size_t v0 = 0;
  for (std::size_t i = 1; i < g.size(); ++i)
    if (g[i] < g[v0]) v0 = i;
  for (const CellFace& f : faces) {
    bool touches = false;
    for (int k = 0; k < f.count; ++k) touches = touches || f.v[k] == v0;
    if (touches) continue;
    if (f.count == 3) {
      emit(glm::uvec4(g[v0], g[f.v[0]], g[f.v[1]], g[f.v[2]]));
      continue;
    }
    // The diagonal through the face's lowest-id vertex.
    int m = 0;
    for (int k = 1; k < 4; ++k)
      if (g[f.v[k]] < g[f.v[m]]) m = k;
    const std::uint32_t q0 = g[f.v[m]], q1 = g[f.v[(m + 1) & 3]], q2 = g[f.v[(m + 2) & 3]],
                        q3 = g[f.v[(m + 3) & 3]];
    emit(glm::uvec4(g[v0], q0, q1, q2));
    emit(glm::uvec4(g[v0], q0, q2, q3));
  }
}

}  // namespace tsubu::detail
