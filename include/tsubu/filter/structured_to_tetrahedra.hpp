// Cuts a structured volume (uniform, rectilinear or curvilinear) into linear
// tetrahedra, keeping its nodes and node values as they are (the values array
// is shared, not copied).
#pragma once

#include <cstdint>

#include "tsubu/object/structured_volume_object.hpp"
#include "tsubu/object/unstructured_volume_object.hpp"

namespace tsubu {

enum class TetrahedraSplit : std::uint8_t {
  // 5 per hexahedron: a central tetrahedron and four corners, mirrored in
  // alternate cells (by the parity of i + j + k) so that neighbours cut their
  // shared face along the same diagonal.
  Five,
  // 6 per hexahedron: coned from the cell's lowest-index node, every face cut
  // through its lowest-index node (the rule used for unstructured hexahedra).
  Six,
};

UnstructuredVolumeObject structured_to_tetrahedra(const StructuredVolumeObject& grid,
                                                  TetrahedraSplit split = TetrahedraSplit::Five);

}  // namespace tsubu
