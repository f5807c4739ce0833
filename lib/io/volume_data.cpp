#include "io/volume_data.hpp"

#include <zlib.h>

#include <sstream>

namespace tsubu::io {

namespace {

// Inflates gzip or zlib data from the stream into dst (exactly n bytes).
void inflate_into(InputStream& in, unsigned char* dst, std::size_t n, std::string_view what) {
  z_stream z{};
  // 15 + 32: a window of 2^15 and automatic gzip/zlib header detection (zlib.h).
  if (inflateInit2(&z, 15 + 32) != Z_OK) in.fail("zlib could not start", ErrorKind::Io);
  struct Guard {
    z_stream* z;
    ~Guard() { inflateEnd(z); }
  } guard{&z};
  unsigned char buf[1 << 16];
  std::size_t produced = 0;
  int rc = Z_OK;
  while (produced < n) {
    if (z.avail_in == 0) {
      const std::size_t got = in.read_some(buf, sizeof buf);
      if (got == 0) break;
      z.next_in = buf;
      z.avail_in = uInt(got);
    }
    const std::size_t want = std::min<std::size_t>(n - produced, 1u << 30);
    z.next_out = dst + produced;
    z.avail_out = uInt(want);
    rc = inflate(&z, Z_NO_FLUSH);
    produced += want - z.avail_out;
    if (rc == Z_STREAM_END) break;
    if (rc != Z_OK && rc != Z_BUF_ERROR) {
      std::ostringstream m;
      m << "corrupt gzip data in " << what << ": " << (z.msg ? z.msg : "zlib error") << " after "
        << produced << " of " << n << " bytes";
      in.fail(m.str());
    }
  }
  if (produced < n) {
    std::ostringstream m;
    m << "truncated gzip data in " << what << ": expected " << n << " bytes, got " << produced;
    in.fail(m.str());
  }
}

template <class T>
ValueArray read_typed(InputStream& in, BlockEncoding enc, ScalarKind kind, bool big, std::size_t n,
                      std::string_view what) {
  const Encoding order = big ? Encoding::Big : Encoding::Little;
  if (enc == BlockEncoding::Text) {
    in.require_tokens(n, what);
    Array<T> a(n, Uninitialized{});
    read_scalars(in, Encoding::Ascii, kind, a.data(), n, what);
    return ValueArray(std::move(a));
  }
  if (enc == BlockEncoding::Raw) {
    in.require(n, size_of(kind), what);
    Array<T> a(n, Uninitialized{});
    read_scalars(in, order, kind, a.data(), n, what);
    return ValueArray(std::move(a));
  }
  // Deflate cannot expand data more than about 1032:1 (zlib's technical notes).
  if (std::uint64_t(n) * size_of(kind) / 1032 > in.remaining())
    in.fail("the header claims " + std::to_string(n) + " values, more than the " +
            std::to_string(in.remaining()) + " compressed bytes left can hold");
  if (size_of(kind) != sizeof(T))
    in.fail("gzip data of this type is not supported", ErrorKind::Unsupported);
  Array<T> a(n, Uninitialized{});
  inflate_into(in, reinterpret_cast<unsigned char*>(a.data()), n * sizeof(T), what);
  const bool swap = sizeof(T) > 1 && (big != (std::endian::native == std::endian::big));
  if constexpr (sizeof(T) > 1)
    if (swap) detail::swap_in_place(a.data(), n);
  return ValueArray(std::move(a));
}

}  // namespace

ValueArray read_value_block(InputStream& in, BlockEncoding enc, ScalarKind kind, bool big,
                            std::size_t n, std::string_view what) {
  switch (value_type_for(kind)) {
    case DataType::U8:
      return read_typed<std::uint8_t>(in, enc, kind, big, n, what);
    case DataType::I16:
      if (kind == ScalarKind::I8 && enc == BlockEncoding::Gzip)
        in.fail("gzip int8 data is not supported", ErrorKind::Unsupported);
      return read_typed<std::int16_t>(in, enc, kind, big, n, what);
    case DataType::U16:
      return read_typed<std::uint16_t>(in, enc, kind, big, n, what);
    case DataType::I32:
      return read_typed<std::int32_t>(in, enc, kind, big, n, what);
    case DataType::F32:
      return read_typed<float>(in, enc, kind, big, n, what);
    case DataType::F64:
      return read_typed<double>(in, enc, kind, big, n, what);
  }
  return {};
}

}  // namespace tsubu::io
