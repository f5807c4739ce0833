// VTK legacy files (.vtk), ASCII and BINARY (big-endian): the five dataset
// kinds, the classic and the VTK 5.1 cell layouts, POINT_DATA and CELL_DATA.
#include <algorithm>
#include <cctype>
#include <sstream>

#include "io/readers.hpp"
#include "io/scalar_reader.hpp"
#include "io/vtk_legacy.hpp"

namespace tsubu::io {

namespace {

using vtk::CellBlock;
using vtk::Geometry;

std::string lower(std::string_view s) {
  std::string r(s);
  for (auto& c : r) c = char(std::tolower(static_cast<unsigned char>(c)));
  return r;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> t;
  std::istringstream ss(line);
  for (std::string w; ss >> w;) t.push_back(w);
  return t;
}

enum class Dataset {
  StructuredPoints,
  RectilinearGrid,
  StructuredGrid,
  UnstructuredGrid,
  PolyData
};

class VtkLegacyReader {
 public:
  VtkLegacyReader(InputStream& in, const ImportOptions& o) : in_(in), opt_(o) {}
  ImportResult read();

 private:
  // The next non-blank line, split; false at the end of the file.
  bool next_keyword();
  [[noreturn]] void fail(const std::string& m, ErrorKind k = ErrorKind::Parse) const {
    throw Error(k, m, where_);
  }
  std::uint64_t count_arg(std::size_t i, std::string_view what) const;
  ScalarKind kind_arg(std::size_t i) const;
  void arity(std::size_t n, std::string_view usage) const {
    if (tok_.size() < n) fail("expected '" + std::string(usage) + "'");
  }

  void read_points();
  CellBlock read_cells(std::string_view what);
  void stream_polygons();
  Array<float> read_coordinates(std::string_view what);
  void read_attribute(Association assoc, std::uint64_t tuples);
  void read_field(Association assoc, std::uint64_t tuples, bool keep);
  void skip_metadata();
  Object assemble(std::vector<std::uint32_t>& keep);

  InputStream& in_;
  const ImportOptions& opt_;
  Encoding enc_ = Encoding::Ascii;
  std::string line_;
  std::vector<std::string> tok_;
  std::string key_;  // tok_[0] upper-cased as the format writes it
  ErrorLocation where_;
  ImportReport report_;
  Dataset dataset_ = Dataset::StructuredPoints;
  Geometry g_;
  glm::ivec3 dims_{0};
  bool have_dims_ = false;
  glm::vec3 origin_{0.0f}, spacing_{1.0f};
  Array<float> coords_[3];
  std::vector<DataArray> arrays_;
  std::uint64_t point_tuples_ = 0, cell_tuples_ = 0;
  ErrorLocation point_data_where_, cell_data_where_;
  bool recording_ = false;  // stream_polygons records each triangle's polygon
};

bool VtkLegacyReader::next_keyword() {
  while (in_.next_line(line_)) {
    tok_ = split(line_);
    if (tok_.empty()) continue;
    where_ = in_.token_where();
    key_ = tok_[0];
    std::transform(key_.begin(), key_.end(), key_.begin(),
                   [](unsigned char c) { return char(std::toupper(c)); });
    return true;
  }
  tok_.clear();
  key_.clear();
  return false;
}

std::uint64_t VtkLegacyReader::count_arg(std::size_t i, std::string_view what) const {
  std::int64_t v = 0;
  if (i >= tok_.size() || !parse_number(std::string_view(tok_[i]), v))
    fail("expected " + std::string(what) + " (a non-negative integer) after " + key_);
  if (v < 0) fail(std::string(what) + " must not be negative, got " + tok_[i]);
  return std::uint64_t(v);
}

ScalarKind VtkLegacyReader::kind_arg(std::size_t i) const {
  if (i >= tok_.size()) fail("expected a data type after " + key_);
  const std::string t = lower(tok_[i]);
  if (t == "unsigned_char") return ScalarKind::U8;
  if (t == "char") return ScalarKind::I8;
  if (t == "unsigned_short") return ScalarKind::U16;
  if (t == "short") return ScalarKind::I16;
  if (t == "unsigned_int") return ScalarKind::U32;
  if (t == "int") return ScalarKind::I32;
  // VTK writes vtkIdType arrays as 32-bit ints in legacy files.
  if (t == "vtkidtype") return ScalarKind::I32;
  if (t == "unsigned_long" || t == "vtktypeuint64") return ScalarKind::U64;
  if (t == "long" || t == "vtktypeint64") return ScalarKind::I64;
  if (t == "float") return ScalarKind::F32;
  if (t == "double") return ScalarKind::F64;
  if (t == "bit") fail("data type 'bit' is not supported", ErrorKind::Unsupported);
  fail("unknown data type '" + tok_[i] +
       "'; expected unsigned_char, char, unsigned_short, short, unsigned_int, int, "
       "unsigned_long, long, vtktypeint64, float or double");
}

void VtkLegacyReader::read_points() {
  arity(3, "POINTS n type");
  const std::uint64_t n = count_arg(1, "the point count");
  const ScalarKind kind = kind_arg(2);
  if (n > std::numeric_limits<std::uint32_t>::max())
    fail("more than 2^32-1 points are not supported", ErrorKind::Unsupported);
  const std::uint64_t values = checked_mul(in_, n, 3, "POINTS");
  if (enc_ == Encoding::Ascii)
    in_.require_tokens(values, "point coordinates");
  else
    in_.require(values, size_of(kind), "point coordinates");
  g_.points = Array<glm::vec3>(std::size_t(n), Uninitialized{});
  read_scalars(in_, enc_, kind, reinterpret_cast<float*>(g_.points.data()), std::size_t(values),
               "POINTS");
  g_.have_points = true;
  g_.points_where = where_;
  check_finite_positions(g_.points, where_, "point");
}

CellBlock VtkLegacyReader::read_cells(std::string_view what) {
  arity(3, std::string(what) + " n size");
  CellBlock b;
  b.present = true;
  b.where = where_;
  const std::uint64_t a = count_arg(1, "the cell count");
  const std::uint64_t size = count_arg(2, "the list size");
  const std::string w(what);
  // VTK 5.1: "<what> n_offsets n_connectivity", then OFFSETS and CONNECTIVITY arrays.
  const int peek = in_.peek();
  if (peek == 'O' || peek == 'o') {
    if (!next_keyword() || key_ != "OFFSETS") fail("expected OFFSETS after " + w);
    const ScalarKind ko = kind_arg(1);
    if (a == 0) fail(w + ": the offsets count must be at least 1");
    if (enc_ == Encoding::Ascii)
      in_.require_tokens(a, "offsets");
    else
      in_.require(a, size_of(ko), "offsets");
    b.offsets.resize(std::size_t(a));
    read_scalars(in_, enc_, ko, b.offsets.data(), std::size_t(a), "OFFSETS");
    if (b.offsets[0] != 0) fail(w + ": OFFSETS must start at 0");
    bool all_triangles = true;
    for (std::size_t c = 1; c < b.offsets.size(); ++c) {
      if (b.offsets[c] < b.offsets[c - 1] || b.offsets[c] > size)
        fail(w + ": OFFSETS[" + std::to_string(c) + "] = " + std::to_string(b.offsets[c]) +
             " is out of order or beyond the " + std::to_string(size) + " connectivity entries");
      all_triangles = all_triangles && b.offsets[c] == 3 * std::uint64_t(c);
    }
    if (b.offsets.back() != size)
      fail(w + ": the last offset is " + std::to_string(b.offsets.back()) + ", expected " +
           std::to_string(size));
    if (!next_keyword() || key_ != "CONNECTIVITY") fail("expected CONNECTIVITY after OFFSETS");
    const ScalarKind kc = kind_arg(1);
    if (enc_ == Encoding::Ascii)
      in_.require_tokens(size, "connectivity");
    else
      in_.require(size, size_of(kc), "connectivity");
    if (w == "POLYGONS" && all_triangles && !g_.polys_streamed &&
        a - 1 <= std::numeric_limits<std::uint32_t>::max()) {
      // Triangles only (the usual mesh): the connectivity is read straight
      // into the triangle list, and the offsets are dropped first, so the
      // import holds one copy of the mesh (docs/io.md).
      static_assert(sizeof(glm::uvec3) == 3 * sizeof(std::uint32_t));
      b.offsets = ArrayStorage<std::uint64_t>{0};  // frees the offsets (= {0} would keep them)
      g_.poly_tris.resize(std::size_t(size / 3));
      read_scalars(in_, enc_, kc, reinterpret_cast<std::uint32_t*>(g_.poly_tris.data()),
                   std::size_t(size), "CONNECTIVITY");
      g_.polys_streamed = true;
      g_.streamed_polys = std::size_t(a - 1);
      g_.polys_where = b.where;
      return b;
    }
    b.conn.resize(std::size_t(size));
    read_scalars(in_, enc_, kc, b.conn.data(), std::size_t(size), "CONNECTIVITY");
    return b;
  }
  // Classic: n cells, each "k i0 .. ik-1", size numbers in all, as 32-bit ints.
  if (size < a)
    fail(w + ": the list size " + std::to_string(size) + " is smaller than the cell count");
  if (enc_ == Encoding::Ascii)
    in_.require_tokens(size, "cell list entries");
  else
    in_.require(size, 4, "cell list entries");
  b.conn.resize(std::size_t(size));
  read_scalars(in_, enc_, ScalarKind::I32, b.conn.data(), std::size_t(size), w);
  // Compact in place: drop each cell's count, keep its nodes, record offsets.
  b.offsets.resize(std::size_t(a) + 1);
  std::size_t r = 0, out = 0;
  for (std::size_t c = 0; c < a; ++c) {
    if (r >= size)
      fail(w + ": the list ends at cell " + std::to_string(c) + " of " + std::to_string(a));
    const std::uint64_t k = b.conn[r++];
    if (k > size - r)
      fail(w + ": cell " + std::to_string(c) + " claims " + std::to_string(k) +
           " nodes but the list has " + std::to_string(size - r) + " entries left");
    for (std::uint64_t j = 0; j < k; ++j) b.conn[out++] = b.conn[r++];
    b.offsets[c + 1] = out;
  }
  if (r != size)
    fail(w + ": the list size says " + std::to_string(size) + " entries, the cells use " +
         std::to_string(r));
  b.conn.resize(out);
  return b;
}

void VtkLegacyReader::stream_polygons() {
  arity(3, "POLYGONS n size");
  const std::uint64_t n = count_arg(1, "the polygon count");
  const std::uint64_t size = count_arg(2, "the list size");
  if (size < n) fail("POLYGONS: the list size is smaller than the polygon count");
  if (enc_ == Encoding::Ascii)
    in_.require_tokens(size, "polygon list entries");
  else
    in_.require(size, 4, "polygon list entries");
  if (n > std::numeric_limits<std::uint32_t>::max())
    fail("more than 2^32-1 polygons are not supported", ErrorKind::Unsupported);
  g_.polys_streamed = true;
  g_.streamed_polys = std::size_t(n);
  g_.polys_where = where_;
  // Triangles: the sum of (k - 2) = size - 3n when every polygon has 3 or more nodes.
  g_.poly_tris.reserve(std::size_t(size >= 3 * n ? size - 3 * n : 0));
  constexpr std::size_t kChunk = 1 << 14;
  std::vector<std::uint32_t> buf(kChunk);
  std::size_t have = 0, pos = 0;
  std::uint64_t left = size;
  auto next = [&]() -> std::uint32_t {
    if (pos == have) {
      if (left == 0) fail("POLYGONS: the list ends before the last polygon");
      have = std::size_t(std::min<std::uint64_t>(kChunk, left));
      read_scalars(in_, enc_, ScalarKind::I32, buf.data(), have, "POLYGONS");
      left -= have;
      pos = 0;
    }
    return buf[pos++];
  };
  std::vector<std::uint32_t> ids;
  for (std::uint64_t c = 0; c < n; ++c) {
    if (pos + 4 <= have && buf[pos] == 3) {  // a triangle wholly in the chunk: the common case
      g_.poly_tris.emplace_back(buf[pos + 1], buf[pos + 2], buf[pos + 3]);
      if (recording_) g_.poly_tri_cell.push_back(std::uint32_t(c));
      pos += 4;
      continue;
    }
    const std::uint32_t k = next();
    if (k > size)
      fail("POLYGONS: polygon " + std::to_string(c) + " claims " + std::to_string(k) + " nodes");
    ids.resize(k);
    for (std::uint32_t j = 0; j < k; ++j) ids[j] = next();
    if (k != 3 && !recording_) {
      // From the first non-triangle on, each triangle's polygon must be recorded.
      g_.poly_tri_cell.resize(g_.poly_tris.size());
      for (std::size_t t = 0; t < g_.poly_tris.size(); ++t) g_.poly_tri_cell[t] = std::uint32_t(t);
      recording_ = true;
    }
    for (std::uint32_t j = 2; j < k; ++j) {
      g_.poly_tris.emplace_back(ids[0], ids[j - 1], ids[j]);
      if (recording_) g_.poly_tri_cell.push_back(std::uint32_t(c));
    }
  }
  if (pos != have || left != 0)
    fail("POLYGONS: the list size says " + std::to_string(size) +
         " entries, the polygons use fewer");
}

Array<float> VtkLegacyReader::read_coordinates(std::string_view what) {
  arity(3, std::string(what) + " n type");
  const std::uint64_t n = count_arg(1, "the coordinate count");
  const ScalarKind kind = kind_arg(2);
  if (enc_ == Encoding::Ascii)
    in_.require_tokens(n, what);
  else
    in_.require(n, size_of(kind), what);
  auto c = Array<float>(static_cast<std::size_t>(n), Uninitialized{});
  read_scalars(in_, enc_, kind, c.data(), std::size_t(n), what);
  for (std::size_t i = 0; i < c.size(); ++i)
    if (!std::isfinite(c[i])) fail(std::string(what) + "[" + std::to_string(i) + "] is not finite");
  return c;
}

void VtkLegacyReader::skip_metadata() {
  // METADATA blocks (VTK 8+) end with a blank line.
  while (in_.next_line(line_))
    if (split(line_).empty()) return;
}

void VtkLegacyReader::read_attribute(Association assoc, std::uint64_t tuples) {
  DataArray a;
  a.association = assoc;
  const std::string what = key_ + " " + (tok_.size() > 1 ? tok_[1] : "");
  ScalarKind kind = ScalarKind::F32;
  a.name = tok_.size() > 1 ? tok_[1] : "";
  if (key_ == "SCALARS") {
    arity(3, "SCALARS name type [components]");
    kind = kind_arg(2);
    a.file_type = lower(tok_[2]);
    const std::uint64_t comps = tok_.size() > 3 ? count_arg(3, "the component count") : 1;
    if (comps < 1 || comps > 4) fail("SCALARS: the component count must be 1 to 4");
    a.components = int(comps);
    if (!next_keyword() || key_ != "LOOKUP_TABLE")
      fail("expected 'LOOKUP_TABLE name' after SCALARS");
  } else if (key_ == "COLOR_SCALARS") {
    arity(3, "COLOR_SCALARS name components");
    const std::uint64_t comps = count_arg(2, "the component count");
    if (comps < 1 || comps > 4) fail("COLOR_SCALARS: the component count must be 1 to 4");
    a.components = int(comps);
    a.role = ArrayRole::Colors;
    // Text colours are floats in [0, 1]; binary ones are bytes.
    kind = enc_ == Encoding::Ascii ? ScalarKind::F32 : ScalarKind::U8;
    a.file_type = enc_ == Encoding::Ascii ? "float" : "unsigned_char";
  } else if (key_ == "TEXTURE_COORDINATES") {
    arity(4, "TEXTURE_COORDINATES name dim type");
    const std::uint64_t comps = count_arg(2, "the dimension");
    if (comps < 1 || comps > 3) fail("TEXTURE_COORDINATES: the dimension must be 1 to 3");
    a.components = int(comps);
    a.role = ArrayRole::TexCoords;
    kind = kind_arg(3);
    a.file_type = lower(tok_[3]);
  } else {
    arity(3, key_ + " name type");
    kind = kind_arg(2);
    a.file_type = lower(tok_[2]);
    a.components = key_ == "TENSORS" ? 9 : key_ == "TENSORS6" ? 6 : 3;
    a.role = key_ == "NORMALS"   ? ArrayRole::Normals
             : key_ == "VECTORS" ? ArrayRole::Vectors
                                 : ArrayRole::Tensors;
  }
  const std::uint64_t n = checked_mul(in_, tuples, std::uint64_t(a.components), what);
  a.values = read_value_array(in_, enc_, kind, std::size_t(n), what);
  arrays_.push_back(std::move(a));
}

void VtkLegacyReader::read_field(Association assoc, std::uint64_t tuples, bool keep) {
  arity(3, "FIELD name count");
  const std::uint64_t count = count_arg(2, "the array count");
  in_.require_tokens(count, "field arrays");
  for (std::uint64_t i = 0; i < count; ++i) {
    if (!next_keyword()) fail("unexpected end of file: expected field array " + std::to_string(i));
    if (key_ == "METADATA") {
      skip_metadata();
      --i;
      continue;
    }
    if (key_ == "NULL_ARRAY") continue;
    arity(4, "arrayName components tuples type");
    DataArray a;
    a.name = tok_[0];
    a.association = assoc;
    a.role = ArrayRole::Field;
    const std::uint64_t comps = count_arg(1, "the component count");
    const std::uint64_t n = count_arg(2, "the tuple count");
    const ScalarKind kind = kind_arg(3);
    if (comps == 0 || comps > 1024)
      fail("field array '" + a.name + "': component count must be 1..1024");
    if (keep && n != tuples)
      fail("field array '" + a.name + "' has " + std::to_string(n) + " tuples, expected " +
           std::to_string(tuples));
    a.components = int(comps);
    a.file_type = lower(tok_[3]);
    const std::uint64_t total = checked_mul(in_, n, comps, "field array");
    a.values =
        read_value_array(in_, enc_, kind, std::size_t(total), "field array '" + a.name + "'");
    if (keep) arrays_.push_back(std::move(a));
  }
}

std::uint64_t checked_dims(const InputStream& in, glm::ivec3 d) {
  return checked_mul(in, checked_mul(in, std::uint64_t(d.x), std::uint64_t(d.y), "DIMENSIONS"),
                     std::uint64_t(d.z), "DIMENSIONS");
}

ImportResult VtkLegacyReader::read() {
  report_.format = FileFormat::VtkLegacy;
  if (!in_.next_line(line_) || line_.rfind("# vtk DataFile", 0) != 0)
    in_.fail_at_token("expected '# vtk DataFile Version x.x' on the first line");
  if (!in_.next_line(line_)) in_.fail("unexpected end of file: expected the title line");
  if (!in_.next_line(line_)) in_.fail("unexpected end of file: expected ASCII or BINARY");
  const auto fmt = split(line_);
  if (fmt.size() == 1 && lower(fmt[0]) == "ascii")
    enc_ = Encoding::Ascii;
  else if (fmt.size() == 1 && lower(fmt[0]) == "binary")
    enc_ = Encoding::Big;
  else
    in_.fail_at_token("expected ASCII or BINARY on the third line, got '" + line_.substr(0, 40) +
                      "'");
  if (!next_keyword() || key_ != "DATASET") fail("expected 'DATASET type' after the header");
  arity(2, "DATASET type");
  const std::string ds = lower(tok_[1]);
  if (ds == "structured_points")
    dataset_ = Dataset::StructuredPoints;
  else if (ds == "rectilinear_grid")
    dataset_ = Dataset::RectilinearGrid;
  else if (ds == "structured_grid")
    dataset_ = Dataset::StructuredGrid;
  else if (ds == "unstructured_grid")
    dataset_ = Dataset::UnstructuredGrid;
  else if (ds == "polydata")
    dataset_ = Dataset::PolyData;
  else
    fail("unknown dataset '" + tok_[1] +
             "'; expected STRUCTURED_POINTS, RECTILINEAR_GRID, "
             "STRUCTURED_GRID, UNSTRUCTURED_GRID or POLYDATA",
         ErrorKind::Unsupported);

  Association assoc = Association::Point;
  bool in_data = false;
  while (next_keyword()) {
    const std::string& k = key_;
    if (k == "POINT_DATA" || k == "CELL_DATA") {
      arity(2, k + " n");
      assoc = k == "POINT_DATA" ? Association::Point : Association::Cell;
      (assoc == Association::Point ? point_tuples_ : cell_tuples_) =
          count_arg(1, "the tuple count");
      (assoc == Association::Point ? point_data_where_ : cell_data_where_) = where_;
      in_data = true;
    } else if (k == "SCALARS" || k == "COLOR_SCALARS" || k == "VECTORS" || k == "NORMALS" ||
               k == "TEXTURE_COORDINATES" || k == "TENSORS" || k == "TENSORS6") {
      if (!in_data) fail(k + " before POINT_DATA or CELL_DATA");
      read_attribute(assoc, assoc == Association::Point ? point_tuples_ : cell_tuples_);
    } else if (k == "LOOKUP_TABLE") {
      // A colour table (size RGBA entries): read past it.
      arity(3, "LOOKUP_TABLE name size");
      const std::uint64_t n = checked_mul(in_, count_arg(2, "the table size"), 4, "LOOKUP_TABLE");
      read_value_array(in_, enc_, enc_ == Encoding::Ascii ? ScalarKind::F32 : ScalarKind::U8,
                       std::size_t(n), "LOOKUP_TABLE");
    } else if (k == "FIELD") {
      read_field(assoc, assoc == Association::Point ? point_tuples_ : cell_tuples_, in_data);
    } else if (k == "METADATA") {
      skip_metadata();
    } else if (in_data) {
      fail("unknown keyword '" + tok_[0] + "' in " +
           (assoc == Association::Point ? "POINT_DATA" : "CELL_DATA") +
           "; expected SCALARS, COLOR_SCALARS, VECTORS, NORMALS, TEXTURE_COORDINATES, TENSORS, "
           "FIELD, POINT_DATA or CELL_DATA");
    } else if (k == "DIMENSIONS") {
      arity(4, "DIMENSIONS nx ny nz");
      for (int a = 0; a < 3; ++a) {
        std::int64_t v = 0;
        if (!parse_number(std::string_view(tok_[std::size_t(a) + 1]), v) || v <= 0 || v > (1 << 30))
          fail("DIMENSIONS must be three positive integers, got '" + line_ + "'");
        dims_[a] = int(v);
      }
      have_dims_ = true;
    } else if (k == "ORIGIN" || k == "SPACING" || k == "ASPECT_RATIO") {
      arity(4, k + " x y z");
      glm::vec3 v;
      for (int a = 0; a < 3; ++a)
        if (!parse_number(std::string_view(tok_[std::size_t(a) + 1]), v[a]) || !std::isfinite(v[a]))
          fail(k + " must be three finite numbers, got '" + line_ + "'");
      if (k == "ORIGIN")
        origin_ = v;
      else
        spacing_ = v;
      if (k != "ORIGIN" && !(v.x > 0 && v.y > 0 && v.z > 0))
        fail(k + " must be positive in every axis, got '" + line_ + "'");
    } else if (k == "POINTS") {
      read_points();
    } else if (k == "X_COORDINATES" || k == "Y_COORDINATES" || k == "Z_COORDINATES") {
      coords_[k[0] - 'X'] = read_coordinates(k);
    } else if (k == "CELLS" && dataset_ == Dataset::UnstructuredGrid) {
      g_.cells = read_cells("CELLS");
    } else if (k == "CELL_TYPES" && dataset_ == Dataset::UnstructuredGrid) {
      arity(2, "CELL_TYPES n");
      const std::uint64_t n = count_arg(1, "the cell count");
      if (enc_ == Encoding::Ascii)
        in_.require_tokens(n, "cell types");
      else
        in_.require(n, 4, "cell types");
      g_.cell_types.resize(std::size_t(n));
      read_scalars(in_, enc_, ScalarKind::I32, g_.cell_types.data(), std::size_t(n), "CELL_TYPES");
      g_.have_cell_types = true;
    } else if (dataset_ == Dataset::PolyData &&
               (k == "VERTICES" || k == "LINES" || k == "POLYGONS" || k == "TRIANGLE_STRIPS")) {
      const int next = in_.peek();
      if (k == "POLYGONS" && next != 'O' && next != 'o' && !g_.polys_streamed) {
        stream_polygons();
        continue;
      }
      CellBlock b = read_cells(k);
      (k == "VERTICES"   ? g_.verts
       : k == "LINES"    ? g_.lines
       : k == "POLYGONS" ? g_.polys
                         : g_.strips) = std::move(b);
    } else {
      fail("unknown keyword '" + tok_[0] + "' in the geometry of a " + ds +
           " dataset; expected DIMENSIONS, ORIGIN, SPACING, POINTS, *_COORDINATES, CELLS, "
           "CELL_TYPES, VERTICES, LINES, POLYGONS, TRIANGLE_STRIPS, FIELD, POINT_DATA or "
           "CELL_DATA");
    }
  }
  std::vector<std::uint32_t> keep;
  Object obj = assemble(keep);
  report_.file = in_.name();
  report_.file_bytes = in_.size();
  attach_arrays(obj, arrays_, opt_, report_, where_);
  return finish_import(std::move(obj), std::move(report_), where_);
}

Object VtkLegacyReader::assemble(std::vector<std::uint32_t>& keep) {
  const ErrorLocation end = file_location(in_.name(), in_.offset());
  auto need = [&](bool ok, const std::string& m) {
    if (!ok) throw Error(ErrorKind::Parse, m, end);
  };
  auto need_at = [&](const ErrorLocation& w, bool ok, const std::string& m) {
    if (!ok) throw Error(ErrorKind::Parse, m, w);
  };
  std::uint64_t nodes = 0;
  Object obj;
  if (dataset_ == Dataset::StructuredPoints || dataset_ == Dataset::RectilinearGrid ||
      dataset_ == Dataset::StructuredGrid) {
    need(have_dims_, "expected DIMENSIONS for a structured dataset");
    nodes = checked_dims(in_, dims_);
    StructuredVolumeObject s;
    s.dims = glm::uvec3(dims_);
    if (dataset_ == Dataset::StructuredPoints) {
      s.grid = GridType::Uniform;
      s.origin = origin_;
      s.spacing = spacing_;
    } else if (dataset_ == Dataset::RectilinearGrid) {
      s.grid = GridType::Rectilinear;
      for (int a = 0; a < 3; ++a) {
        need(coords_[a].size() == std::size_t(dims_[a]),
             std::string(1, char('X' + a)) + "_COORDINATES has " +
                 std::to_string(coords_[a].size()) + " values, expected " +
                 std::to_string(dims_[a]));
        for (std::size_t i = 1; i < coords_[a].size(); ++i)
          need(coords_[a][i] > coords_[a][i - 1],
               std::string(1, char('X' + a)) + "_COORDINATES must increase strictly");
        s.coords[a] = coords_[a];
      }
    } else {
      s.grid = GridType::Curvilinear;
      need(g_.have_points, "expected POINTS for a STRUCTURED_GRID");
      need(g_.points.size() == nodes, "POINTS has " + std::to_string(g_.points.size()) +
                                          " points, DIMENSIONS needs " + std::to_string(nodes));
      s.points = g_.points;
    }
    need_at(point_data_where_, point_tuples_ == nodes || point_tuples_ == 0,
            "POINT_DATA has " + std::to_string(point_tuples_) + " tuples, DIMENSIONS needs " +
                std::to_string(nodes));
    report_.cells = std::size_t(std::max(dims_.x - 1, 1)) * std::size_t(std::max(dims_.y - 1, 1)) *
                    std::size_t(std::max(dims_.z - 1, 1));
    if (cell_tuples_ != 0)
      need_at(cell_data_where_, cell_tuples_ == report_.cells,
              "CELL_DATA has " + std::to_string(cell_tuples_) + " tuples, the grid has " +
                  std::to_string(report_.cells) + " cells");
    bool any_point = false;
    for (const auto& a : arrays_)
      any_point |= a.association == Association::Point && (a.components == 1 || a.components == 3);
    need(any_point,
         "a structured volume needs node values: expected POINT_DATA with SCALARS, "
         "VECTORS or FIELD arrays of 1 or 3 components");
    return s;
  }
  need(g_.have_points, "expected POINTS");
  nodes = g_.points.size();
  need_at(point_data_where_, point_tuples_ == nodes || point_tuples_ == 0,
          "POINT_DATA has " + std::to_string(point_tuples_) + " tuples, POINTS has " +
              std::to_string(nodes));
  if (dataset_ == Dataset::UnstructuredGrid) {
    obj = vtk::assemble_unstructured(g_, report_, keep);
  } else {
    bool cell_arrays = false;
    for (const auto& a : arrays_) cell_arrays |= a.association == Association::Cell;
    obj = vtk::assemble_polydata(g_, report_, keep, cell_arrays);
  }
  const std::size_t file_cells = report_.cells;
  if (cell_tuples_ != 0)
    need_at(cell_data_where_, cell_tuples_ == file_cells,
            "CELL_DATA has " + std::to_string(cell_tuples_) + " tuples, the file has " +
                std::to_string(file_cells) + " cells");
  // Cell arrays follow the primitives the object kept (volume cells, triangles, segments).
  for (auto& a : arrays_)
    if (a.association == Association::Cell) {
      if (std::holds_alternative<PointObject>(obj)) continue;
      a.values = gather_tuples(a.values, a.components, keep);
    }
  return obj;
}

}  // namespace

std::uint64_t checked_mul(const InputStream& in, std::uint64_t a, std::uint64_t b,
                          std::string_view what) {
  std::uint64_t r = 0;
  if (__builtin_mul_overflow(a, b, &r))
    in.fail(std::string(what) + ": the sizes overflow 64 bits (" + std::to_string(a) + " x " +
            std::to_string(b) + ")");
  return r;
}

ImportResult read_vtk_legacy(InputStream& in, const ImportOptions& options) {
  VtkLegacyReader r(in, options);
  return r.read();
}

}  // namespace tsubu::io
