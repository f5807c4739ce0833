// One libFuzzer target per importer (the format is fixed at build time by
// TSUBU_FUZZ_FORMAT). Any input must end in an object or a tsubu::Error: an
// uncaught exception, a sanitizer report, a leak, a timeout or an allocation
// beyond libFuzzer's -malloc_limit_mb is a finding.
#include <cstdint>
#include <cstring>
#include <string>

#include "tsubu/io/importer.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace tsubu;
  ImportOptions o;
  const std::string format = TSUBU_FUZZ_FORMAT;
  o.format = parse_file_format(format);
  if (o.format == FileFormat::Raw) {
    // The first 4 bytes choose the raw layout; the rest is the file.
    if (size < 4) return 0;
    o.raw.dims = {1u + data[0] % 16u, 1u + data[1] % 16u, 1u + data[2] % 8u};
    o.raw.type = static_cast<DataType>(data[3] % 6);
    o.raw.endian = data[3] & 0x80 ? Endian::Big : Endian::Little;
    o.raw.veclen = data[3] & 0x40 ? 3 : 1;
    o.raw.header_bytes = (data[3] >> 3) & 7;
    data += 4;
    size -= 4;
  }
  try {
    const ImportResult r = import_memory("fuzz." + format, data, size, o);
    // A returned object is whole: validate() must agree.
    if (validate(r.object)) __builtin_trap();
  } catch (const Error&) {
  }
  return 0;
}
