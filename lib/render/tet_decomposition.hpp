// Every cell of an UnstructuredVolumeObject as linear tetrahedra (internal).
//
// Linear cells are cut by the shared-face rule of filter/cell_split.hpp.
// Quadratic cells are subdivided, which replaces the quadratic interpolant by
// a piecewise-linear one through more nodes (docs/unstructured_volumes.md
// gives the error on a test field):
// - a quadratic tetrahedron (10 nodes) becomes 8 linear ones: 4 at the corners
//   and 4 around the shortest diagonal of the inner octahedron. Its faces are
//   cut into 4 triangles fixed by the face's own 6 nodes, so neighbours agree.
// - a quadratic hexahedron (20 nodes, serendipity) is evaluated at a 3x3x3
//   lattice of parametric points (the 20 nodes, 6 face centres and the body
//   centre; positions and values both through the serendipity shape
//   functions), and its 8 sub-hexahedra are cut by the shared-face rule. A
//   face centre depends only on that face's 8 nodes, so it is created once and
//   shared by both cells of the face.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "tsubu/object/unstructured_volume_object.hpp"

namespace tsubu::detail {

struct LinearTetrahedra {
  std::vector<glm::vec3> positions;   // the object's nodes, then any nodes added
  std::vector<float> values;          // one per node (magnitude for veclen 3); empty if none
  std::vector<glm::uvec4> tets;       // node indices
  std::vector<std::uint32_t> source;  // the object's cell for each tetrahedron
};

LinearTetrahedra decompose_to_tetrahedra(const UnstructuredVolumeObject& volume);

// The serendipity shape functions of the 20-node hexahedron (VTK node order) at
// parametric (r, s, t) in [-1, 1]^3.
void quadratic_hex_weights(const glm::vec3& rst, float w[20]);

}  // namespace tsubu::detail
