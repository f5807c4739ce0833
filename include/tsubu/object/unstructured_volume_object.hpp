// A volume on cells: tetrahedra, quadratic tetrahedra, hexahedra, quadratic
// hexahedra, pyramids or prisms, one cell type per object as in KVS, or Mixed
// with a type and an offset per cell. Node ordering within a cell follows VTK
// (VTK_TETRA, VTK_QUADRATIC_TETRA, VTK_HEXAHEDRON, VTK_QUADRATIC_HEXAHEDRON,
// VTK_PYRAMID, VTK_WEDGE), so files convert without reordering.
#pragma once

#include <cstdint>
#include <optional>

#include "tsubu/core/array.hpp"
#include "tsubu/core/error.hpp"
#include "tsubu/core/math.hpp"
#include "tsubu/object/structured_volume_object.hpp"  // ValueRange

namespace tsubu {

enum class CellType : std::uint8_t {
  Tetrahedra,
  QuadraticTetrahedra,
  Hexahedra,
  QuadraticHexahedra,
  Pyramid,
  Prism,
  Mixed,
};

std::string_view to_string(CellType type);
// Nodes per cell (4, 10, 8, 20, 5, 6); 0 for Mixed.
int nodes_per_cell(CellType type);

struct UnstructuredVolumeObject {
  CellType cell_type = CellType::Tetrahedra;
  Array<glm::vec3> positions;
  // Node indices, nodes_per_cell(cell_type) per cell; for Mixed, cell c's nodes
  // are connectivity[cell_offsets[c] .. cell_offsets[c+1]).
  Array<std::uint32_t> connectivity;
  Array<CellType> cell_types;         // Mixed only: one per cell, never Mixed
  Array<std::uint64_t> cell_offsets;  // Mixed only: cell count + 1 entries
  ValueArray values;                  // node values (veclen per node); may be empty
  ValueArray cell_values;             // one value per cell (veclen per cell); may be empty
  int veclen = 1;
  std::optional<ValueRange> value_range;
  glm::mat4 xform{1.0f};

  std::size_t cell_count() const;
  std::size_t node_count() const { return positions.size(); }
  CellType type_of(std::size_t cell) const {
    return cell_type == CellType::Mixed ? cell_types[cell] : cell_type;
  }
  // The nodes of one cell.
  std::span<const std::uint32_t> cell(std::size_t c) const;
  ValueRange range() const;
  Bounds bounds() const;
  Validation validate() const;
  UnstructuredVolumeObject clone() const;
};

}  // namespace tsubu
