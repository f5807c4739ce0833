// NRRD (teem's "Nearly Raw Raster Data", NRRD0001..0005; field definitions at
// teem.sourceforge.net/nrrd/format.html): attached or detached ("data file")
// data, raw, text or gzip encoding, 3D scalars or 4D with a first axis of 3
// (vectors). space directions must be axis-aligned.
#include <cctype>
#include <filesystem>
#include <map>
#include <sstream>

#include "io/import_support.hpp"
#include "io/readers.hpp"
#include "io/volume_data.hpp"

namespace tsubu::io {

namespace {

std::string trim(std::string s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
  std::size_t i = 0;
  while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
  return s.substr(i);
}

std::optional<ScalarKind> nrrd_type(const std::string& t) {
  static const std::map<std::string, ScalarKind> types = {
      {"signed char", ScalarKind::I8},
      {"int8", ScalarKind::I8},
      {"int8_t", ScalarKind::I8},
      {"uchar", ScalarKind::U8},
      {"unsigned char", ScalarKind::U8},
      {"uint8", ScalarKind::U8},
      {"uint8_t", ScalarKind::U8},
      {"short", ScalarKind::I16},
      {"short int", ScalarKind::I16},
      {"signed short", ScalarKind::I16},
      {"signed short int", ScalarKind::I16},
      {"int16", ScalarKind::I16},
      {"int16_t", ScalarKind::I16},
      {"ushort", ScalarKind::U16},
      {"unsigned short", ScalarKind::U16},
      {"unsigned short int", ScalarKind::U16},
      {"uint16", ScalarKind::U16},
      {"uint16_t", ScalarKind::U16},
      {"int", ScalarKind::I32},
      {"signed int", ScalarKind::I32},
      {"int32", ScalarKind::I32},
      {"int32_t", ScalarKind::I32},
      {"uint", ScalarKind::U32},
      {"unsigned int", ScalarKind::U32},
      {"uint32", ScalarKind::U32},
      {"uint32_t", ScalarKind::U32},
      {"longlong", ScalarKind::I64},
      {"long long", ScalarKind::I64},
      {"long long int", ScalarKind::I64},
      {"signed long long", ScalarKind::I64},
      {"signed long long int", ScalarKind::I64},
      {"int64", ScalarKind::I64},
      {"int64_t", ScalarKind::I64},
      {"ulonglong", ScalarKind::U64},
      {"unsigned long long", ScalarKind::U64},
      {"unsigned long long int", ScalarKind::U64},
      {"uint64", ScalarKind::U64},
      {"uint64_t", ScalarKind::U64},
      {"float", ScalarKind::F32},
      {"double", ScalarKind::F64}};
  const auto it = types.find(t);
  if (it == types.end()) return std::nullopt;
  return it->second;
}

// "(a,b,c)" vectors of space directions / space origin; "none" gives nullopt.
std::vector<std::optional<glm::dvec3>> parse_vectors(const InputStream& in, const std::string& v,
                                                     const std::string& key) {
  std::vector<std::optional<glm::dvec3>> out;
  std::istringstream ss(v);
  for (std::string w; ss >> w;) {
    if (w == "none") {
      out.push_back(std::nullopt);
      continue;
    }
    // A vector may hold spaces: gather up to ')'.
    while (w.find(')') == std::string::npos) {
      std::string more;
      if (!(ss >> more)) in.fail_at_token(key + ": expected '(x,y,z)', got '" + w + "'");
      w += more;
    }
    glm::dvec3 d;
    char c0 = 0, c1 = 0, c2 = 0, c3 = 0;
    std::istringstream vs(w);
    if (!(vs >> c0 >> d.x >> c1 >> d.y >> c2 >> d.z >> c3) || c0 != '(' || c1 != ',' || c2 != ',' ||
        c3 != ')' || !std::isfinite(d.x) || !std::isfinite(d.y) || !std::isfinite(d.z))
      in.fail_at_token(key + ": expected '(x,y,z)' with finite numbers, got '" + w + "'");
    out.push_back(d);
  }
  return out;
}

}  // namespace

ImportResult read_nrrd(InputStream& in, const ImportOptions& o) {
  std::string line;
  if (!in.next_line(line) || line.rfind("NRRD000", 0) != 0 || line.size() != 8 || line[7] < '1' ||
      line[7] > '5')
    in.fail_at_token("expected the magic 'NRRD0001' to 'NRRD0005' on the first line");
  std::map<std::string, std::pair<std::string, ErrorLocation>> fields;
  while (in.next_line(line)) {
    if (line.empty()) break;  // the blank line before attached data
    if (line[0] == '#') continue;
    const std::size_t colon = line.find(": ");
    if (line.find(":=") != std::string::npos &&
        (colon == std::string::npos || line.find(":=") < colon))
      continue;  // key/value pairs carry no geometry
    if (colon == std::string::npos)
      in.fail_at_token("expected 'field: value', got '" + line.substr(0, 60) + "'");
    std::string key = line.substr(0, colon);
    for (auto& c : key) c = char(std::tolower(static_cast<unsigned char>(c)));
    fields[key] = {trim(line.substr(colon + 2)), in.token_where()};
  }
  const ErrorLocation header_end = in.where();
  auto get = [&](const std::string& k) -> const std::string* {
    const auto it = fields.find(k);
    return it == fields.end() ? nullptr : &it->second.first;
  };
  auto fail_field = [&](const std::string& k, const std::string& m,
                        ErrorKind kind = ErrorKind::Parse) {
    const auto it = fields.find(k);
    throw Error(kind, k + ": " + m, it == fields.end() ? header_end : it->second.second);
  };
  for (const char* k : {"type", "dimension", "sizes", "encoding"})
    if (!get(k))
      throw Error(ErrorKind::Parse, std::string("expected the required field '") + k + "'",
                  header_end);
  const auto kind = nrrd_type(*get("type"));
  if (!kind) fail_field("type", "unknown type '" + *get("type") + "'", ErrorKind::Unsupported);
  int dim = 0;
  if (!parse_number(std::string_view(*get("dimension")), dim) || dim < 1 || dim > 4)
    fail_field("dimension", "expected 1 to 4 (3D scalars, or 4D with 3 vector components first)");
  std::vector<std::uint64_t> sizes;
  {
    std::istringstream ss(*get("sizes"));
    for (std::string w; ss >> w;) {
      std::int64_t v = 0;
      if (!parse_number(std::string_view(w), v) || v <= 0 || v > (std::int64_t{1} << 31))
        fail_field("sizes", "expected positive sizes, got '" + w + "'");
      sizes.push_back(std::uint64_t(v));
    }
  }
  if (int(sizes.size()) != dim)
    fail_field("sizes",
               std::to_string(sizes.size()) + " sizes for dimension " + std::to_string(dim));
  int veclen = 1;
  if (dim == 4) {
    if (sizes[0] != 3)
      fail_field("sizes", "a 4D volume needs 3 components on the first axis",
                 ErrorKind::Unsupported);
    veclen = 3;
    sizes.erase(sizes.begin());
  }
  while (sizes.size() < 3) sizes.push_back(1);

  std::string enc = *get("encoding");
  BlockEncoding block;
  if (enc == "raw")
    block = BlockEncoding::Raw;
  else if (enc == "gzip" || enc == "gz")
    block = BlockEncoding::Gzip;
  else if (enc == "txt" || enc == "text" || enc == "ascii")
    block = BlockEncoding::Text;
  else
    fail_field("encoding", "'" + enc + "' is not supported; expected raw, gzip or text",
               ErrorKind::Unsupported);
  bool big = false;
  if (const std::string* e = get("endian")) {
    if (*e == "big")
      big = true;
    else if (*e != "little")
      fail_field("endian", "expected 'little' or 'big', got '" + *e + "'");
  } else if (size_of(*kind) > 1 && block != BlockEncoding::Text) {
    throw Error(ErrorKind::Parse, "expected the field 'endian' for multi-byte binary data",
                header_end);
  }

  StructuredVolumeObject s;
  s.dims = glm::uvec3(unsigned(sizes[0]), unsigned(sizes[1]), unsigned(sizes[2]));
  s.veclen = veclen;
  ImportReport report;
  if (const std::string* sp = get("spacings")) {
    std::istringstream ss(*sp);
    std::vector<double> v;
    for (std::string w; ss >> w;) {
      double d = 0;
      if (!parse_number(std::string_view(w), d))
        fail_field("spacings", "expected numbers, got '" + w + "'");
      v.push_back(d);
    }
    if (int(v.size()) != dim) fail_field("spacings", "expected " + std::to_string(dim) + " values");
    if (dim == 4) v.erase(v.begin());
    for (std::size_t a = 0; a < v.size() && a < 3; ++a) {
      if (!(v[a] > 0) || !std::isfinite(v[a]))
        fail_field("spacings", "spatial spacings must be positive and finite");
      s.spacing[int(a)] = float(v[a]);
    }
  }
  if (const std::string* sd = get("space directions")) {
    auto dirs = parse_vectors(in, *sd, "space directions");
    if (int(dirs.size()) != dim)
      fail_field("space directions", "expected " + std::to_string(dim) + " entries");
    if (dim == 4) dirs.erase(dirs.begin());
    for (std::size_t a = 0; a < dirs.size() && a < 3; ++a) {
      if (!dirs[a]) fail_field("space directions", "a spatial axis needs a direction, not 'none'");
      const glm::dvec3 d = *dirs[a];
      const double len = glm::length(d);
      if (!(len > 0)) fail_field("space directions", "a direction must not be zero");
      if (std::abs(d[int(a)]) < len * (1 - 1e-6))
        report.notes.push_back(
            "space directions are not axis-aligned: only their lengths are used");
      s.spacing[int(a)] = float(len);
    }
  }
  if (const std::string* so = get("space origin")) {
    auto org = parse_vectors(in, *so, "space origin");
    if (org.size() != 1 || !org[0]) fail_field("space origin", "expected one '(x,y,z)'");
    s.origin = glm::vec3(*org[0]);
  }
  const std::uint64_t nodes =
      checked_mul(in, checked_mul(in, sizes[0], sizes[1], "sizes"), sizes[2], "sizes");
  const std::uint64_t count = checked_mul(in, nodes, std::uint64_t(veclen), "sizes");

  // Detached data: a file named relative to the header's folder.
  std::optional<InputStream> detached;
  InputStream* data = &in;
  const std::string* df = get("data file");
  if (!df) df = get("datafile");
  if (df) {
    if (df->rfind("LIST", 0) == 0 || df->find('%') != std::string::npos)
      fail_field(fields.count("data file") ? "data file" : "datafile",
                 "lists of data files are not supported", ErrorKind::Unsupported);
    std::filesystem::path p(*df);
    if (p.is_relative()) p = std::filesystem::path(in.name()).parent_path() / p;
    detached.emplace(InputStream::open_file(p.string()));
    data = &*detached;
  }
  std::int64_t line_skip = 0, byte_skip = 0;
  if (const std::string* ls = get("line skip"))
    if (!parse_number(std::string_view(*ls), line_skip) || line_skip < 0)
      fail_field("line skip", "expected a non-negative integer");
  if (const std::string* bs = get("byte skip"))
    if (!parse_number(std::string_view(*bs), byte_skip) || byte_skip < -1)
      fail_field("byte skip", "expected an integer >= -1");
  for (std::int64_t i = 0; i < line_skip; ++i)
    if (!data->next_line(line)) data->fail("line skip goes beyond the end of the data file");
  if (byte_skip == -1) {
    if (block != BlockEncoding::Raw)
      fail_field("byte skip", "-1 is only allowed with raw encoding");
    const std::uint64_t bytes = checked_mul(*data, count, size_of(*kind), "data");
    if (bytes > data->size())
      data->fail("the data needs " + std::to_string(bytes) + " bytes, the file has " +
                 std::to_string(data->size()));
    data->seek(data->size() - bytes);
  } else if (byte_skip > 0) {
    data->skip(std::uint64_t(byte_skip), "byte skip");
  }
  s.values = read_value_block(*data, block, *kind, big, std::size_t(count), "NRRD data");
  DataArray a;
  a.name = "values";
  a.components = veclen;
  a.file_type = *get("type");
  a.values = s.values;
  std::vector<DataArray> arrays{std::move(a)};
  s.values = {};
  Object obj = std::move(s);
  const ErrorLocation where = file_location(in.name(), header_end.byte_offset);
  attach_arrays(obj, arrays, o, report, where);
  return finish_import(std::move(obj), std::move(report), where);
}

}  // namespace tsubu::io
