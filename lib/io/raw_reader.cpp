// Raw volumes: values only, laid out as ImportOptions::raw says (dims, type,
// byte order, veclen, bytes to skip), x fastest.
#include "io/import_support.hpp"
#include "io/readers.hpp"
#include "io/volume_data.hpp"

namespace tsubu::io {

namespace {
ScalarKind kind_of(DataType t) {
  switch (t) {
    case DataType::U8:
      return ScalarKind::U8;
    case DataType::I16:
      return ScalarKind::I16;
    case DataType::U16:
      return ScalarKind::U16;
    case DataType::I32:
      return ScalarKind::I32;
    case DataType::F32:
      return ScalarKind::F32;
    case DataType::F64:
      return ScalarKind::F64;
  }
  return ScalarKind::U8;
}
}  // namespace

ImportResult read_raw(InputStream& in, const ImportOptions& o) {
  const RawVolumeParams& p = o.raw;
  const ErrorLocation where = file_location(in.name(), 0);
  if (p.dims.x == 0 || p.dims.y == 0 || p.dims.z == 0)
    throw Error(ErrorKind::InvalidArgument,
                "a raw volume needs its dimensions (ImportOptions::raw.dims, `--dims NXxNYxNZ`), "
                "each positive; got " +
                    std::to_string(p.dims.x) + "x" + std::to_string(p.dims.y) + "x" +
                    std::to_string(p.dims.z),
                where);
  if (p.veclen != 1 && p.veclen != 3)
    throw Error(ErrorKind::InvalidArgument, "raw.veclen must be 1 or 3", where);
  const ScalarKind kind = kind_of(p.type);
  const std::uint64_t count =
      checked_mul(in, checked_mul(in, std::uint64_t(p.dims.x) * p.dims.y, p.dims.z, "dims"),
                  std::uint64_t(p.veclen), "dims");
  const std::uint64_t bytes = checked_mul(in, count, size_of(kind), "dims");
  if (p.header_bytes > in.size() || bytes > in.size() - p.header_bytes)
    throw Error(ErrorKind::Parse,
                "the raw volume needs " + std::to_string(p.header_bytes) + " + " +
                    std::to_string(bytes) + " bytes (" + std::to_string(count) + " " +
                    std::string(to_string(p.type)) + " values), the file has " +
                    std::to_string(in.size()),
                where);
  ImportReport report;
  if (in.size() - p.header_bytes != bytes)
    report.notes.push_back(std::to_string(in.size() - p.header_bytes - bytes) +
                           " bytes after the volume's data are not read");
  in.skip(p.header_bytes, "header bytes");
  DataArray a;
  a.name = "values";
  a.components = p.veclen;
  a.file_type =
      std::string(to_string(p.type)) + (p.endian == Endian::Big ? " big-endian" : " little-endian");
  a.values = read_value_block(in, BlockEncoding::Raw, kind, p.endian == Endian::Big,
                              std::size_t(count), "raw volume data");
  StructuredVolumeObject s;
  s.dims = p.dims;
  s.spacing = p.spacing;
  s.origin = p.origin;
  for (int i = 0; i < 3; ++i)
    if (!(p.spacing[i] > 0) || !std::isfinite(p.spacing[i]))
      throw Error(ErrorKind::InvalidArgument, "raw.spacing must be positive and finite", where);
  std::vector<DataArray> arrays{std::move(a)};
  Object obj = std::move(s);
  attach_arrays(obj, arrays, o, report, where);
  return finish_import(std::move(obj), std::move(report), where);
}

}  // namespace tsubu::io
