// NRRD (attached header, raw or gzip) and raw values for uniform volumes.
#include <zlib.h>

#include <sstream>

#include "io/output_file.hpp"
#include "tsubu/io/exporter.hpp"

namespace tsubu {

namespace {

const char* nrrd_type(DataType t) {
  switch (t) {
    case DataType::U8:
      return "uint8";
    case DataType::I16:
      return "int16";
    case DataType::U16:
      return "uint16";
    case DataType::I32:
      return "int32";
    case DataType::F32:
      return "float";
    case DataType::F64:
      return "double";
  }
  return "?";
}

void check_uniform(const StructuredVolumeObject& v, const char* format) {
  if (auto e = v.validate())
    throw Error(ErrorKind::InvalidObject, "cannot write an invalid volume: " + e->message());
  if (v.grid != GridType::Uniform)
    throw Error(ErrorKind::Unsupported,
                std::string(format) +
                    " holds uniform grids only; write a rectilinear or curvilinear grid as VTK");
}

// The values as little-endian bytes (a copy only on big-endian machines).
template <class F>
void with_le_bytes(const ValueArray& values, F&& f) {
  std::visit(
      [&](const auto& a) {
        using T = typename std::decay_t<decltype(a)>::value_type;
        if constexpr (std::endian::native == std::endian::little || sizeof(T) == 1) {
          f(reinterpret_cast<const unsigned char*>(a.data()), a.size() * sizeof(T));
        } else {
          std::vector<unsigned char> b(a.size() * sizeof(T));
          std::memcpy(b.data(), a.data(), b.size());
          for (std::size_t i = 0; i < a.size(); ++i)
            std::reverse(&b[i * sizeof(T)], &b[(i + 1) * sizeof(T)]);
          f(b.data(), b.size());
        }
      },
      values.variant());
}

}  // namespace

void write_nrrd(const std::string& path, const StructuredVolumeObject& v, bool gzip) {
  check_uniform(v, "NRRD");
  std::ostringstream h;
  const bool vec = v.veclen == 3;
  h << "NRRD0004\n# written by tsubu\ntype: " << nrrd_type(v.values.type())
    << "\ndimension: " << (vec ? 4 : 3) << "\nsizes: " << (vec ? "3 " : "") << v.dims.x << " "
    << v.dims.y << " " << v.dims.z
    << "\nspace dimension: 3\nspace directions: " << (vec ? "none " : "") << "("
    << io::format_number(v.spacing.x) << ",0,0) (0," << io::format_number(v.spacing.y)
    << ",0) (0,0," << io::format_number(v.spacing.z) << ")\nspace origin: ("
    << io::format_number(v.origin.x) << "," << io::format_number(v.origin.y) << ","
    << io::format_number(v.origin.z) << ")\nendian: little\nencoding: " << (gzip ? "gzip" : "raw")
    << "\n\n";
  io::OutputFile f(path);
  f.text(h.str());
  with_le_bytes(v.values, [&](const unsigned char* p, std::size_t n) {
    if (!gzip) {
      f.write(p, n);
      return;
    }
    z_stream z{};
    // 15 + 16: a gzip wrapper, as NRRD's "gzip" encoding means (zlib.h deflateInit2).
    if (deflateInit2(&z, Z_DEFAULT_COMPRESSION, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK)
      throw Error(ErrorKind::Io, "zlib could not start");
    unsigned char out[1 << 16];
    std::size_t done = 0;
    int rc = Z_OK;
    do {
      if (z.avail_in == 0 && done < n) {
        const std::size_t k = std::min<std::size_t>(n - done, 1u << 30);
        z.next_in = const_cast<unsigned char*>(p + done);
        z.avail_in = uInt(k);
        done += k;
      }
      z.next_out = out;
      z.avail_out = sizeof out;
      rc = deflate(&z, done == n ? Z_FINISH : Z_NO_FLUSH);
      f.write(out, sizeof out - z.avail_out);
    } while (rc != Z_STREAM_END);
    deflateEnd(&z);
  });
  f.commit();
}

void write_raw(const std::string& path, const StructuredVolumeObject& v) {
  check_uniform(v, "raw");
  io::OutputFile f(path);
  with_le_bytes(v.values, [&](const unsigned char* p, std::size_t n) { f.write(p, n); });
  f.commit();
}

}  // namespace tsubu
