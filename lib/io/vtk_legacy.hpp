// Internal pieces of the VTK legacy reader shared by its two files: the
// parser (vtk_legacy_reader.cpp) and the assembly of cells into tsubu objects
// (vtk_legacy_cells.cpp). File format: "VTK File Formats", VTK User's Guide 11th
// ed., ch. 19 (legacy format), and the VTK 5.1 OFFSETS/CONNECTIVITY layout.
#pragma once

#include <cstdint>
#include <vector>

#include "io/import_support.hpp"

namespace tsubu::io::vtk {

// A list of cells: cell c is conn[offsets[c] .. offsets[c+1]).
struct CellBlock {
  bool present = false;
  // ArrayStorage: sized without zero-filling, and conn can become an object's
  // connectivity without a copy.
  ArrayStorage<std::uint64_t> offsets{0};
  ArrayStorage<std::uint32_t> conn;
  ErrorLocation where;
  std::size_t count() const { return offsets.size() - 1; }
};

// Everything a legacy file's geometry sections hold.
struct Geometry {
  Array<glm::vec3> points;
  bool have_points = false;
  ErrorLocation points_where;
  CellBlock cells;  // UNSTRUCTURED_GRID
  ArrayStorage<std::uint8_t> cell_types;
  bool have_cell_types = false;
  CellBlock verts, lines, polys, strips;  // POLYDATA
  // POLYGONS in the classic layout are triangulated while they are read (one
  // copy of a big mesh, not two): the triangles, and each one's polygon when
  // some polygon is not a triangle (else triangle t is polygon t).
  bool polys_streamed = false;
  std::size_t streamed_polys = 0;
  ArrayStorage<glm::uvec3> poly_tris;
  std::vector<std::uint32_t> poly_tri_cell;
  ErrorLocation polys_where;
};

// Builds an UnstructuredVolumeObject (or, for a grid of surface, line or point
// cells only, a PolygonObject, LineObject or PointObject). `keep` receives, per
// primitive of the result, the index of the file's cell it came from, so cell
// arrays can follow.
Object assemble_unstructured(Geometry& g, ImportReport& report, std::vector<std::uint32_t>& keep);
// POLYDATA: polygons and strips triangulated; else lines as segments; else points.
// `keep` is filled only when need_keep (the file has cell arrays).
Object assemble_polydata(Geometry& g, ImportReport& report, std::vector<std::uint32_t>& keep,
                         bool need_keep);

}  // namespace tsubu::io::vtk
