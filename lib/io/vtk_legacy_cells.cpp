// VTK cells to tsubu objects. tsubu's cell node orders follow VTK's, so volume
// cells are copied as they are (VTK_VOXEL is reordered into a hexahedron).
#include <map>
#include <sstream>

#include "io/vtk_legacy.hpp"

namespace tsubu::io::vtk {

namespace {

// VTK cell type ids (vtkCellType.h).
enum : std::uint8_t {
  kVertex = 1,
  kPolyVertex = 2,
  kLine = 3,
  kPolyLine = 4,
  kTriangle = 5,
  kTriangleStrip = 6,
  kPolygon = 7,
  kPixel = 8,
  kQuad = 9,
  kTetra = 10,
  kVoxel = 11,
  kHexahedron = 12,
  kWedge = 13,
  kPyramid = 14,
  kQuadraticTetra = 24,
  kQuadraticHexahedron = 25,
};

std::optional<CellType> volume_type(std::uint8_t t) {
  switch (t) {
    case kTetra:
      return CellType::Tetrahedra;
    case kVoxel:
    case kHexahedron:
      return CellType::Hexahedra;
    case kWedge:
      return CellType::Prism;
    case kPyramid:
      return CellType::Pyramid;
    case kQuadraticTetra:
      return CellType::QuadraticTetrahedra;
    case kQuadraticHexahedron:
      return CellType::QuadraticHexahedra;
    default:
      return std::nullopt;
  }
}

// Cells of lower dimension, which a volume does not hold (gmsh writes its
// boundary points, edges and faces along with the volume cells).
int dimension_of(std::uint8_t t) {
  switch (t) {
    case kVertex:
    case kPolyVertex:
      return 0;
    case kLine:
    case kPolyLine:
    case 21:  // quadratic edge
    case 35:  // cubic line
    case 68:  // Lagrange curve
    case 75:  // Bezier curve
      return 1;
    case kTriangle:
    case kTriangleStrip:
    case kPolygon:
    case kPixel:
    case kQuad:
    case 22:
    case 23:
    case 28:
    case 30:
    case 34:
    case 36:
    case 69:
    case 70:
    case 76:
    case 77:
      return 2;
    default:
      return 3;
  }
}

std::string vtk_type_name(std::uint8_t t) {
  switch (t) {
    case 15:
      return "VTK_PENTAGONAL_PRISM (15)";
    case 16:
      return "VTK_HEXAGONAL_PRISM (16)";
    case 26:
      return "VTK_QUADRATIC_WEDGE (26)";
    case 27:
      return "VTK_QUADRATIC_PYRAMID (27)";
    case 29:
      return "VTK_TRIQUADRATIC_HEXAHEDRON (29)";
    case 32:
      return "VTK_BIQUADRATIC_QUADRATIC_WEDGE (32)";
    case 42:
      return "VTK_POLYHEDRON (42)";
    default:
      return "VTK cell type " + std::to_string(t);
  }
}

void check_indices(const CellBlock& b, std::size_t points, std::string_view what) {
  for (std::size_t c = 0; c < b.count(); ++c)
    for (std::uint64_t i = b.offsets[c]; i < b.offsets[c + 1]; ++i)
      if (b.conn[i] >= points) {
        std::ostringstream m;
        m << what << ": cell " << c << " refers to point " << b.conn[i] << ", but there are "
          << points << " points (expected indices 0.." << (points ? points - 1 : 0) << ")";
        throw Error(ErrorKind::Parse, m.str(), b.where);
      }
}

std::string count_note(const std::map<int, std::size_t>& by_type) {
  std::ostringstream m;
  bool first = true;
  for (auto [t, n] : by_type) {
    m << (first ? "" : ", ") << n << " of type " << t;
    first = false;
  }
  return m.str();
}

Object surface_from_cells(Geometry& g, const ArrayStorage<std::uint8_t>* types,
                          ImportReport& report, std::vector<std::uint32_t>& keep) {
  // Surface cells: polygons fan-triangulated, strips alternating, pixels as quads.
  ArrayStorage<glm::uvec3> tris;
  const CellBlock& b = g.cells;
  for (std::size_t c = 0; c < b.count(); ++c) {
    const std::uint8_t t = (*types)[c];
    const std::uint32_t* v = b.conn.data() + b.offsets[c];
    const std::size_t k = b.offsets[c + 1] - b.offsets[c];
    const auto cell = std::uint32_t(c);
    if (t == kTriangle || t == kPolygon || t == kQuad) {
      triangulate_fan(v, k, cell, tris, keep);
    } else if (t == kPixel && k == 4) {
      const std::uint32_t q[4] = {v[0], v[1], v[3], v[2]};
      triangulate_fan(q, 4, cell, tris, keep);
    } else if (t == kTriangleStrip) {
      for (std::size_t i = 2; i < k; ++i) {
        tris.push_back(i % 2 ? glm::uvec3(v[i - 1], v[i - 2], v[i])
                             : glm::uvec3(v[i - 2], v[i - 1], v[i]));
        keep.push_back(cell);
      }
    }
  }
  PolygonObject p;
  p.positions = g.points;
  p.triangles = Array<glm::uvec3>(std::move(tris));
  report.notes.push_back("no volume cells: the grid's surface cells are read as triangles");
  return p;
}

}  // namespace

Object assemble_unstructured(Geometry& g, ImportReport& report, std::vector<std::uint32_t>& keep) {
  const std::size_t n_points = g.points.size();
  CellBlock& b = g.cells;
  if (!b.present) {
    report.notes.push_back("no CELLS: read as points");
    PointObject p;
    p.positions = g.points;
    return p;
  }
  if (!g.have_cell_types)
    throw Error(ErrorKind::Parse, "CELLS without CELL_TYPES: expected a CELL_TYPES section",
                b.where);
  if (g.cell_types.size() != b.count())
    throw Error(ErrorKind::Parse,
                "CELL_TYPES lists " + std::to_string(g.cell_types.size()) + " cells, expected " +
                    std::to_string(b.count()) + " as CELLS says",
                b.where);
  check_indices(b, n_points, "CELLS");
  report.cells = b.count();

  std::map<int, std::size_t> skipped;
  std::size_t conn_size = 0;
  std::optional<CellType> single;
  bool mixed = false;
  int max_dim = -1;
  for (std::size_t c = 0; c < b.count(); ++c)
    max_dim = std::max(max_dim, dimension_of(g.cell_types[c]));
  for (std::size_t c = 0; c < b.count(); ++c) {
    const std::uint8_t t = g.cell_types[c];
    const std::size_t k = b.offsets[c + 1] - b.offsets[c];
    if (dimension_of(t) < 3) {
      if (max_dim == 3) ++skipped[t];
      continue;
    }
    const auto ct = volume_type(t);
    if (!ct) {
      throw Error(ErrorKind::Unsupported,
                  "cell " + std::to_string(c) + " is a " + vtk_type_name(t) +
                      ", which tsubu does not hold; expected VTK types 10, 11, 12, 13, 14, "
                      "24 or 25",
                  b.where);
    }
    if (k != std::size_t(nodes_per_cell(*ct))) {
      std::string m = "cell " + std::to_string(c) + " of VTK type " + std::to_string(t) + " (" +
                      std::string(to_string(*ct)) + ") has " + std::to_string(k) +
                      " nodes, expected " + std::to_string(nodes_per_cell(*ct));
      if (t == kPyramid && k == 14)
        m += " (a 14-node second-order pyramid as gmsh writes it; tsubu has no quadratic "
             "pyramid: mesh at order 1)";
      throw Error(t == kPyramid && k > 5 ? ErrorKind::Unsupported : ErrorKind::Parse, m, b.where);
    }
    if (single && *single != *ct) mixed = true;
    single = ct;
    keep.push_back(std::uint32_t(c));
    conn_size += k;
  }
  if (!skipped.empty())
    report.notes.push_back("skipped cells of lower dimension than the volume (VTK types: " +
                           count_note(skipped) + ")");
  if (keep.empty()) {
    if (max_dim == 2) return surface_from_cells(g, &g.cell_types, report, keep);
    if (max_dim == 1) {
      LineObject l;
      l.type = LineType::Segment;
      l.positions = g.points;
      for (std::size_t c = 0; c < b.count(); ++c) {
        const std::size_t k = b.offsets[c + 1] - b.offsets[c];
        for (std::size_t i = 1; i < k; ++i) {
          l.connections.vector().push_back(b.conn[b.offsets[c] + i - 1]);
          l.connections.vector().push_back(b.conn[b.offsets[c] + i]);
          keep.push_back(std::uint32_t(c));
        }
      }
      report.notes.push_back("no volume or surface cells: the grid's lines are read as segments");
      return l;
    }
    PointObject p;
    p.positions = g.points;
    report.notes.push_back("no volume cells: read as points");
    return p;
  }

  UnstructuredVolumeObject u;
  u.positions = g.points;
  bool voxels = false;
  for (const std::uint32_t c : keep) voxels |= g.cell_types[c] == kVoxel;
  if (!mixed && !voxels && keep.size() == b.count()) {
    // Every cell kept as it is: the file's list is the connectivity (no copy).
    u.cell_type = *single;
    b.conn.resize(conn_size);
    u.connectivity = Array<std::uint32_t>(std::move(b.conn));
    b = CellBlock{};
    return u;
  }
  Array<std::uint32_t> conn(conn_size, Uninitialized{});
  std::size_t w = 0;
  if (mixed) {
    u.cell_type = CellType::Mixed;
    u.cell_types = Array<CellType>(keep.size(), Uninitialized{});
    u.cell_offsets = Array<std::uint64_t>(keep.size() + 1, Uninitialized{});
    u.cell_offsets[0] = 0;
  } else {
    u.cell_type = *single;
  }
  for (std::size_t i = 0; i < keep.size(); ++i) {
    const std::size_t c = keep[i];
    const std::uint32_t* v = b.conn.data() + b.offsets[c];
    const std::size_t k = b.offsets[c + 1] - b.offsets[c];
    if (g.cell_types[c] == kVoxel) {
      // VTK_VOXEL numbers its nodes in x, y, z order; a hexahedron goes around.
      static constexpr int order[8] = {0, 1, 3, 2, 4, 5, 7, 6};
      for (int j = 0; j < 8; ++j) conn[w + std::size_t(j)] = v[order[j]];
    } else {
      std::copy(v, v + k, conn.data() + w);
    }
    w += k;
    if (mixed) {
      u.cell_types[i] = *volume_type(g.cell_types[c]);
      u.cell_offsets[i + 1] = w;
    }
  }
  u.connectivity = conn;
  // The file's cell lists are no longer needed: release them before arrays are attached.
  b = CellBlock{};
  return u;
}

Object assemble_polydata(Geometry& g, ImportReport& report, std::vector<std::uint32_t>& keep,
                         bool need_keep) {
  const std::size_t n = g.points.size();
  check_indices(g.verts, n, "VERTICES");
  check_indices(g.lines, n, "LINES");
  check_indices(g.polys, n, "POLYGONS");
  check_indices(g.strips, n, "TRIANGLE_STRIPS");
  // Cell ids run over vertices, then lines, polygons and strips (VTK's order).
  const std::size_t line0 = g.verts.count();
  const std::size_t poly0 = line0 + g.lines.count();
  const std::size_t n_polys = g.polys_streamed ? g.streamed_polys : g.polys.count();
  const std::size_t strip0 = poly0 + n_polys;
  report.cells = strip0 + g.strips.count();
  if (n_polys + g.strips.count() > 0) {
    std::size_t tri_count = g.poly_tris.size();
    for (const CellBlock* b : {&g.polys, &g.strips})
      for (std::size_t c = 0; c < b->count(); ++c) {
        const std::size_t k = b->offsets[c + 1] - b->offsets[c];
        tri_count += k > 2 ? k - 2 : 0;
      }
    ArrayStorage<glm::uvec3> tris = std::move(g.poly_tris);
    for (std::size_t t = 0; t < tris.size(); ++t)
      for (int c = 0; c < 3; ++c)
        if (tris[t][c] >= n)
          throw Error(ErrorKind::Parse,
                      "POLYGONS: polygon " +
                          std::to_string(g.poly_tri_cell.empty() ? t : g.poly_tri_cell[t]) +
                          " refers to point " + std::to_string(tris[t][c]) + ", but there are " +
                          std::to_string(n) + " points",
                      g.polys_where);
    tris.reserve(tri_count);
    if (need_keep) {
      keep.reserve(tri_count);
      for (std::size_t t = 0; t < tris.size(); ++t)
        keep.push_back(std::uint32_t(poly0 + (g.poly_tri_cell.empty() ? t : g.poly_tri_cell[t])));
    }
    g.poly_tri_cell = {};
    for (std::size_t c = 0; c < g.polys.count(); ++c)
      triangulate_fan(g.polys.conn.data() + g.polys.offsets[c],
                      g.polys.offsets[c + 1] - g.polys.offsets[c], std::uint32_t(poly0 + c), tris,
                      keep);
    g.polys = CellBlock{};
    for (std::size_t c = 0; c < g.strips.count(); ++c) {
      const std::uint32_t* v = g.strips.conn.data() + g.strips.offsets[c];
      const std::size_t k = g.strips.offsets[c + 1] - g.strips.offsets[c];
      // Every other triangle of a strip turns the other way: swap two to keep the winding.
      for (std::size_t i = 2; i < k; ++i) {
        tris.push_back(i % 2 ? glm::uvec3(v[i - 1], v[i - 2], v[i])
                             : glm::uvec3(v[i - 2], v[i - 1], v[i]));
        keep.push_back(std::uint32_t(strip0 + c));
      }
    }
    if (g.lines.count() + g.verts.count() > 0)
      report.notes.push_back("vertices and lines beside the polygons are not read");
    PolygonObject p;
    p.positions = g.points;
    p.triangles = Array<glm::uvec3>(std::move(tris));
    return p;
  }
  if (g.lines.count() > 0) {
    LineObject l;
    l.type = LineType::Segment;
    l.positions = g.points;
    auto& conn = l.connections.vector();
    for (std::size_t c = 0; c < g.lines.count(); ++c)
      for (std::uint64_t i = g.lines.offsets[c] + 1; i < g.lines.offsets[c + 1]; ++i) {
        conn.push_back(g.lines.conn[i - 1]);
        conn.push_back(g.lines.conn[i]);
        keep.push_back(std::uint32_t(line0 + c));
      }
    return l;
  }
  PointObject p;
  p.positions = g.points;
  if (g.verts.count() == 0) report.notes.push_back("no cells: read as points");
  return p;
}

}  // namespace tsubu::io::vtk
