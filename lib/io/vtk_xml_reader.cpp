// VTK XML datasets: ImageData (.vti), UnstructuredGrid (.vtu), PolyData (.vtp),
// one <Piece> each. The XML is parsed by pugixml; raw appended data (binary
// bytes after "<AppendedData encoding="raw"> _", not XML) is left out of the
// parse and read from the file at each array's offset. Cells go through the
// legacy reader's assembly (lib/io/vtk_legacy_cells.cpp): the same cell types,
// skipping of lower-dimensional cells and cell-array bookkeeping.
#include <algorithm>
#include <cstring>
#include <sstream>

#include "io/readers.hpp"
#include "io/vtk_legacy.hpp"
#include "io/vtk_xml.hpp"

namespace tsubu::io {

namespace {

using vtkxml::Context;
using vtkxml::fail;

constexpr std::string_view kAppended = "<AppendedData";

// Reads the file up to the end of the <AppendedData ...> start tag, or all of it.
// Returns the position of that tag's '>' in `xml` (npos: no appended section).
// `xml` is ArrayStorage with the whole file's room reserved: a text file of
// hundreds of MB (base64 data) is read without regrowing, zero-filling or small
// pages, and pugixml parses it in place (no second copy).
std::size_t load_xml(InputStream& in, ArrayStorage<char>& xml) {
  xml.reserve(std::size_t(in.remaining()) + 1);
  std::size_t searched = 0;
  std::size_t tag = std::string::npos;
  for (;;) {
    const std::size_t at = xml.size();
    xml.resize(at + (1 << 16));
    xml.resize(at + in.read_some(xml.data() + at, 1 << 16));
    const bool end = xml.size() == at;
    const std::string_view v(xml.data(), xml.size());
    if (tag == std::string::npos) {
      tag = v.find(kAppended, searched);
      searched = v.size() >= kAppended.size() ? v.size() - kAppended.size() : 0;
    }
    if (tag != std::string::npos) {
      const std::size_t gt = v.find('>', tag);
      if (gt != std::string::npos) return gt;
    }
    if (end) return std::string::npos;
  }
}

// Reads the rest of the stream onto the end of xml.
void load_rest(InputStream& in, ArrayStorage<char>& xml) {
  const std::size_t at = xml.size();
  xml.resize(at + std::size_t(in.remaining()));
  xml.resize(at + in.read_some(xml.data() + at, xml.size() - at));
}

std::vector<double> numbers(const Context& c, pugi::xml_node n, const char* attr, std::size_t count,
                            bool required) {
  const pugi::xml_attribute a = n.attribute(attr);
  if (!a) {
    if (required) fail(c, n, std::string("expected the attribute ") + attr);
    return {};
  }
  std::vector<double> v;
  std::istringstream ss(a.value());
  for (std::string w; ss >> w;) {
    double d = 0;
    if (!parse_number(std::string_view(w), d) || !std::isfinite(d))
      fail(c, n, std::string(attr) + ": expected finite numbers, got '" + w + "'");
    v.push_back(d);
  }
  if (v.size() != count)
    fail(c, n,
         std::string(attr) + ": expected " + std::to_string(count) + " numbers, got " +
             std::to_string(v.size()));
  return v;
}

std::uint64_t count_attr(const Context& c, pugi::xml_node n, const char* attr) {
  const char* t = n.attribute(attr).value();
  std::uint64_t v = 0;
  if (!*t) return 0;
  if (!parse_number(std::string_view(t), v))
    fail(c, n, std::string(attr) + ": expected a non-negative integer, got '" + t + "'");
  return v;
}

ScalarKind kind_of(const Context& c, pugi::xml_node a) {
  const char* t = a.attribute("type").value();
  const auto k = vtkxml::scalar_kind(t);
  if (!k)
    fail(c, a,
         std::string("unknown data type '") + t +
             "'; expected Int8, UInt8, Int16, UInt16, Int32, UInt32, Int64, UInt64, Float32 or "
             "Float64");
  return *k;
}

int components_of(const Context& c, pugi::xml_node a) {
  const std::uint64_t k =
      a.attribute("NumberOfComponents") ? count_attr(c, a, "NumberOfComponents") : 1;
  if (k < 1 || k > 1024)
    fail(c, a, "NumberOfComponents must be 1 to 1024, got " + std::to_string(k));
  return int(k);
}

// The <DataArray Name="name"> child (the only one when name is empty).
pugi::xml_node array_named(const Context& c, pugi::xml_node parent, const char* name,
                           const char* parent_name) {
  if (!parent) fail(c, parent, std::string("expected a <") + parent_name + "> element");
  for (pugi::xml_node a : parent.children("DataArray"))
    if (!*name || std::strcmp(a.attribute("Name").value(), name) == 0) return a;
  fail(c, parent,
       std::string("expected a <DataArray") + (*name ? std::string(" Name=\"") + name + "\"" : "") +
           "> in <" + parent_name + ">");
}

template <class T>
ArrayStorage<T> read_ints(Context& c, pugi::xml_node a, std::uint64_t n, const std::string& what) {
  const ScalarKind k = kind_of(c, a);
  if (components_of(c, a) != 1) fail(c, a, what + " must have one component");
  vtkxml::ValueSource src(c, a, k, n);
  // Sized only once ValueSource has checked n against what the data can hold.
  return src.read([&](InputStream& s, Encoding e) {
    if (e == Encoding::Ascii)
      s.require_tokens(n, what);
    else
      s.require(n, size_of(k), what);
    ArrayStorage<T> v(static_cast<std::size_t>(n));
    read_scalars(s, e, k, v.data(), v.size(), what);
    return v;
  });
}

class VtkXmlReader {
 public:
  VtkXmlReader(InputStream& in, const ImportOptions& o)
      : c_{in, {}, Encoding::Little, false, false, {}, {}}, opt_(o) {}
  ImportResult read();

 private:
  void read_arrays(pugi::xml_node parent, Association assoc, std::uint64_t tuples);
  Array<glm::vec3> read_points(pugi::xml_node piece, std::uint64_t n);
  vtk::CellBlock read_cells(pugi::xml_node piece, const char* parent_name, std::uint64_t n);
  glm::uvec3 piece_dims(pugi::xml_node ds, pugi::xml_node piece, std::vector<double>& ext);
  void structured_arrays(pugi::xml_node piece, glm::uvec3 dims);
  Object image(pugi::xml_node ds, pugi::xml_node piece);
  Object rectilinear(pugi::xml_node ds, pugi::xml_node piece);
  Object structured_grid(pugi::xml_node ds, pugi::xml_node piece);
  Object unstructured(pugi::xml_node piece, std::vector<std::uint32_t>& keep);
  Object unstructured_pieces(pugi::xml_node ds, std::vector<std::uint32_t>& keep);
  Object polydata(pugi::xml_node piece, std::vector<std::uint32_t>& keep);

  Context c_;
  const ImportOptions& opt_;
  ArrayStorage<char> xml_;
  pugi::xml_document doc_;
  ImportReport report_;
  std::vector<DataArray> arrays_;
};

void VtkXmlReader::read_arrays(pugi::xml_node parent, Association assoc, std::uint64_t tuples) {
  if (!parent) return;
  for (pugi::xml_node a : parent.children("DataArray")) {
    DataArray d;
    d.name = a.attribute("Name").value();
    if (d.name.empty()) d.name = "array" + std::to_string(arrays_.size());
    d.association = assoc;
    d.file_type = a.attribute("type").value();
    if (d.file_type == "String" || d.file_type == "Bit") {  // nothing an object can hold
      report_.notes.push_back("skipped the array '" + d.name + "' of type " + d.file_type);
      continue;
    }
    const ScalarKind kind = kind_of(c_, a);
    d.components = components_of(c_, a);
    for (auto [attr, role] : {std::pair{"Normals", ArrayRole::Normals},
                              {"Vectors", ArrayRole::Vectors},
                              {"Tensors", ArrayRole::Tensors},
                              {"TCoords", ArrayRole::TexCoords}})
      if (d.name == parent.attribute(attr).value()) d.role = role;
    const std::uint64_t n = checked_mul(c_.in, tuples, std::uint64_t(d.components), d.name);
    d.values = vtkxml::read_values(c_, a, kind, n, "array '" + d.name + "'");
    arrays_.push_back(std::move(d));
  }
}

Array<glm::vec3> VtkXmlReader::read_points(pugi::xml_node piece, std::uint64_t n) {
  if (!piece.child("Points")) fail(c_, piece, "expected a <Points> element");
  const pugi::xml_node a = array_named(c_, piece.child("Points"), "", "Points");
  if (components_of(c_, a) != 3) fail(c_, a, "points must have 3 components");
  if (n > std::numeric_limits<std::uint32_t>::max())
    fail(c_, piece, "more than 2^32-1 points are not supported", ErrorKind::Unsupported);
  const ScalarKind k = kind_of(c_, a);
  vtkxml::ValueSource src(c_, a, k, n * 3);
  Array<glm::vec3> p = src.read([&](InputStream& s, Encoding e) {
    if (e == Encoding::Ascii)
      s.require_tokens(n * 3, "point coordinates");
    else
      s.require(n * 3, size_of(k), "point coordinates");
    Array<glm::vec3> out(static_cast<std::size_t>(n), Uninitialized{});
    read_scalars(s, e, k, reinterpret_cast<float*>(out.data()), std::size_t(n) * 3, "Points");
    return out;
  });
  check_finite_positions(p, vtkxml::where(c_, a), "point");
  return p;
}

// <Cells>, <Polys> ...: connectivity and offsets (each cell's end), n cells.
vtk::CellBlock VtkXmlReader::read_cells(pugi::xml_node piece, const char* parent_name,
                                        std::uint64_t n) {
  vtk::CellBlock b;
  if (n == 0) return b;
  const pugi::xml_node parent = piece.child(parent_name);
  if (!parent)
    fail(c_, piece,
         "expected a <" + std::string(parent_name) + "> element for " + std::to_string(n) +
             " cells");
  b.present = true;
  b.where = vtkxml::where(c_, parent);
  const pugi::xml_node off = array_named(c_, parent, "offsets", parent_name);
  const ArrayStorage<std::uint64_t> ends = read_ints<std::uint64_t>(c_, off, n, "offsets");
  const std::uint64_t size = ends.back();
  std::uint64_t prev = 0;
  for (std::size_t i = 0; i < ends.size(); ++i) {
    if (ends[i] < prev)
      fail(c_, off,
           "offsets[" + std::to_string(i) + "] = " + std::to_string(ends[i]) +
               " is smaller than the one before (" + std::to_string(prev) + ")");
    prev = ends[i];
  }
  const pugi::xml_node conn = array_named(c_, parent, "connectivity", parent_name);
  b.conn = read_ints<std::uint32_t>(c_, conn, size, "connectivity");
  b.offsets.reserve(ends.size() + 1);
  b.offsets.insert(b.offsets.end(), ends.begin(), ends.end());
  return b;
}

glm::uvec3 VtkXmlReader::piece_dims(pugi::xml_node ds, pugi::xml_node piece,
                                    std::vector<double>& ext) {
  const std::vector<double> whole = numbers(c_, ds, "WholeExtent", 6, true);
  ext = numbers(c_, piece, "Extent", 6, false);
  if (ext.empty()) ext = whole;
  glm::uvec3 dims;
  for (int a = 0; a < 3; ++a) {
    const double d = ext[std::size_t(2 * a + 1)] - ext[std::size_t(2 * a)] + 1;
    if (!(d >= 1 && d <= double(1 << 30)) ||
        ext[std::size_t(2 * a)] != std::floor(ext[std::size_t(2 * a)]))
      fail(c_, piece, "Extent must give integer ranges with max >= min on every axis");
    dims[a] = unsigned(d);
  }
  return dims;
}

void VtkXmlReader::structured_arrays(pugi::xml_node piece, glm::uvec3 dims) {
  const std::uint64_t nodes =
      checked_mul(c_.in, checked_mul(c_.in, dims.x, dims.y, "Extent"), dims.z, "Extent");
  std::uint64_t cells = 1;
  for (int a = 0; a < 3; ++a) cells *= std::max(dims[a], 2u) - 1;
  read_arrays(piece.child("PointData"), Association::Point, nodes);
  read_arrays(piece.child("CellData"), Association::Cell, cells);
  report_.cells = std::size_t(cells);
  bool any_point = false;
  for (const auto& a : arrays_)
    any_point |= a.association == Association::Point && (a.components == 1 || a.components == 3);
  if (!any_point)
    fail(c_, piece,
         "a structured volume needs node values: expected <PointData> with a <DataArray> of 1 "
         "or 3 components");
}

Object VtkXmlReader::image(pugi::xml_node ds, pugi::xml_node piece) {
  std::vector<double> ext;
  const glm::uvec3 dims = piece_dims(ds, piece, ext);
  std::vector<double> o = numbers(c_, ds, "Origin", 3, false);
  std::vector<double> s = numbers(c_, ds, "Spacing", 3, false);
  if (o.empty()) o = {0, 0, 0};
  if (s.empty()) s = {1, 1, 1};
  if (!(s[0] > 0 && s[1] > 0 && s[2] > 0)) fail(c_, ds, "Spacing must be positive on every axis");
  const std::vector<double> dir = numbers(c_, ds, "Direction", 9, false);
  for (std::size_t i = 0; i < dir.size(); ++i)
    if (dir[i] != (i % 4 == 0 ? 1.0 : 0.0))
      fail(c_, ds, "only the identity Direction is supported", ErrorKind::Unsupported);
  StructuredVolumeObject v;
  v.grid = GridType::Uniform;
  v.dims = dims;
  for (int a = 0; a < 3; ++a) {
    v.spacing[a] = float(s[std::size_t(a)]);
    v.origin[a] = float(o[std::size_t(a)] + ext[std::size_t(2 * a)] * s[std::size_t(a)]);
  }
  structured_arrays(piece, dims);
  return v;
}

// RectilinearGrid: <Coordinates> holds the x, y and z coordinates of the piece's
// nodes along each axis, in that order, each strictly increasing.
Object VtkXmlReader::rectilinear(pugi::xml_node ds, pugi::xml_node piece) {
  std::vector<double> ext;
  const glm::uvec3 dims = piece_dims(ds, piece, ext);
  const pugi::xml_node coords = piece.child("Coordinates");
  if (!coords) fail(c_, piece, "expected a <Coordinates> element");
  StructuredVolumeObject v;
  v.grid = GridType::Rectilinear;
  v.dims = dims;
  pugi::xml_node a = coords.child("DataArray");
  for (int axis = 0; axis < 3; ++axis, a = a.next_sibling("DataArray")) {
    if (!a)
      fail(c_, coords,
           "expected three <DataArray> (x, y and z coordinates), found " + std::to_string(axis));
    if (components_of(c_, a) != 1) fail(c_, a, "coordinates must have one component");
    const ScalarKind k = kind_of(c_, a);
    vtkxml::ValueSource src(c_, a, k, dims[axis]);
    Array<float> x = src.read([&](InputStream& s, Encoding e) {
      if (e == Encoding::Ascii)
        s.require_tokens(dims[axis], "coordinates");
      else
        s.require(dims[axis], size_of(k), "coordinates");
      Array<float> out(dims[axis], Uninitialized{});
      read_scalars(s, e, k, out.data(), out.size(), "coordinates");
      return out;
    });
    for (std::size_t i = 0; i < x.size(); ++i)
      if (!std::isfinite(x[i]) || (i > 0 && !(x[i] > x[i - 1])))
        fail(c_, a,
             std::string("the ") + char('x' + axis) +
                 " coordinates must be finite and increase strictly (value " + std::to_string(i) +
                 ")");
    v.coords[axis] = x;
  }
  structured_arrays(piece, dims);
  return v;
}

// StructuredGrid: <Points> holds every node, x fastest.
Object VtkXmlReader::structured_grid(pugi::xml_node ds, pugi::xml_node piece) {
  std::vector<double> ext;
  const glm::uvec3 dims = piece_dims(ds, piece, ext);
  StructuredVolumeObject v;
  v.grid = GridType::Curvilinear;
  v.dims = dims;
  const std::uint64_t nodes =
      checked_mul(c_.in, checked_mul(c_.in, dims.x, dims.y, "Extent"), dims.z, "Extent");
  v.points = read_points(piece, nodes);
  structured_arrays(piece, dims);
  return v;
}

Object VtkXmlReader::unstructured(pugi::xml_node piece, std::vector<std::uint32_t>& keep) {
  vtk::Geometry g;
  const std::uint64_t np = count_attr(c_, piece, "NumberOfPoints");
  const std::uint64_t nc = count_attr(c_, piece, "NumberOfCells");
  g.points = read_points(piece, np);
  g.have_points = true;
  g.points_where = vtkxml::where(c_, piece);
  const pugi::xml_node cells = piece.child("Cells");
  g.cells = read_cells(piece, "Cells", nc);
  g.cells.present = true;
  g.cells.where = vtkxml::where(c_, cells ? cells : piece);
  if (nc)
    g.cell_types =
        read_ints<std::uint8_t>(c_, array_named(c_, cells, "types", "Cells"), nc, "types");
  g.have_cell_types = true;
  read_arrays(piece.child("PointData"), Association::Point, np);
  read_arrays(piece.child("CellData"), Association::Cell, nc);
  return vtk::assemble_unstructured(g, report_, keep);
}

namespace {

// Appends b's values to a (the same type: the pieces of one file hold the same arrays).
bool append_values(ValueArray& a, const ValueArray& b) {
  return std::visit(
      [&](auto& x) {
        using A = std::decay_t<decltype(x)>;
        const A* y = std::get_if<A>(&b.variant());
        if (!y) return false;
        x.vector().insert(x.vector().end(), y->begin(), y->end());
        return true;
      },
      a.variant());
}

}  // namespace

// Several <Piece>s of an UnstructuredGrid are one grid: points one after the
// other, each piece's cells refer to its own points (shifted by the points
// before it), arrays joined by name (every piece must hold each array).
Object VtkXmlReader::unstructured_pieces(pugi::xml_node ds, std::vector<std::uint32_t>& keep) {
  vtk::Geometry g;
  g.have_points = true;
  g.points_where = vtkxml::where(c_, ds);
  g.cells.present = true;
  g.cells.where = g.points_where;
  g.have_cell_types = true;
  ArrayStorage<glm::vec3> points;
  std::vector<DataArray> merged;
  std::size_t index = 0;
  for (pugi::xml_node piece : ds.children("Piece")) {
    const std::uint64_t np = count_attr(c_, piece, "NumberOfPoints");
    const std::uint64_t nc = count_attr(c_, piece, "NumberOfCells");
    const Array<glm::vec3> p = read_points(piece, np);
    const std::uint64_t base = points.size();
    if (base + np > std::numeric_limits<std::uint32_t>::max())
      fail(c_, piece, "more than 2^32-1 points are not supported", ErrorKind::Unsupported);
    points.insert(points.end(), p.begin(), p.end());
    const vtk::CellBlock b = read_cells(piece, "Cells", nc);
    if (nc) {
      for (std::size_t i = 0; i < b.conn.size(); ++i) {
        if (b.conn[i] >= np)
          fail(c_, piece.child("Cells"),
               "cell list entry " + std::to_string(i) + " refers to point " +
                   std::to_string(b.conn[i]) + ", but the piece has " + std::to_string(np) +
                   " points");
        g.cells.conn.push_back(b.conn[i] + std::uint32_t(base));
      }
      const std::uint64_t conn_base = g.cells.offsets.back();
      for (std::size_t c = 1; c < b.offsets.size(); ++c)
        g.cells.offsets.push_back(conn_base + b.offsets[c]);
      const auto types = read_ints<std::uint8_t>(
          c_, array_named(c_, piece.child("Cells"), "types", "Cells"), nc, "types");
      g.cell_types.insert(g.cell_types.end(), types.begin(), types.end());
    }
    arrays_.clear();
    read_arrays(piece.child("PointData"), Association::Point, np);
    read_arrays(piece.child("CellData"), Association::Cell, nc);
    if (index == 0) {
      merged = std::move(arrays_);
    } else {
      if (arrays_.size() != merged.size())
        fail(c_, piece,
             "piece " + std::to_string(index) + " holds " + std::to_string(arrays_.size()) +
                 " arrays, the first piece " + std::to_string(merged.size()),
             ErrorKind::Unsupported);
      for (std::size_t k = 0; k < merged.size(); ++k) {
        const DataArray& a = arrays_[k];
        DataArray& m = merged[k];
        if (a.name != m.name || a.association != m.association || a.components != m.components ||
            !append_values(m.values, a.values))
          fail(c_, piece,
               "piece " + std::to_string(index) + "'s array '" + a.name +
                   "' differs from the first piece's '" + m.name +
                   "' (name, point/cell, components or type)",
               ErrorKind::Unsupported);
      }
    }
    ++index;
  }
  arrays_ = std::move(merged);
  g.points = Array<glm::vec3>(std::move(points));
  report_.notes.push_back(std::to_string(index) + " pieces joined into one grid");
  return vtk::assemble_unstructured(g, report_, keep);
}

Object VtkXmlReader::polydata(pugi::xml_node piece, std::vector<std::uint32_t>& keep) {
  vtk::Geometry g;
  const std::uint64_t np = count_attr(c_, piece, "NumberOfPoints");
  g.points = read_points(piece, np);
  g.have_points = true;
  g.points_where = vtkxml::where(c_, piece);
  std::uint64_t total = 0;
  // The cell order of vtkPolyData (and of cell data): verts, lines, polys, strips.
  for (auto [name, attr, block] : {std::tuple{"Verts", "NumberOfVerts", &g.verts},
                                   {"Lines", "NumberOfLines", &g.lines},
                                   {"Polys", "NumberOfPolys", &g.polys},
                                   {"Strips", "NumberOfStrips", &g.strips}}) {
    const std::uint64_t n = count_attr(c_, piece, attr);
    *block = read_cells(piece, name, n);
    total += n;
  }
  read_arrays(piece.child("PointData"), Association::Point, np);
  read_arrays(piece.child("CellData"), Association::Cell, total);
  bool cell_arrays = false;
  for (const auto& a : arrays_) cell_arrays |= a.association == Association::Cell;
  return vtk::assemble_polydata(g, report_, keep, cell_arrays);
}

ImportResult VtkXmlReader::read() {
  InputStream& in = c_.in;
  const std::size_t gt = load_xml(in, xml_);
  std::string prefix;
  std::size_t underscore = std::string::npos;
  pugi::xml_parse_result ok;
  if (gt != std::string::npos) {
    // Up to the start tag, closed: raw bytes after it are not XML.
    prefix = std::string(xml_.data(), gt + 1) + "</AppendedData></VTKFile>";
    ok = doc_.load_buffer(prefix.data(), prefix.size());
    c_.xml = prefix;
  } else {
    // Line numbers are counted in the parsed text; an in-place parse leaves its
    // newlines where they were (it only rewrites inside values).
    c_.xml = std::string_view(xml_.data(), xml_.size());
    ok = doc_.load_buffer_inplace(xml_.data(), xml_.size());
  }
  auto xml_error = [&](const pugi::xml_parse_result& r) {
    const std::size_t off =
        std::size_t(std::clamp<std::ptrdiff_t>(r.offset, 0, std::ptrdiff_t(c_.xml.size())));
    const ErrorLocation w = file_location(
        in.name(), off, 1 + std::count(c_.xml.begin(), c_.xml.begin() + std::ptrdiff_t(off), '\n'));
    throw Error(ErrorKind::Parse, std::string("not well-formed XML: ") + r.description(), w);
  };
  if (!ok) xml_error(ok);
  pugi::xml_node root = doc_.child("VTKFile");
  if (!root) fail(c_, doc_.first_child(), "expected the root element <VTKFile>");
  if (gt != std::string::npos) {
    const pugi::xml_node app = root.child("AppendedData");
    const std::string enc = app.attribute("encoding").value();
    if (enc != "raw" && enc != "base64")
      fail(c_, app, "expected encoding=\"raw\" or \"base64\", got '" + enc + "'");
    if (enc == "raw") {
      underscore = std::string_view(xml_.data(), xml_.size()).find_first_not_of(" \t\r\n", gt + 1);
      while (underscore == std::string::npos) {  // whitespace up to the end of what was read
        const std::size_t at = xml_.size();
        char ch = 0;
        if (in.read_some(&ch, 1) == 0) fail(c_, app, "expected '_' before the appended data");
        xml_.push_back(ch);
        if (!std::isspace(static_cast<unsigned char>(ch))) underscore = at;
      }
      if (xml_[underscore] != '_') fail(c_, app, "expected '_' before the appended data");
      c_.raw_base = underscore + 1;
    } else {
      // Base64 is text: read the rest and parse the whole file.
      load_rest(in, xml_);
      c_.xml = std::string_view(xml_.data(), xml_.size());
      ok = doc_.load_buffer_inplace(xml_.data(), xml_.size());
      if (!ok) xml_error(ok);
      root = doc_.child("VTKFile");
      const std::string_view t = root.child("AppendedData").child_value();
      const std::size_t u = t.find('_');
      if (u == std::string_view::npos)
        fail(c_, root.child("AppendedData"), "expected '_' before the appended data");
      c_.base64_text = t.substr(u + 1);
    }
  }

  const std::string type = root.attribute("type").value();
  const std::string order = root.attribute("byte_order").value();
  if (order == "BigEndian")
    c_.order = Encoding::Big;
  else if (order == "LittleEndian" || order.empty())
    c_.order = Encoding::Little;
  else
    fail(c_, root, "byte_order: expected LittleEndian or BigEndian, got '" + order + "'");
  const std::string header = root.attribute("header_type").value();
  if (header == "UInt64")
    c_.header64 = true;
  else if (!header.empty() && header != "UInt32")
    fail(c_, root, "header_type: expected UInt32 or UInt64, got '" + header + "'");
  const std::string compressor = root.attribute("compressor").value();
  if (compressor == "vtkZLibDataCompressor")
    c_.zlib = true;
  else if (!compressor.empty())
    fail(c_, root,
         "compressor '" + compressor + "' is not supported; expected vtkZLibDataCompressor",
         ErrorKind::Unsupported);
  if (type != "ImageData" && type != "RectilinearGrid" && type != "StructuredGrid" &&
      type != "UnstructuredGrid" && type != "PolyData")
    fail(c_, root,
         "type '" + type +
             "' is not supported; expected ImageData, RectilinearGrid, StructuredGrid, "
             "UnstructuredGrid or PolyData",
         ErrorKind::Unsupported);
  const pugi::xml_node ds = root.child(type.c_str());
  if (!ds) fail(c_, root, "expected a <" + type + "> element");
  std::size_t pieces = 0;
  for ([[maybe_unused]] pugi::xml_node p : ds.children("Piece")) ++pieces;
  if (pieces == 0) fail(c_, ds, "expected a <Piece>");
  if (pieces > 1 && type != "UnstructuredGrid")
    fail(c_, ds,
         "expected one <Piece>, found " + std::to_string(pieces) +
             " (several pieces are joined for UnstructuredGrid only)",
         ErrorKind::Unsupported);
  const pugi::xml_node piece = ds.child("Piece");

  std::vector<std::uint32_t> keep;
  Object obj;
  if (type == "ImageData") {
    obj = image(ds, piece);
  } else if (type == "RectilinearGrid") {
    obj = rectilinear(ds, piece);
  } else if (type == "StructuredGrid") {
    obj = structured_grid(ds, piece);
  } else {
    obj = type != "UnstructuredGrid" ? polydata(piece, keep)
          : pieces > 1               ? unstructured_pieces(ds, keep)
                                     : unstructured(piece, keep);
    for (auto& a : arrays_)
      if (a.association == Association::Cell && !std::holds_alternative<PointObject>(obj))
        a.values = gather_tuples(a.values, a.components, keep);
  }
  const ErrorLocation w = vtkxml::where(c_, piece);
  attach_arrays(obj, arrays_, opt_, report_, w);
  return finish_import(std::move(obj), std::move(report_), w);
}

}  // namespace

ImportResult read_vtk_xml(InputStream& in, const ImportOptions& options) {
  VtkXmlReader r(in, options);
  return r.read();
}

}  // namespace tsubu::io
