// PLY (Turk, "The PLY Polygon File Format", 1994): ascii and binary of either
// byte order. Vertices with normals and colours, faces fan-triangulated; other
// scalar properties of vertices and faces are reported as arrays.
#include <sstream>

#include "io/import_support.hpp"
#include "io/readers.hpp"
#include "io/scalar_reader.hpp"

namespace tsubu::io {

namespace {

struct Property {
  std::string name;
  ScalarKind type = ScalarKind::F32;
  bool list = false;
  ScalarKind count_type = ScalarKind::U8;
  std::size_t offset = 0;  // within a fixed-size binary record
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> props;
  bool fixed_size() const {
    for (const auto& p : props)
      if (p.list) return false;
    return true;
  }
};

std::optional<ScalarKind> ply_type(std::string_view t) {
  if (t == "char" || t == "int8") return ScalarKind::I8;
  if (t == "uchar" || t == "uint8") return ScalarKind::U8;
  if (t == "short" || t == "int16") return ScalarKind::I16;
  if (t == "ushort" || t == "uint16") return ScalarKind::U16;
  if (t == "int" || t == "int32") return ScalarKind::I32;
  if (t == "uint" || t == "uint32") return ScalarKind::U32;
  if (t == "float" || t == "float32") return ScalarKind::F32;
  if (t == "double" || t == "float64") return ScalarKind::F64;
  return std::nullopt;
}

double load_as_double(const unsigned char* p, ScalarKind k, bool swap) {
  switch (k) {
    case ScalarKind::I8:
      return detail::load<std::int8_t>(p, swap);
    case ScalarKind::U8:
      return detail::load<std::uint8_t>(p, swap);
    case ScalarKind::I16:
      return detail::load<std::int16_t>(p, swap);
    case ScalarKind::U16:
      return detail::load<std::uint16_t>(p, swap);
    case ScalarKind::I32:
      return detail::load<std::int32_t>(p, swap);
    case ScalarKind::U32:
      return detail::load<std::uint32_t>(p, swap);
    case ScalarKind::F32:
      return detail::load<float>(p, swap);
    case ScalarKind::F64:
      return detail::load<double>(p, swap);
    default:
      return 0.0;
  }
}

class PlyReader {
 public:
  PlyReader(InputStream& in, const ImportOptions& o) : in_(in), opt_(o) {}
  ImportResult read();

 private:
  void read_header();
  // One value of a property: a token (ascii) or bytes (binary).
  double value(ScalarKind k, std::string_view what) {
    if (enc_ == Encoding::Ascii) return in_.next_number<double>(what);
    const unsigned char* p = in_.ensure(size_of(k));
    if (!p) in_.fail("truncated " + std::string(what) + ": the file ends inside the data");
    const double v = load_as_double(p, k, swap_);
    in_.advance(size_of(k));
    return v;
  }
  void read_vertices(const Element& e);
  void decode_vertices(const Element& e, std::size_t n, std::size_t record,
                       const std::vector<std::size_t>& offs, const std::vector<int>& slot,
                       Array<float>& normals, Array<std::uint8_t>& colours,
                       std::vector<Array<float>>& extras);
  void decode_vertices_f32_u8(const Element& e, std::size_t n, std::size_t record,
                              const std::vector<std::size_t>& offs, const std::vector<int>& slot,
                              Array<float>& normals, Array<std::uint8_t>& colours,
                              std::vector<Array<float>>& extras);
  void read_faces(const Element& e);
  void skip_element(const Element& e);

  InputStream& in_;
  const ImportOptions& opt_;
  Encoding enc_ = Encoding::Ascii;
  bool swap_ = false;
  std::vector<Element> elements_;
  ImportReport report_;
  std::uint64_t vertex_count_ = 0;
  Array<glm::vec3> positions_;
  std::vector<DataArray> arrays_;
  ArrayStorage<glm::uvec3> tris_;
  std::vector<std::uint32_t> tri_face_;
  bool have_faces_ = false;
  ErrorLocation data_where_;
};

void PlyReader::read_header() {
  std::string line;
  if (!in_.next_line(line) || line != "ply") in_.fail_at_token("expected 'ply' on the first line");
  bool have_format = false;
  while (true) {
    if (!in_.next_line(line)) in_.fail("unexpected end of file: expected 'end_header'");
    std::istringstream ss(line);
    std::string key;
    ss >> key;
    if (key.empty() || key == "comment" || key == "obj_info") continue;
    if (key == "end_header") break;
    if (key == "format") {
      std::string f, version;
      ss >> f >> version;
      if (f == "ascii")
        enc_ = Encoding::Ascii;
      else if (f == "binary_little_endian")
        enc_ = Encoding::Little;
      else if (f == "binary_big_endian")
        enc_ = Encoding::Big;
      else
        in_.fail_at_token("unknown format '" + f +
                          "'; expected ascii, binary_little_endian or binary_big_endian");
      if (version != "1.0") in_.fail_at_token("expected format version 1.0, got '" + version + "'");
      have_format = true;
    } else if (key == "element") {
      Element e;
      std::string count;
      ss >> e.name >> count;
      std::int64_t c = -1;
      if (e.name.empty() || !parse_number(std::string_view(count), c) || c < 0)
        in_.fail_at_token("expected 'element name count' with a non-negative count");
      e.count = std::uint64_t(c);
      elements_.push_back(e);
    } else if (key == "property") {
      if (elements_.empty()) in_.fail_at_token("'property' before any 'element'");
      Property p;
      std::string t;
      ss >> t;
      if (t == "list") {
        std::string ct, it;
        ss >> ct >> it >> p.name;
        const auto c = ply_type(ct), i = ply_type(it);
        if (!c || !i || !is_integer(*c) || p.name.empty())
          in_.fail_at_token("expected 'property list <integer type> <type> name'");
        p.list = true;
        p.count_type = *c;
        p.type = *i;
      } else {
        ss >> p.name;
        const auto k = ply_type(t);
        if (!k || p.name.empty()) in_.fail_at_token("unknown property type '" + t + "'");
        p.type = *k;
      }
      elements_.back().props.push_back(p);
    } else {
      in_.fail_at_token("unknown header keyword '" + key +
                        "'; expected format, element, property, comment or end_header");
    }
  }
  if (!have_format) in_.fail("expected a 'format' line in the header");
  swap_ = enc_ != Encoding::Ascii &&
          ((enc_ == Encoding::Big) != (std::endian::native == std::endian::big));
}

void PlyReader::read_vertices(const Element& e) {
  int xyz[3] = {-1, -1, -1}, nxyz[3] = {-1, -1, -1}, rgb[3] = {-1, -1, -1};
  std::vector<int> extra;
  for (int i = 0; i < int(e.props.size()); ++i) {
    const auto& p = e.props[std::size_t(i)];
    if (p.list)
      in_.fail("vertex property '" + p.name + "' is a list; expected scalars",
               ErrorKind::Unsupported);
    static const char* names[3][3] = {
        {"x", "y", "z"}, {"nx", "ny", "nz"}, {"red", "green", "blue"}};
    bool known = false;
    for (int a = 0; a < 3; ++a)
      for (int g = 0; g < 3; ++g)
        if (p.name == names[g][a]) {
          (g == 0 ? xyz : g == 1 ? nxyz : rgb)[a] = i;
          known = true;
        }
    if (!known) extra.push_back(i);
  }
  if (xyz[0] < 0 || xyz[1] < 0 || xyz[2] < 0)
    in_.fail("the vertex element needs x, y and z properties");
  if (e.count > std::numeric_limits<std::uint32_t>::max())
    in_.fail("more than 2^32-1 vertices are not supported", ErrorKind::Unsupported);
  std::size_t record = 0;
  for (const auto& p : e.props) record += size_of(p.type);
  if (enc_ == Encoding::Ascii)
    in_.require_tokens(e.count * e.props.size(), "vertex values");
  else
    in_.require(e.count, record, "vertices");
  const std::size_t n = std::size_t(e.count);
  vertex_count_ = n;
  positions_ = Array<glm::vec3>(n, Uninitialized{});
  const bool has_n = nxyz[0] >= 0 && nxyz[1] >= 0 && nxyz[2] >= 0;
  const bool has_c = rgb[0] >= 0 && rgb[1] >= 0 && rgb[2] >= 0;
  Array<float> normals;
  if (has_n) normals = Array<float>(3 * n, Uninitialized{});
  Array<std::uint8_t> colours;  // r, g, b per vertex: the colour array itself
  if (has_c) colours = Array<std::uint8_t>(3 * n, Uninitialized{});
  std::vector<Array<float>> extras;
  for (std::size_t k = 0; k < extra.size(); ++k) extras.emplace_back(n, Uninitialized{});
  std::vector<int> slot(e.props.size(), -1);  // 0..2 xyz, 3..5 normal, 6..8 colour, 9+ extra
  for (int a = 0; a < 3; ++a) {
    slot[std::size_t(xyz[a])] = a;
    if (has_n) slot[std::size_t(nxyz[a])] = 3 + a;
    if (has_c) slot[std::size_t(rgb[a])] = 6 + a;
  }
  for (std::size_t k = 0; k < extra.size(); ++k) slot[std::size_t(extra[k])] = 9 + int(k);
  std::vector<std::size_t> offs(e.props.size());
  for (std::size_t i = 1; i < offs.size(); ++i)
    offs[i] = offs[i - 1] + size_of(e.props[i - 1].type);
  bool all_f32_u8 = enc_ != Encoding::Ascii;
  for (const auto& p : e.props) all_f32_u8 &= p.type == ScalarKind::F32 || p.type == ScalarKind::U8;
  if (all_f32_u8 && !swap_ && e.props.size() == 3 && xyz[0] == 0 && xyz[1] == 1 && xyz[2] == 2 &&
      e.props[0].type == ScalarKind::F32 && e.props[1].type == ScalarKind::F32 &&
      e.props[2].type == ScalarKind::F32) {
    // The commonest layout, float x y z and nothing else: the file's records are
    // the positions array, read straight into it.
    in_.read_bytes(positions_.data(), n * sizeof(glm::vec3), "vertex data");
  } else if (all_f32_u8) {
    decode_vertices_f32_u8(e, n, record, offs, slot, normals, colours, extras);
  } else {
    decode_vertices(e, n, record, offs, slot, normals, colours, extras);
  }
  check_finite_positions(positions_, data_where_, "vertex");
  if (has_c) {
    DataArray a;
    a.name = "red,green,blue";
    a.role = ArrayRole::Colors;
    a.components = 3;
    a.file_type = std::string(to_string(e.props[std::size_t(rgb[0])].type));
    a.values = colours;
    arrays_.push_back(std::move(a));
  }
  for (std::size_t k = 0; k < extra.size(); ++k) {
    DataArray a;
    a.name = e.props[std::size_t(extra[k])].name;
    a.file_type = std::string(to_string(e.props[std::size_t(extra[k])].type));
    a.values = extras[k];
    arrays_.push_back(std::move(a));
  }
  if (has_n) {
    DataArray a;
    a.name = "nx,ny,nz";
    a.role = ArrayRole::Normals;
    a.components = 3;
    a.file_type = std::string(to_string(e.props[std::size_t(nxyz[0])].type));
    a.values = normals;
    arrays_.push_back(std::move(a));
  }
}

void PlyReader::decode_vertices(const Element& e, std::size_t n, std::size_t record,
                                const std::vector<std::size_t>& offs, const std::vector<int>& slot,
                                Array<float>& normals, Array<std::uint8_t>& colours,
                                std::vector<Array<float>>& extras) {
  for (std::size_t v = 0; v < n; ++v) {
    const unsigned char* rec = nullptr;
    if (enc_ != Encoding::Ascii) {
      rec = in_.ensure(record);
      if (!rec)
        in_.fail("truncated vertex data: vertex " + std::to_string(v) + " of " + std::to_string(n));
    }
    for (std::size_t i = 0; i < e.props.size(); ++i) {
      const ScalarKind t = e.props[i].type;
      const double d = rec ? load_as_double(rec + offs[i], t, swap_)
                           : in_.next_number<double>("a vertex property value");
      const int s = slot[i];
      float f = 0.0f;
      detail::convert(d, f);
      if (s < 3)
        positions_[v][s] = f;
      else if (s < 6)
        normals[3 * v + std::size_t(s - 3)] = f;
      else if (s < 9) {
        // Colours are bytes, or floats in [0, 1] in some writers.
        double c = is_integer(t) ? d : d * 255.0;
        c = std::isfinite(c) ? std::clamp(c, 0.0, 255.0) : 0.0;
        colours[3 * v + std::size_t(s - 6)] = std::uint8_t(std::lround(c));
      } else {
        extras[std::size_t(s - 9)][v] = f;
      }
    }
    if (rec) in_.advance(record);
  }
}

// Binary vertices whose properties are all float or uchar (what most writers
// emit): each value is copied at its fixed offset in the record, with no
// conversion through double and no switch on the type per value.
void PlyReader::decode_vertices_f32_u8(const Element& e, std::size_t n, std::size_t record,
                                       const std::vector<std::size_t>& offs,
                                       const std::vector<int>& slot, Array<float>& normals,
                                       Array<std::uint8_t>& colours,
                                       std::vector<Array<float>>& extras) {
  const std::size_t np = e.props.size();
  std::vector<unsigned char> is_f32(np);
  for (std::size_t i = 0; i < np; ++i) is_f32[i] = e.props[i].type == ScalarKind::F32;
  for (std::size_t v = 0; v < n; ++v) {
    const unsigned char* rec = in_.ensure(record);
    if (!rec)
      in_.fail("truncated vertex data: vertex " + std::to_string(v) + " of " + std::to_string(n));
    for (std::size_t i = 0; i < np; ++i) {
      const unsigned char* q = rec + offs[i];
      const float f = is_f32[i] ? detail::load<float>(q, swap_) : float(*q);
      const int s = slot[i];
      if (s < 3) {
        positions_[v][s] = f;
      } else if (s < 6) {
        normals[3 * v + std::size_t(s - 3)] = f;
      } else if (s < 9) {
        if (is_f32[i]) {  // floats in [0, 1], as the general path converts them
          double c = double(f) * 255.0;
          c = std::isfinite(c) ? std::clamp(c, 0.0, 255.0) : 0.0;
          colours[3 * v + std::size_t(s - 6)] = std::uint8_t(std::lround(c));
        } else {
          colours[3 * v + std::size_t(s - 6)] = *q;
        }
      } else {
        extras[std::size_t(s - 9)][v] = f;
      }
    }
    in_.advance(record);
  }
}

void PlyReader::read_faces(const Element& e) {
  int list = -1;
  for (int i = 0; i < int(e.props.size()); ++i)
    if (e.props[std::size_t(i)].list && (e.props[std::size_t(i)].name == "vertex_indices" ||
                                         e.props[std::size_t(i)].name == "vertex_index"))
      list = i;
  if (list < 0) in_.fail("the face element needs a 'vertex_indices' list property");
  if (e.count > std::numeric_limits<std::uint32_t>::max())
    in_.fail("more than 2^32-1 faces are not supported", ErrorKind::Unsupported);
  // Each face has at least its count: that bounds the count before any allocation.
  std::size_t min_record = 0;
  for (const auto& p : e.props) min_record += p.list ? size_of(p.count_type) : size_of(p.type);
  if (enc_ == Encoding::Ascii)
    in_.require_tokens(e.count * e.props.size(), "face values");
  else
    in_.require(e.count, min_record, "faces");
  have_faces_ = true;
  tris_.reserve(std::size_t(e.count));
  const bool extras = e.props.size() > 1;
  std::vector<ArrayStorage<float>> extra(e.props.size());
  std::vector<std::uint32_t> ids;
  // The commonest layout: only the index list, uchar counts, 32-bit indices, all
  // triangles. Such a face is taken in one step; anything else about a face
  // (another count, an index out of range, the end of the file) goes through the
  // general path below, which reports it.
  const Property& lp = e.props[std::size_t(list)];
  const bool fast = enc_ != Encoding::Ascii && e.props.size() == 1 &&
                    lp.count_type == ScalarKind::U8 &&
                    (lp.type == ScalarKind::I32 || lp.type == ScalarKind::U32);
  const std::uint32_t sign = lp.type == ScalarKind::I32 ? 0x80000000u : 0u;
  for (std::uint64_t f = 0; f < e.count; ++f) {
    if (fast) {
      const unsigned char* r = in_.ensure(13);
      if (r && r[0] == 3) {
        const glm::uvec3 t(detail::load<std::uint32_t>(r + 1, swap_),
                           detail::load<std::uint32_t>(r + 5, swap_),
                           detail::load<std::uint32_t>(r + 9, swap_));
        if (t.x < vertex_count_ && t.y < vertex_count_ && t.z < vertex_count_ &&
            !((t.x | t.y | t.z) & sign)) {
          tris_.push_back(t);
          in_.advance(13);
          continue;
        }
      }
    }
    for (std::size_t i = 0; i < e.props.size(); ++i) {
      const Property& p = e.props[i];
      if (!p.list) {
        const double d = value(p.type, "a face property value");
        float v = 0.0f;
        detail::convert(d, v);
        extra[i].push_back(v);
        continue;
      }
      const double kd = value(p.count_type, "a face's vertex count");
      if (!(kd >= 0 && kd <= 65536))
        in_.fail("face " + std::to_string(f) + " claims " + std::to_string(kd) +
                 " vertices; expected 0 to 65536");
      const std::size_t k = std::size_t(kd);
      ids.resize(k);
      const unsigned char* rec = nullptr;
      if (enc_ != Encoding::Ascii) {
        rec = in_.ensure(k * size_of(p.type));
        if (!rec)
          in_.fail("truncated face data: face " + std::to_string(f) + " of " +
                   std::to_string(e.count));
      }
      for (std::size_t j = 0; j < k; ++j) {
        const double d = rec ? load_as_double(rec + j * size_of(p.type), p.type, swap_)
                             : in_.next_number<double>("a vertex index");
        if (!(d >= 0 && d < double(vertex_count_)) || d != std::floor(d))
          in_.fail("face " + std::to_string(f) + " refers to vertex " +
                   std::to_string(std::int64_t(std::clamp(d, -1e18, 1e18))) + ", but there are " +
                   std::to_string(vertex_count_) + " vertices");
        ids[j] = std::uint32_t(d);
      }
      if (rec) in_.advance(k * size_of(p.type));
      if (i != std::size_t(list)) continue;
      if (extras) {
        triangulate_fan(ids.data(), k, std::uint32_t(f), tris_, tri_face_);
      } else {
        for (std::size_t j = 2; j < k; ++j) tris_.emplace_back(ids[0], ids[j - 1], ids[j]);
      }
    }
  }
  int rgb[3] = {-1, -1, -1};
  static const char* const kRgb[3] = {"red", "green", "blue"};
  for (std::size_t i = 0; i < e.props.size(); ++i)
    for (int c = 0; c < 3; ++c)
      if (!e.props[i].list && e.props[i].name == kRgb[c]) rgb[c] = int(i);
  if (rgb[0] >= 0 && rgb[1] >= 0 && rgb[2] >= 0) {
    // Face colours: one RGB per face, repeated for each of its triangles.
    DataArray a;
    a.name = "red,green,blue";
    a.association = Association::Cell;
    a.role = ArrayRole::Colors;
    a.components = 3;
    a.file_type = std::string(to_string(e.props[std::size_t(rgb[0])].type));
    const bool unit = !is_integer(e.props[std::size_t(rgb[0])].type);
    Array<std::uint8_t> c(tri_face_.size() * 3);
    for (std::size_t t = 0; t < tri_face_.size(); ++t)
      for (int k = 0; k < 3; ++k) {
        double v = extra[std::size_t(rgb[k])][tri_face_[t]] * (unit ? 255.0 : 1.0);
        v = std::isfinite(v) ? std::clamp(v, 0.0, 255.0) : 0.0;
        c[t * 3 + std::size_t(k)] = std::uint8_t(std::lround(v));
      }
    a.values = c;
    arrays_.push_back(std::move(a));
  }
  for (std::size_t i = 0; i < e.props.size(); ++i) {
    if (e.props[i].list || int(i) == rgb[0] || int(i) == rgb[1] || int(i) == rgb[2]) continue;
    DataArray a;
    a.name = e.props[i].name;
    a.association = Association::Cell;
    a.file_type = std::string(to_string(e.props[i].type));
    a.values = Array<float>(std::move(extra[i]));
    a.values = gather_tuples(a.values, 1, tri_face_);
    arrays_.push_back(std::move(a));
  }
  tri_face_ = {};
}

void PlyReader::skip_element(const Element& e) {
  report_.notes.push_back("element '" + e.name + "' (" + std::to_string(e.count) + ") not read");
  if (enc_ != Encoding::Ascii && e.fixed_size()) {
    std::size_t record = 0;
    for (const auto& p : e.props) record += size_of(p.type);
    in_.skip(checked_mul(in_, e.count, record, "element"), "element " + e.name);
    return;
  }
  for (std::uint64_t i = 0; i < e.count; ++i)
    for (const auto& p : e.props) {
      const double k = p.list ? value(p.count_type, "a list count") : 1.0;
      if (!(k >= 0 && k <= 65536)) in_.fail("a list count must be 0 to 65536");
      for (std::size_t j = 0; j < std::size_t(k); ++j) value(p.type, "a property value");
    }
}

ImportResult PlyReader::read() {
  read_header();
  data_where_ = in_.where();
  for (const auto& e : elements_)
    if (e.name == "vertex") vertex_count_ = e.count;
  bool have_vertices = false;
  for (const auto& e : elements_) {
    if (e.name == "vertex" && !have_vertices) {
      read_vertices(e);
      have_vertices = true;
    } else if (e.name == "face") {
      read_faces(e);
    } else {
      skip_element(e);
    }
  }
  if (!have_vertices) in_.fail("expected a 'vertex' element");
  Object obj;
  if (have_faces_) {
    PolygonObject p;
    p.positions = positions_;
    p.triangles = Array<glm::uvec3>(std::move(tris_));
    obj = std::move(p);
  } else {
    PointObject p;
    p.positions = positions_;
    obj = std::move(p);
  }
  report_.cells = 0;
  for (const auto& e : elements_)
    if (e.name == "face") report_.cells = e.count;
  attach_arrays(obj, arrays_, opt_, report_, data_where_);
  return finish_import(std::move(obj), std::move(report_), data_where_);
}

}  // namespace

ImportResult read_ply(InputStream& in, const ImportOptions& options) {
  PlyReader r(in, options);
  return r.read();
}

}  // namespace tsubu::io
