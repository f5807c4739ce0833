// AVS Field (.fld): an ASCII header ("# AVS" first, "key=value" lines: ndim,
// dim1..dim3, nspace, veclen, data, field uniform|rectilinear|irregular, label)
// and either the data embedded after two form feeds (native form: the values,
// veclen interleaved with dim1 fastest, then the coordinates as floats: uniform
// min and max per axis, rectilinear dim1 + dim2 + dim3 values, irregular each
// axis for every node), or "variable n" / "coord n" lines pointing at external
// files: file=, filetype=ascii|binary, skip= (lines for ascii, bytes for
// binary), offset= and stride= (in values). As described by the AVS "read
// field" module manual (AVS 5) and AVS/Express's Field File Format page.
// data=xdr_* is big-endian (XDR); other binary data is read little-endian.
#include <cctype>
#include <filesystem>
#include <map>
#include <sstream>

#include "io/import_support.hpp"
#include "io/readers.hpp"
#include "io/scalar_reader.hpp"

namespace tsubu::io {

namespace {

struct Source {  // one variable or coord line
  std::string file, filetype = "binary";
  std::uint64_t skip = 0, offset = 0, stride = 1;
  ErrorLocation where;
};

struct Header {
  std::map<std::string, std::pair<std::string, ErrorLocation>> keys;
  std::map<int, Source> variables, coords;
};

// "a = b" -> "a=b", comments cut: the tokens of one header line.
std::vector<std::string> tokens_of(std::string line) {
  if (const std::size_t h = line.find('#'); h != std::string::npos) line.resize(h);
  std::string joined;
  for (std::size_t i = 0; i < line.size(); ++i) {
    if (line[i] == '=') {
      while (!joined.empty() && std::isspace(static_cast<unsigned char>(joined.back())))
        joined.pop_back();
      joined += '=';
      while (i + 1 < line.size() && std::isspace(static_cast<unsigned char>(line[i + 1]))) ++i;
    } else {
      joined += line[i];
    }
  }
  std::vector<std::string> t;
  std::istringstream ss(joined);
  for (std::string w; ss >> w;) t.push_back(w);
  return t;
}

std::optional<std::pair<ScalarKind, Encoding>> data_type(const std::string& d) {
  if (d == "byte") return std::pair{ScalarKind::U8, Encoding::Little};
  if (d == "short") return std::pair{ScalarKind::I16, Encoding::Little};
  if (d == "integer" || d == "int") return std::pair{ScalarKind::I32, Encoding::Little};
  if (d == "float") return std::pair{ScalarKind::F32, Encoding::Little};
  if (d == "double") return std::pair{ScalarKind::F64, Encoding::Little};
  if (d == "xdr_short") return std::pair{ScalarKind::I16, Encoding::Big};
  if (d == "xdr_integer" || d == "xdr_int") return std::pair{ScalarKind::I32, Encoding::Big};
  if (d == "xdr_float") return std::pair{ScalarKind::F32, Encoding::Big};
  if (d == "xdr_double") return std::pair{ScalarKind::F64, Encoding::Big};
  return std::nullopt;
}

template <class T>
T read_one(InputStream& in, Encoding enc, ScalarKind kind, const std::string& what) {
  T v{};
  read_scalars(in, enc, kind, &v, 1, what);
  return v;
}

// n values from one external file into out[i * step] (step: veclen).
template <class T>
void read_external(const Source& s, const std::string& dir, Encoding enc, ScalarKind kind,
                   std::size_t n, T* out, std::size_t step, const std::string& what) {
  const std::filesystem::path p(s.file);
  InputStream in =
      InputStream::open_file(p.is_absolute() ? s.file : (std::filesystem::path(dir) / p).string());
  if (s.stride == 0) throw Error(ErrorKind::Parse, what + ": stride must be at least 1", s.where);
  // The last value's index: offset + (n - 1) * stride, checked before reading.
  std::uint64_t last = 0;
  if (__builtin_mul_overflow(std::uint64_t(n ? n - 1 : 0), s.stride, &last) ||
      __builtin_add_overflow(last, s.offset, &last))
    throw Error(ErrorKind::Parse, what + ": offset and stride overflow", s.where);
  if (s.filetype == "ascii") {
    std::string line;
    for (std::uint64_t l = 0; l < s.skip; ++l)
      if (!in.next_line(line))
        in.fail(what + ": the file ends within the " + std::to_string(s.skip) + " lines to skip");
    in.require_tokens(last + 1, what);
    for (std::uint64_t k = 0; k < s.offset; ++k) in.expect_token(what);
    for (std::size_t i = 0; i < n; ++i) {
      if (i)
        for (std::uint64_t k = 1; k < s.stride; ++k) in.expect_token(what);
      out[i * step] = read_one<T>(in, Encoding::Ascii, kind, what);
    }
    return;
  }
  if (s.filetype != "binary")
    throw Error(ErrorKind::Unsupported,
                what + ": filetype '" + s.filetype + "' is not supported; expected ascii or binary",
                s.where);
  if (s.skip > in.size())
    in.fail(what + ": skip=" + std::to_string(s.skip) + " is beyond the file's end");
  in.skip(s.skip, what);
  const std::size_t sz = size_of(kind);
  in.require(last + 1, sz, what);
  in.skip(s.offset * sz, what);
  if (s.stride == 1 && step == 1) return read_scalars(in, enc, kind, out, n, what);
  for (std::size_t i = 0; i < n; ++i) {
    if (i) in.skip((s.stride - 1) * sz, what);
    out[i * step] = read_one<T>(in, enc, kind, what);
  }
}

}  // namespace

ImportResult read_avs_field(InputStream& in, const ImportOptions& o) {
  std::string line;
  if (!in.next_line(line) || line.rfind("# AVS", 0) != 0)
    in.fail_at_token("expected '# AVS' at the start of the file");
  Header h;
  bool embedded = false;
  for (;;) {
    if (in.peek() == '\f') {
      in.get();
      if (in.get() != '\f') in.fail("expected two form feeds before the binary data");
      embedded = true;
      break;
    }
    if (!in.next_line(line)) break;
    const ErrorLocation w = in.token_where();
    auto t = tokens_of(line);
    if (t.empty()) continue;
    if (t[0] == "variable" || t[0] == "coord") {
      int idx = 0;
      if (t.size() < 2 || !parse_number(std::string_view(t[1]), idx) || idx < 1 || idx > 1024)
        throw Error(ErrorKind::Parse, "expected '" + t[0] + " n file=... filetype=...' with n >= 1",
                    w);
      Source s;
      s.where = w;
      for (std::size_t i = 2; i < t.size(); ++i) {
        const std::size_t eq = t[i].find('=');
        if (eq == std::string::npos)
          throw Error(ErrorKind::Parse, "expected key=value, got '" + t[i] + "'", w);
        const std::string k = t[i].substr(0, eq), v = t[i].substr(eq + 1);
        if (k == "file") {
          s.file = v;
        } else if (k == "filetype") {
          s.filetype = v;
        } else if (k == "skip" || k == "offset" || k == "stride") {
          std::uint64_t n = 0;
          if (!parse_number(std::string_view(v), n))
            throw Error(ErrorKind::Parse, k + ": expected a non-negative integer, got '" + v + "'",
                        w);
          (k == "skip" ? s.skip : k == "offset" ? s.offset : s.stride) = n;
        } else {
          throw Error(ErrorKind::Parse, "unknown key '" + k + "' in a " + t[0] + " line", w);
        }
      }
      if (s.file.empty())
        throw Error(ErrorKind::Parse, "expected file=... in the " + t[0] + " line", w);
      (t[0] == "variable" ? h.variables : h.coords)[idx] = s;
      continue;
    }
    for (const auto& kv : t) {
      const std::size_t eq = kv.find('=');
      if (eq == std::string::npos) {
        if (h.keys.count("label") && h.keys["label"].second.line == w.line) {
          h.keys["label"].first += " " + kv;  // label = a b c
          continue;
        }
        throw Error(ErrorKind::Parse, "expected key=value, got '" + kv + "'", w);
      }
      h.keys[kv.substr(0, eq)] = {kv.substr(eq + 1), w};
    }
  }
  const ErrorLocation end = in.where();
  auto get = [&](const std::string& k) -> const std::string* {
    const auto it = h.keys.find(k);
    return it == h.keys.end() ? nullptr : &it->second.first;
  };
  auto fail_key = [&](const std::string& k, const std::string& m,
                      ErrorKind kind = ErrorKind::Parse) {
    const auto it = h.keys.find(k);
    throw Error(kind, k + ": " + m, it == h.keys.end() ? end : it->second.second);
  };
  auto int_key = [&](const std::string& k, int lo, int hi) {
    const std::string* v = get(k);
    if (!v) throw Error(ErrorKind::Parse, "expected the key '" + k + "'", end);
    std::int64_t n = 0;
    if (!parse_number(std::string_view(*v), n) || n < lo || n > hi)
      fail_key(k, "expected an integer from " + std::to_string(lo) + " to " + std::to_string(hi) +
                      ", got '" + *v + "'");
    return int(n);
  };
  const int ndim = int_key("ndim", 1, 3);
  glm::uvec3 dims(1);
  for (int a = 0; a < ndim; ++a)
    dims[a] = unsigned(int_key("dim" + std::to_string(a + 1), 1, 1 << 30));
  const int nspace = get("nspace") ? int_key("nspace", 1, 3) : ndim;
  const int veclen = get("veclen") ? int_key("veclen", 1, 1024) : 1;
  if (!get("data")) throw Error(ErrorKind::Parse, "expected the key 'data'", end);
  const auto type = data_type(*get("data"));
  if (!type)
    fail_key("data",
             "unknown type '" + *get("data") +
                 "'; expected byte, short, integer, float, double or xdr_*",
             ErrorKind::Unsupported);
  const ScalarKind kind = type->first;
  const Encoding enc = type->second;
  const std::string field = get("field") ? *get("field") : "uniform";
  if (field != "uniform" && field != "rectilinear" && field != "irregular")
    fail_key("field", "expected uniform, rectilinear or irregular, got '" + field + "'");
  if (field == "irregular" && nspace != 3)
    fail_key("nspace", "an irregular field needs nspace=3", ErrorKind::Unsupported);
  const std::uint64_t n = checked_mul(in, checked_mul(in, dims.x, dims.y, "dims"), dims.z, "dims");
  const std::uint64_t total = checked_mul(in, n, std::uint64_t(veclen), "dims x veclen");
  const std::uint64_t ncoord = field == "uniform"       ? 2u * unsigned(nspace)
                               : field == "rectilinear" ? std::uint64_t(dims.x) + dims.y + dims.z
                                                        : 3 * n;
  const std::string dir = std::filesystem::path(in.name()).parent_path().string();

  ValueArray values;
  std::vector<float> coords;
  if (embedded) {
    values = read_value_array(in, enc, kind, std::size_t(total), "field data");
    in.require(ncoord, 4, "coordinates");
    coords.resize(std::size_t(ncoord));
    read_scalars(in, enc, ScalarKind::F32, coords.data(), coords.size(), "coordinates");
  } else {
    if (h.variables.empty())
      throw Error(ErrorKind::Parse,
                  "expected 'variable n file=...' lines or two form feeds and embedded data", end);
    for (int i = 1; i <= veclen; ++i)
      if (!h.variables.count(i))
        throw Error(ErrorKind::Parse,
                    "veclen=" + std::to_string(veclen) + " but no 'variable " + std::to_string(i) +
                        "' line",
                    end);
    // Every value takes at least one byte of its file: checked before the array
    // is allocated (an error in one file leaves no object behind).
    for (const auto& [i, s] : h.variables) {
      std::error_code ec;
      const std::filesystem::path f(s.file);
      const auto p = f.is_absolute() ? f : std::filesystem::path(dir) / f;
      const std::uint64_t bytes = std::filesystem::file_size(p, ec);
      if (ec)
        throw Error(ErrorKind::Io, "cannot open the variable file '" + p.string() + "'", s.where);
      if (bytes < n)
        throw Error(ErrorKind::Parse,
                    "the header claims " + std::to_string(n) + " nodes but '" + p.string() +
                        "' has only " + std::to_string(bytes) + " bytes",
                    s.where);
    }
    auto read_all = [&](auto& arr) {
      using T = std::decay_t<decltype(arr[0])>;
      for (int i = 1; i <= veclen; ++i)
        read_external<T>(h.variables[i], dir, enc, kind, std::size_t(n), arr.data() + (i - 1),
                         std::size_t(veclen), "variable " + std::to_string(i));
    };
    switch (value_type_for(kind)) {
      case DataType::U8: {
        Array<std::uint8_t> a(static_cast<std::size_t>(total));
        read_all(a);
        values = a;
        break;
      }
      case DataType::I16: {
        Array<std::int16_t> a(static_cast<std::size_t>(total));
        read_all(a);
        values = a;
        break;
      }
      case DataType::I32: {
        Array<std::int32_t> a(static_cast<std::size_t>(total));
        read_all(a);
        values = a;
        break;
      }
      case DataType::F32: {
        Array<float> a(static_cast<std::size_t>(total));
        read_all(a);
        values = a;
        break;
      }
      default: {
        Array<double> a(static_cast<std::size_t>(total));
        read_all(a);
        values = a;
        break;
      }
    }
    if (!h.coords.empty()) {
      coords.assign(std::size_t(ncoord), 0.0f);
      std::size_t at = 0;
      for (int a = 0; a < nspace; ++a) {
        const auto it = h.coords.find(a + 1);
        if (it == h.coords.end())
          throw Error(ErrorKind::Parse, "expected a 'coord " + std::to_string(a + 1) + "' line",
                      end);
        const std::size_t k = field == "uniform"       ? 2
                              : field == "rectilinear" ? dims[a]
                                                       : std::size_t(n);
        read_external<float>(it->second, dir, enc, ScalarKind::F32, k, coords.data() + at, 1,
                             "coord " + std::to_string(a + 1));
        at += k;
      }
    }
  }

  StructuredVolumeObject v;
  v.dims = dims;
  ImportReport report;
  if (field == "uniform") {
    v.grid = GridType::Uniform;
    for (int a = 0; a < nspace && !coords.empty(); ++a) {
      const float lo = coords[std::size_t(2 * a)], hi = coords[std::size_t(2 * a + 1)];
      if (!std::isfinite(lo) || !std::isfinite(hi) || (dims[a] > 1 && !(hi > lo)))
        throw Error(
            ErrorKind::Parse,
            "the extent of axis " + std::to_string(a + 1) + " must be finite with max > min", end);
      v.origin[a] = lo;
      v.spacing[a] = dims[a] > 1 ? (hi - lo) / float(dims[a] - 1) : 1.0f;
    }
  } else if (field == "rectilinear") {
    if (coords.empty()) throw Error(ErrorKind::Parse, "a rectilinear field needs coordinates", end);
    v.grid = GridType::Rectilinear;
    std::size_t at = 0;
    for (int a = 0; a < 3; ++a) {
      Array<float> c(dims[a]);
      for (std::size_t i = 0; i < dims[a]; ++i) {
        c[i] = a < nspace ? coords[at + i] : float(i);
        if (i && !(c[i] > c[i - 1]))
          throw Error(
              ErrorKind::Parse,
              "the coordinates of axis " + std::to_string(a + 1) + " must increase strictly", end);
      }
      if (a < nspace) at += dims[a];
      v.coords[a] = c;
    }
  } else {
    if (coords.empty()) throw Error(ErrorKind::Parse, "an irregular field needs coordinates", end);
    v.grid = GridType::Curvilinear;
    Array<glm::vec3> p(static_cast<std::size_t>(n));
    for (std::size_t i = 0; i < n; ++i)
      p[i] = {coords[i], coords[std::size_t(n) + i], coords[2 * std::size_t(n) + i]};
    check_finite_positions(p, end, "node");
    v.points = p;
  }
  std::vector<std::string> labels;
  if (const std::string* l = get("label")) labels = tokens_of(*l);
  std::vector<DataArray> arrays;
  const std::string type_name = *get("data");
  if (veclen == 1 || veclen == 3) {
    DataArray a;
    a.name = veclen == 1 && !labels.empty() ? labels[0] : "data";
    a.components = veclen;
    a.file_type = type_name;
    a.values = values;
    arrays.push_back(std::move(a));
  } else {
    // Other vector lengths: one scalar array per component.
    for (int c = 0; c < veclen; ++c) {
      DataArray a;
      a.name = std::size_t(c) < labels.size() ? labels[std::size_t(c)]
                                              : "component " + std::to_string(c + 1);
      a.file_type = type_name;
      std::visit(
          [&](const auto& src) {
            using T = std::decay_t<decltype(src[0])>;
            Array<T> dst(static_cast<std::size_t>(n));
            for (std::size_t i = 0; i < n; ++i)
              dst[i] = src[i * std::size_t(veclen) + std::size_t(c)];
            a.values = dst;
          },
          values.variant());
      arrays.push_back(std::move(a));
    }
  }
  Object obj = v;
  attach_arrays(obj, arrays, o, report, end);
  return finish_import(std::move(obj), std::move(report), end);
}

}  // namespace tsubu::io
