// VTK legacy files for every tsubu object (classic CELLS layout, readable by
// every VTK version; binary is big-endian as the format requires).
#include <sstream>

#include "io/output_file.hpp"
#include "tsubu/io/exporter.hpp"

namespace tsubu {

namespace {

using io::OutputFile;

class VtkWriter {
 public:
  VtkWriter(OutputFile& f, WriteEncoding e) : f_(f), ascii_(e == WriteEncoding::Ascii) {}

  void header(const char* dataset) {
    f_.text("# vtk DataFile Version 3.0\ntsubu\n");
    f_.text(ascii_ ? "ASCII\n" : "BINARY\n");
    f_.text(std::string("DATASET ") + dataset + "\n");
  }
  template <class T>
  void values(const T* v, std::size_t n, std::size_t per_line) {
    if (!ascii_) {
      f_.put_array(v, n, true);
      f_.text("\n");
      return;
    }
    std::string line;
    for (std::size_t i = 0; i < n; ++i) {
      if constexpr (std::is_floating_point_v<T>)
        line += io::format_number(v[i]);
      else
        line += std::to_string(+v[i]);
      line += (i + 1) % per_line == 0 || i + 1 == n ? '\n' : ' ';
      if (line.size() > 60000) {
        f_.text(line);
        line.clear();
      }
    }
    f_.text(line);
  }
  void points(const Array<glm::vec3>& p) {
    f_.text("POINTS " + std::to_string(p.size()) + " float\n");
    values(reinterpret_cast<const float*>(p.data()), p.size() * 3, 3);
  }
  // Cells in the classic layout: "count i0 i1 ..." per cell.
  void cells(const char* key, std::size_t n, std::size_t per, const std::uint32_t* ids) {
    std::vector<std::int32_t> list;
    list.reserve(n * (per + 1));
    for (std::size_t c = 0; c < n; ++c) {
      list.push_back(std::int32_t(per));
      for (std::size_t j = 0; j < per; ++j) list.push_back(std::int32_t(ids[c * per + j]));
    }
    f_.text(std::string(key) + " " + std::to_string(n) + " " + std::to_string(list.size()) + "\n");
    values(list.data(), list.size(), per + 1);
  }
  void value_array(const char* name, const ValueArray& v, int veclen) {
    std::visit(
        [&](const auto& a) {
          using T = typename std::decay_t<decltype(a)>::value_type;
          const char* type = std::is_same_v<T, std::uint8_t>    ? "unsigned_char"
                             : std::is_same_v<T, std::int16_t>  ? "short"
                             : std::is_same_v<T, std::uint16_t> ? "unsigned_short"
                             : std::is_same_v<T, std::int32_t>  ? "int"
                             : std::is_same_v<T, float>         ? "float"
                                                                : "double";
          if (veclen == 3)
            f_.text(std::string("VECTORS ") + name + " " + type + "\n");
          else
            f_.text(std::string("SCALARS ") + name + " " + type + " 1\nLOOKUP_TABLE default\n");
          values(a.data(), a.size(), veclen == 3 ? 3 : 9);
        },
        v.variant());
  }
  void colours(const Array<glm::u8vec3>& c) {
    f_.text("COLOR_SCALARS colors 3\n");
    if (!ascii_) {
      values(reinterpret_cast<const std::uint8_t*>(c.data()), c.size() * 3, 3);
      return;
    }
    std::vector<float> f(c.size() * 3);
    for (std::size_t i = 0; i < f.size(); ++i)
      f[i] = float(reinterpret_cast<const std::uint8_t*>(c.data())[i]) / 255.0f;
    values(f.data(), f.size(), 3);
  }
  void normals(const Array<glm::vec3>& n) {
    f_.text("NORMALS normals float\n");
    values(reinterpret_cast<const float*>(n.data()), n.size() * 3, 3);
  }
  void text(const std::string& s) { f_.text(s); }

 private:
  OutputFile& f_;
  bool ascii_;
};

std::uint8_t vtk_type(CellType t) {
  switch (t) {
    case CellType::Tetrahedra:
      return 10;
    case CellType::QuadraticTetrahedra:
      return 24;
    case CellType::Hexahedra:
      return 12;
    case CellType::QuadraticHexahedra:
      return 25;
    case CellType::Pyramid:
      return 14;
    case CellType::Prism:
      return 13;
    case CellType::Mixed:
      return 0;
  }
  return 0;
}

void write_object(VtkWriter& w, const PointObject& p) {
  w.header("POLYDATA");
  w.points(p.positions);
  std::vector<std::uint32_t> ids(p.positions.size());
  for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = std::uint32_t(i);
  w.cells("VERTICES", ids.size(), 1, ids.data());
  if (!p.colors.empty() || !p.normals.empty())
    w.text("POINT_DATA " + std::to_string(p.positions.size()) + "\n");
  if (!p.colors.empty()) w.colours(p.colors);
  if (!p.normals.empty()) w.normals(p.normals);
}

void write_object(VtkWriter& w, const LineObject& l) {
  w.header("POLYDATA");
  w.points(l.positions);
  // Every line type as segments: one 2-point line per segment.
  std::vector<std::uint32_t> seg;
  auto chain = [&](auto at, std::size_t n) {
    for (std::size_t i = 1; i < n; ++i) {
      seg.push_back(at(i - 1));
      seg.push_back(at(i));
    }
  };
  switch (l.type) {
    case LineType::Strip:
      chain([](std::size_t i) { return std::uint32_t(i); }, l.positions.size());
      break;
    case LineType::Uniline:
      chain([&](std::size_t i) { return l.connections[i]; }, l.connections.size());
      break;
    case LineType::Polyline:
      for (std::size_t k = 0; k + 1 < l.connections.size(); k += 2)
        for (std::uint32_t i = l.connections[k]; i < l.connections[k + 1]; ++i) {
          seg.push_back(i);
          seg.push_back(i + 1);
        }
      break;
    case LineType::Segment:
      seg.assign(l.connections.begin(), l.connections.end());
      break;
  }
  w.cells("LINES", seg.size() / 2, 2, seg.data());
  if (l.color_binding == ColorBinding::Vertex && !l.colors.empty()) {
    w.text("POINT_DATA " + std::to_string(l.positions.size()) + "\n");
    w.colours(l.colors);
  }
}

void write_object(VtkWriter& w, const PolygonObject& p) {
  w.header("POLYDATA");
  w.points(p.positions);
  w.cells("POLYGONS", p.triangles.size(), 3,
          reinterpret_cast<const std::uint32_t*>(p.triangles.data()));
  const bool vc = p.color_binding == ColorBinding::Vertex && !p.colors.empty();
  const bool vn = p.normal_binding == NormalBinding::Vertex && !p.normals.empty();
  if (vc || vn) w.text("POINT_DATA " + std::to_string(p.positions.size()) + "\n");
  if (vc) w.colours(p.colors);
  if (vn) w.normals(p.normals);
  const bool fc = p.color_binding == ColorBinding::Primitive && !p.colors.empty();
  const bool fn = p.normal_binding == NormalBinding::Face && !p.normals.empty();
  if (fc || fn) w.text("CELL_DATA " + std::to_string(p.triangles.size()) + "\n");
  if (fc) w.colours(p.colors);
  if (fn) w.normals(p.normals);
}

void write_object(VtkWriter& w, const StructuredVolumeObject& s) {
  std::ostringstream dims;
  dims << "DIMENSIONS " << s.dims.x << " " << s.dims.y << " " << s.dims.z << "\n";
  if (s.grid == GridType::Uniform) {
    w.header("STRUCTURED_POINTS");
    w.text(dims.str());
    w.text("ORIGIN " + io::format_number(s.origin.x) + " " + io::format_number(s.origin.y) + " " +
           io::format_number(s.origin.z) + "\n");
    w.text("SPACING " + io::format_number(s.spacing.x) + " " + io::format_number(s.spacing.y) +
           " " + io::format_number(s.spacing.z) + "\n");
  } else if (s.grid == GridType::Rectilinear) {
    w.header("RECTILINEAR_GRID");
    w.text(dims.str());
    for (int a = 0; a < 3; ++a) {
      w.text(std::string(1, char('X' + a)) + "_COORDINATES " + std::to_string(s.coords[a].size()) +
             " float\n");
      w.values(s.coords[a].data(), s.coords[a].size(), 9);
    }
  } else {
    w.header("STRUCTURED_GRID");
    w.text(dims.str());
    w.points(s.points);
  }
  w.text("POINT_DATA " + std::to_string(s.node_count()) + "\n");
  w.value_array("values", s.values, s.veclen);
}

void write_object(VtkWriter& w, const UnstructuredVolumeObject& u) {
  w.header("UNSTRUCTURED_GRID");
  w.points(u.positions);
  const std::size_t n = u.cell_count();
  std::vector<std::int32_t> list;
  list.reserve(u.connectivity.size() + n);
  for (std::size_t c = 0; c < n; ++c) {
    const auto cell = u.cell(c);
    list.push_back(std::int32_t(cell.size()));
    for (auto i : cell) list.push_back(std::int32_t(i));
  }
  w.text("CELLS " + std::to_string(n) + " " + std::to_string(list.size()) + "\n");
  w.values(list.data(), list.size(), 11);
  std::vector<std::int32_t> types(n);
  for (std::size_t c = 0; c < n; ++c) types[c] = vtk_type(u.type_of(c));
  w.text("CELL_TYPES " + std::to_string(n) + "\n");
  w.values(types.data(), n, 1);
  if (!u.values.empty()) {
    w.text("POINT_DATA " + std::to_string(u.node_count()) + "\n");
    w.value_array("values", u.values, u.veclen);
  }
  if (!u.cell_values.empty()) {
    w.text("CELL_DATA " + std::to_string(n) + "\n");
    w.value_array("cell_values", u.cell_values, u.veclen);
  }
}

}  // namespace

void write_vtk_legacy(const std::string& path, const Object& object, WriteEncoding encoding) {
  if (auto e = validate(object))
    throw Error(ErrorKind::InvalidObject, "cannot write an invalid object: " + e->message());
  OutputFile f(path);
  VtkWriter w(f, encoding);
  std::visit([&](const auto& o) { write_object(w, o); }, object);
  f.commit();
}

}  // namespace tsubu
