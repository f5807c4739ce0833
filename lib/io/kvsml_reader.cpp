// KVSML, KVS's XML format (read as KVS's kvs::KVSML*Object classes write it):
//   <KVSML><Object type="StructuredVolumeObject">
//     <StructuredVolumeObject resolution="nx ny nz" grid_type="uniform|rectilinear|curvilinear">
//       <Node><Value veclen="1"><DataArray type="float">...</DataArray></Value>
//             <Coord><DataArray .../></Coord></Node>
//   <UnstructuredVolumeObject cell_type="tetrahedra|hexahedra|point">
//     <Node nnodes="n"><Value veclen><DataArray/></Value><Coord><DataArray/></Coord></Node>
//     <Cell ncells="m"><Connection><DataArray/></Connection></Cell>
// A <DataArray> holds its values as text (separated by blanks or commas) or names
// an external file (file=, relative to the .kvsml; format="ascii|binary";
// endian="little|big", little by default). Types: char, uchar, short, ushort,
// int, uint, float, double. Parsed by pugixml; errors name the element path.
#include <algorithm>
#include <filesystem>
#include <sstream>

#include "io/import_support.hpp"
#include "io/kvsml.hpp"
#include "io/readers.hpp"

namespace tsubu::io {

namespace {

using vtkxml::Context;
using vtkxml::fail;

std::optional<ScalarKind> kvsml_kind(std::string_view t) {
  if (t == "char") return ScalarKind::I8;
  if (t == "uchar" || t == "unsigned char") return ScalarKind::U8;
  if (t == "short") return ScalarKind::I16;
  if (t == "ushort" || t == "unsigned short") return ScalarKind::U16;
  if (t == "int") return ScalarKind::I32;
  if (t == "uint" || t == "unsigned int") return ScalarKind::U32;
  if (t == "float") return ScalarKind::F32;
  if (t == "double") return ScalarKind::F64;
  return std::nullopt;
}

class KvsmlReader {
 public:
  KvsmlReader(InputStream& in, const ImportOptions& o)
      : c_{in, {}, Encoding::Little, false, false, {}, {}}, opt_(o) {}
  ImportResult read();

 private:
  pugi::xml_node child(pugi::xml_node parent, const char* name) const {
    return kvsml::child(c_, parent, name);
  }
  std::uint64_t count(pugi::xml_node n, const char* attr) const {
    return kvsml::count(c_, n, attr);
  }
  ValueArray values(pugi::xml_node parent, std::uint64_t n, std::string& file_type) {
    return kvsml::values(c_, parent, n, file_type);
  }
  Array<glm::vec3> coords(pugi::xml_node node, std::uint64_t n) {
    return kvsml::coords(c_, node, n);
  }
  Object structured(pugi::xml_node v, std::vector<DataArray>& arrays);
  Object unstructured(pugi::xml_node v, std::vector<DataArray>& arrays);
  void node_values(pugi::xml_node node, std::uint64_t n, std::vector<DataArray>& arrays);

  Context c_;
  const ImportOptions& opt_;
  ArrayStorage<char> xml_;
  pugi::xml_document doc_;
  ImportReport report_;
};

}  // namespace

namespace kvsml {

pugi::xml_node child(const Context& c, pugi::xml_node parent, const char* name) {
  const pugi::xml_node n = parent.child(name);
  if (!n) fail(c, parent, std::string("expected a <") + name + "> element");
  return n;
}

std::uint64_t count(const Context& c, pugi::xml_node n, const char* attr) {
  const char* t = n.attribute(attr).value();
  std::uint64_t v = 0;
  if (!parse_number(std::string_view(t), v))
    fail(c, n, std::string(attr) + ": expected a non-negative integer, got '" + t + "'");
  return v;
}

ValueArray values(Context& c, pugi::xml_node parent, std::uint64_t n, std::string& file_type,
                  std::optional<ScalarKind> fallback) {
  const pugi::xml_node a = child(c, parent, "DataArray");
  file_type = a.attribute("type").value();
  auto kind = kvsml_kind(file_type);
  if (!kind && file_type.empty() && fallback) {
    kind = fallback;
    file_type = std::string(to_string(*fallback));
  }
  if (!kind)
    fail(c, a,
         "unknown type '" + file_type +
             "'; expected char, uchar, short, ushort, int, uint, float or double");
  std::string what = parent.name();
  what.insert(0, 1, '<');
  what.append("> data");
  const std::string file = a.attribute("file").value();
  if (file.empty()) {
    std::string text = a.child_value();
    std::replace(text.begin(), text.end(), ',', ' ');
    InputStream mem = InputStream::from_memory(c.in.name(), text.data(), text.size());
    try {
      return read_value_array(mem, Encoding::Ascii, *kind, std::size_t(n), what);
    } catch (const Error& e) {
      fail(c, a, e.message() + " (in the element's text)", e.kind());
    }
  }
  const std::string format = a.attribute("format").value();
  const std::string endian = a.attribute("endian").value();
  if (format != "ascii" && format != "binary")
    fail(c, a, "an external DataArray needs format=\"ascii\" or \"binary\", got '" + format + "'");
  if (!endian.empty() && endian != "little" && endian != "big")
    fail(c, a, "endian: expected little or big, got '" + endian + "'");
  const std::filesystem::path p(file);
  const std::string path =
      p.is_absolute() ? file : (std::filesystem::path(c.in.name()).parent_path() / p).string();
  InputStream ext = InputStream::open_file(path);
  const Encoding enc = format == "ascii" ? Encoding::Ascii
                       : endian == "big" ? Encoding::Big
                                         : Encoding::Little;
  return read_value_array(ext, enc, *kind, std::size_t(n), what);
}

std::optional<std::vector<double>> data_value(const Context& c, pugi::xml_node parent,
                                              std::size_t n) {
  const pugi::xml_node d = parent.child("DataValue");
  if (!d) return std::nullopt;
  std::string text = d.child_value();
  std::replace(text.begin(), text.end(), ',', ' ');
  std::istringstream ss(text);
  std::vector<double> v;
  for (std::string w; ss >> w;) {
    double x = 0;
    if (!parse_number(std::string_view(w), x) || !std::isfinite(x))
      fail(c, d, "expected finite numbers, got '" + w.substr(0, 40) + "'");
    v.push_back(x);
  }
  if (v.size() != n)
    fail(c, d,
         "expected " + std::to_string(n) + " number" + (n == 1 ? "" : "s") + ", got " +
             std::to_string(v.size()));
  return v;
}

Array<glm::vec3> coords(Context& c, pugi::xml_node node, std::uint64_t n) {
  const pugi::xml_node e = child(c, node, "Coord");
  std::string type;
  const ValueArray v = values(c, e, checked_mul(c.in, n, 3, "coordinates"), type, ScalarKind::F32);
  Array<glm::vec3> p(static_cast<std::size_t>(n), Uninitialized{});
  for (std::size_t i = 0; i < p.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      const double d = v.at(3 * i + std::size_t(k));
      p[i][k] = std::abs(d) <= 3.0e38 ? float(d) : std::numeric_limits<float>::quiet_NaN();
    }
  check_finite_positions(p, vtkxml::where(c, e), "node");
  return p;
}

}  // namespace kvsml

namespace {

void KvsmlReader::node_values(pugi::xml_node node, std::uint64_t n,
                              std::vector<DataArray>& arrays) {
  const pugi::xml_node v = node.child("Value");
  if (!v) return;
  const std::uint64_t veclen = count(v, "veclen");
  if (veclen < 1 || veclen > 1024) fail(c_, v, "veclen must be 1 to 1024");
  DataArray a;
  a.name = v.attribute("label").value();
  if (a.name.empty()) a.name = "value";
  a.components = int(veclen);
  a.values = values(v, checked_mul(c_.in, n, veclen, "values"), a.file_type);
  arrays.push_back(std::move(a));
}

Object KvsmlReader::structured(pugi::xml_node v, std::vector<DataArray>& arrays) {
  glm::uvec3 dims;
  {
    std::istringstream ss(v.attribute("resolution").value());
    for (int a = 0; a < 3; ++a) {
      std::int64_t d = 0;
      if (!(ss >> d) || d < 1 || d > (1 << 30))
        fail(c_, v,
             "resolution: expected three positive integers, got '" +
                 std::string(v.attribute("resolution").value()) + "'");
      dims[a] = unsigned(d);
    }
  }
  const std::uint64_t n =
      checked_mul(c_.in, checked_mul(c_.in, dims.x, dims.y, "resolution"), dims.z, "resolution");
  std::string grid = v.attribute("grid_type").value();
  if (grid.empty()) grid = "uniform";
  StructuredVolumeObject s;
  s.dims = dims;
  const pugi::xml_node node = child(v, "Node");
  if (grid == "uniform") {
    s.grid = GridType::Uniform;
  } else if (grid == "rectilinear") {
    s.grid = GridType::Rectilinear;
    std::string type;
    const ValueArray c =
        values(child(node, "Coord"), std::uint64_t(dims.x) + dims.y + dims.z, type);
    std::size_t at = 0;
    for (int a = 0; a < 3; ++a) {
      Array<float> axis(dims[a]);
      for (std::size_t i = 0; i < dims[a]; ++i) {
        axis[i] = float(c.at(at + i));
        if (!std::isfinite(axis[i]) || (i && !(axis[i] > axis[i - 1])))
          fail(c_, node.child("Coord"),
               "the coordinates of axis " + std::to_string(a) + " must be finite and increase");
      }
      at += dims[a];
      s.coords[a] = axis;
    }
  } else if (grid == "curvilinear") {
    s.grid = GridType::Curvilinear;
    s.points = coords(node, n);
  } else {
    fail(c_, v, "grid_type: expected uniform, rectilinear or curvilinear, got '" + grid + "'");
  }
  node_values(child(v, "Node"), n, arrays);
  if (arrays.empty() || (arrays[0].components != 1 && arrays[0].components != 3))
    fail(c_, node, "a structured volume needs a <Value> of veclen 1 or 3");
  report_.cells = std::size_t(std::max(dims.x, 2u) - 1) * (std::max(dims.y, 2u) - 1) *
                  (std::max(dims.z, 2u) - 1);
  return s;
}

Object KvsmlReader::unstructured(pugi::xml_node v, std::vector<DataArray>& arrays) {
  const std::string type = v.attribute("cell_type").value();
  const pugi::xml_node node = child(v, "Node");
  const std::uint64_t n = count(node, "nnodes");
  if (n > std::numeric_limits<std::uint32_t>::max())
    fail(c_, node, "more than 2^32-1 nodes are not supported", ErrorKind::Unsupported);
  Array<glm::vec3> p = coords(node, n);
  node_values(node, n, arrays);
  if (type == "point") {
    PointObject pts;
    pts.positions = p;
    return pts;
  }
  // VTK node i of a cell is KVS node order[i]. KVS's cells are defined by their
  // interpolation functions (kvs::QuadraticTetrahedralCell, HexahedralCell,
  // QuadraticHexahedralCell, PyramidalCell, PrismaticCell): each node's local
  // coordinates, matched here to the same point of VTK's parametric cell
  // (vtkQuadraticTetra, vtkHexahedron, vtkQuadraticHexahedron, vtkPyramid,
  // vtkWedge). KVS hexahedra and prisms list the r = 1 face first, VTK the
  // r = 0 face; a KVS pyramid starts at its apex, VTK's ends there. A linear
  // tetrahedron is copied as it is (any order of its 4 nodes is the same cell).
  static constexpr int kTet[4] = {0, 1, 2, 3};
  static constexpr int kQuadTet[10] = {0, 1, 3, 2, 4, 9, 6, 5, 7, 8};
  static constexpr int kHex[8] = {4, 5, 6, 7, 0, 1, 2, 3};
  static constexpr int kQuadHex[20] = {4,  5,  6, 7, 0,  1,  2,  3,  12, 13,
                                       14, 15, 8, 9, 10, 11, 16, 17, 18, 19};
  static constexpr int kPyramid[5] = {1, 2, 3, 4, 0};
  static constexpr int kPrism[6] = {3, 4, 5, 0, 1, 2};
  CellType ct;
  const int* order = nullptr;
  if (type == "tetrahedra") {
    ct = CellType::Tetrahedra;
    order = kTet;
  } else if (type == "quadratic tetrahedra") {
    ct = CellType::QuadraticTetrahedra;
    order = kQuadTet;
  } else if (type == "hexahedra") {
    ct = CellType::Hexahedra;
    order = kHex;
  } else if (type == "quadratic hexahedra") {
    ct = CellType::QuadraticHexahedra;
    order = kQuadHex;
  } else if (type == "pyramid") {
    ct = CellType::Pyramid;
    order = kPyramid;
  } else if (type == "prism") {
    ct = CellType::Prism;
    order = kPrism;
  } else {
    fail(c_, v,
         "unknown cell_type '" + type +
             "'; expected tetrahedra, quadratic tetrahedra, hexahedra, quadratic hexahedra, "
             "pyramid, prism or point");
  }
  const pugi::xml_node cell = child(v, "Cell");
  const std::uint64_t m = count(cell, "ncells");
  const std::uint64_t k = std::uint64_t(nodes_per_cell(ct));
  const pugi::xml_node conn = child(cell, "Connection");
  std::string ctype;
  const ValueArray ids =
      kvsml::values(c_, conn, checked_mul(c_.in, m, k, "connectivity"), ctype, ScalarKind::U32);
  Array<std::uint32_t> c(ids.size(), Uninitialized{});
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const double d = ids.at(i);
    if (!(d >= 0 && d < double(n)) || d != std::floor(d))
      fail(c_, conn,
           "cell " + std::to_string(i / k) + " refers to node " + kvsml::number_text(d) +
               ", but there are " + std::to_string(n) + " nodes");
    const std::size_t cell_start = i / k * k;
    c[cell_start + std::size_t(std::find(order, order + k, int(i - cell_start)) - order)] =
        std::uint32_t(d);
  }
  UnstructuredVolumeObject u;
  u.cell_type = ct;
  u.positions = p;
  u.connectivity = c;
  return u;
}

ImportResult KvsmlReader::read() {
  // The whole file in one read, parsed in place (no second copy).
  xml_.resize(std::size_t(c_.in.remaining()));
  xml_.resize(c_.in.read_some(xml_.data(), xml_.size()));
  c_.xml = std::string_view(xml_.data(), xml_.size());
  const pugi::xml_parse_result ok = doc_.load_buffer_inplace(xml_.data(), xml_.size());
  if (!ok) {
    const std::size_t off =
        std::size_t(std::clamp<std::ptrdiff_t>(ok.offset, 0, std::ptrdiff_t(xml_.size())));
    throw Error(
        ErrorKind::Parse, std::string("not well-formed XML: ") + ok.description(),
        file_location(c_.in.name(), off,
                      1 + std::count(xml_.begin(), xml_.begin() + std::ptrdiff_t(off), '\n')));
  }
  const pugi::xml_node root = doc_.child("KVSML");
  if (!root) fail(c_, doc_.first_child(), "expected the root element <KVSML>");
  const pugi::xml_node object = child(root, "Object");
  const std::string type = object.attribute("type").value();
  std::vector<DataArray> arrays;
  Object obj;
  if (type == "StructuredVolumeObject")
    obj = structured(child(object, "StructuredVolumeObject"), arrays);
  else if (type == "UnstructuredVolumeObject")
    obj = unstructured(child(object, "UnstructuredVolumeObject"), arrays);
  else if (type == "PointObject")
    obj = kvsml::point_object(c_, child(object, "PointObject"), report_);
  else if (type == "LineObject")
    obj = kvsml::line_object(c_, child(object, "LineObject"), report_);
  else if (type == "PolygonObject")
    obj = kvsml::polygon_object(c_, child(object, "PolygonObject"), report_);
  else
    fail(c_, object,
         "Object type '" + type +
             "' is not supported; expected StructuredVolumeObject, UnstructuredVolumeObject, "
             "PointObject, LineObject or PolygonObject",
         ErrorKind::Unsupported);
  const ErrorLocation w = vtkxml::where(c_, object);
  attach_arrays(obj, arrays, opt_, report_, w);
  return finish_import(std::move(obj), std::move(report_), w);
}

}  // namespace

ImportResult read_kvsml(InputStream& in, const ImportOptions& options) {
  KvsmlReader r(in, options);
  return r.read();
}

}  // namespace tsubu::io
