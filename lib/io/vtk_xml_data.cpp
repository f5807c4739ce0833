// One <DataArray>'s values: ascii text, base64 ("binary", inline), or appended
// raw/base64 bytes, each binary form optionally in zlib-compressed blocks.
//
// Binary data start with a header of header_type words (UInt32 or UInt64, in
// the file's byte order). Uncompressed: one word, the byte count. Compressed
// (vtkZLibDataCompressor): the number of blocks, the uncompressed block size,
// the uncompressed size of the last block (0: a full block), then each block's
// compressed size; the zlib streams follow. In base64 VTK encodes the header
// and the data separately, so padding may appear mid-text: the decoder takes
// the text as a run of 4-character groups, each ending where its padding says.
#include <zlib.h>

#include <algorithm>
#include <array>
#include <sstream>

#include "io/readers.hpp"
#include "io/vtk_xml.hpp"
#include "tsubu/core/parallel.hpp"

namespace tsubu::io::vtkxml {

namespace {

// Sequential bytes of the binary forms, with an upper bound of what is left.
class Bytes {
 public:
  virtual ~Bytes() = default;
  virtual void read(unsigned char* dst, std::size_t n, const std::string& what) = 0;
  virtual std::uint64_t left() const = 0;
};

class FileBytes final : public Bytes {
 public:
  explicit FileBytes(InputStream& in) : in_(in) {}
  void read(unsigned char* dst, std::size_t n, const std::string& what) override {
    in_.read_bytes(dst, n, what);
  }
  std::uint64_t left() const override { return in_.remaining(); }

 private:
  InputStream& in_;
};

int base64_value(char ch) {
  if (ch >= 'A' && ch <= 'Z') return ch - 'A';
  if (ch >= 'a' && ch <= 'z') return ch - 'a' + 26;
  if (ch >= '0' && ch <= '9') return ch - '0' + 52;
  if (ch == '+') return 62;
  if (ch == '/') return 63;
  return -1;
}

// base64_value for every byte, -1 where it is not a digit ('=' and blanks too).
const std::array<signed char, 256>& base64_table() {
  static const std::array<signed char, 256> t = [] {
    std::array<signed char, 256> r{};
    for (int ch = 0; ch < 256; ++ch)
      r[std::size_t(ch)] = static_cast<signed char>(base64_value(char(ch)));
    return r;
  }();
  return t;
}

class Base64Bytes final : public Bytes {
 public:
  Base64Bytes(const Context& c, pugi::xml_node node, std::string_view text)
      : c_(c), node_(node), text_(text) {}

  void read(unsigned char* dst, std::size_t n, const std::string& what) override {
    const auto& table = base64_table();
    for (std::size_t done = 0; done < n;) {
      if (have_ == next_) {
        // Whole groups of four digits go straight into dst; padding, blanks and
        // bad characters are left to group(), which knows what they mean.
        const auto* t = reinterpret_cast<const unsigned char*>(text_.data());
        while (n - done >= 3 && pos_ + 4 <= text_.size()) {
          const int a = table[t[pos_]], b = table[t[pos_ + 1]], c = table[t[pos_ + 2]],
                    d = table[t[pos_ + 3]];
          if ((a | b | c | d) < 0) break;
          const std::uint32_t w = std::uint32_t(a) << 18 | std::uint32_t(b) << 12 |
                                  std::uint32_t(c) << 6 | std::uint32_t(d);
          dst[done] = static_cast<unsigned char>(w >> 16);
          dst[done + 1] = static_cast<unsigned char>(w >> 8);
          dst[done + 2] = static_cast<unsigned char>(w);
          done += 3;
          pos_ += 4;
        }
        if (done == n) break;
      }
      if (have_ == next_ && !group(what)) {
        fail(c_, node_,
             "truncated base64 data: " + what + " needs " + std::to_string(n) +
                 " bytes, the text ends after " + std::to_string(done));
      }
      const std::size_t k = std::min(n - done, std::size_t(have_ - next_));
      std::memcpy(dst + done, out_.data() + next_, k);
      next_ += int(k);
      done += k;
    }
  }
  std::uint64_t left() const override {
    return std::uint64_t(text_.size() - pos_) / 4 * 3 + std::uint64_t(have_ - next_);
  }

 private:
  // Decodes the next group of 4 characters; false at the end of the text.
  bool group(const std::string& what) {
    int v[4], got = 0, pad = 0;
    while (got < 4) {
      while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
      if (pos_ == text_.size()) break;
      const char ch = text_[pos_++];
      if (ch == '=' && got >= 2) {
        v[got++] = 0;
        ++pad;
        continue;
      }
      const int d = base64_value(ch);
      if (d < 0 || pad > 0)
        fail(c_, node_,
             "invalid base64 character '" + std::string(1, ch) + "' at character " +
                 std::to_string(pos_ - 1) + " of " + what);
      v[got++] = d;
    }
    if (got == 0) return false;
    if (got < 4) fail(c_, node_, "base64 data of " + what + " ends inside a 4-character group");
    const std::uint32_t w = std::uint32_t(v[0]) << 18 | std::uint32_t(v[1]) << 12 |
                            std::uint32_t(v[2]) << 6 | std::uint32_t(v[3]);
    out_ = {static_cast<unsigned char>(w >> 16), static_cast<unsigned char>(w >> 8),
            static_cast<unsigned char>(w)};
    have_ = 3 - pad;
    next_ = 0;
    return true;
  }

  const Context& c_;
  pugi::xml_node node_;
  std::string_view text_;
  std::size_t pos_ = 0;
  std::array<unsigned char, 3> out_{};
  int have_ = 0, next_ = 0;
};

std::string path_of(pugi::xml_node n) {
  std::string p;
  for (; n && n.type() == pugi::node_element; n = n.parent()) {
    std::string part = n.name();
    if (const char* name = n.attribute("Name").value(); *name)
      part += std::string("[") + name + "]";
    p = p.empty() ? part : part + "/" + p;
  }
  return p;
}

}  // namespace

ErrorLocation where(const Context& c, pugi::xml_node node) {
  ErrorLocation w = file_location(c.in.name());
  w.key = path_of(node);
  const std::ptrdiff_t off = node ? node.offset_debug() : -1;
  if (off >= 0 && std::size_t(off) <= c.xml.size()) {
    w.byte_offset = std::uint64_t(off);
    w.line = 1 + std::uint64_t(std::count(c.xml.begin(), c.xml.begin() + off, '\n'));
  }
  return w;
}

void fail(const Context& c, pugi::xml_node node, const std::string& message, ErrorKind kind) {
  throw Error(kind, message, where(c, node));
}

std::optional<ScalarKind> scalar_kind(std::string_view t) {
  if (t == "Int8" || t == "Char") return ScalarKind::I8;
  if (t == "UInt8" || t == "UnsignedChar") return ScalarKind::U8;
  if (t == "Int16" || t == "Short") return ScalarKind::I16;
  if (t == "UInt16" || t == "UnsignedShort") return ScalarKind::U16;
  if (t == "Int32" || t == "Int") return ScalarKind::I32;
  if (t == "UInt32" || t == "UnsignedInt") return ScalarKind::U32;
  if (t == "Int64" || t == "Long" || t == "LongLong" || t == "IdType") return ScalarKind::I64;
  if (t == "UInt64" || t == "UnsignedLong" || t == "UnsignedLongLong") return ScalarKind::U64;
  if (t == "Float32" || t == "Float") return ScalarKind::F32;
  if (t == "Float64" || t == "Double") return ScalarKind::F64;
  return std::nullopt;
}

ValueSource::ValueSource(Context& c, pugi::xml_node node, ScalarKind kind, std::uint64_t n,
                         const std::function<unsigned char*(std::size_t)>& sink)
    : ctx_(c), node_(node) {
  const std::string format = node.attribute("format").value();
  const std::string what = path_of(node);
  if (format == "ascii") {
    const std::string_view text = node.child_value();
    mem_ = std::make_unique<InputStream>(
        InputStream::from_memory(c.in.name(), text.data(), text.size()));
    enc_ = Encoding::Ascii;
    return;
  }
  std::unique_ptr<Bytes> bytes;
  bool from_file = false;
  if (format == "binary") {
    bytes = std::make_unique<Base64Bytes>(c, node, node.child_value());
  } else if (format == "appended") {
    const char* off_text = node.attribute("offset").value();
    std::uint64_t off = 0;
    if (!parse_number(std::string_view(off_text), off))
      fail(c, node, std::string("expected a non-negative integer offset, got '") + off_text + "'");
    if (c.raw_base) {
      const std::uint64_t avail = c.in.size() - *c.raw_base;
      if (off >= avail)
        fail(c, node,
             "offset " + std::to_string(off) + " is beyond the appended data (" +
                 std::to_string(avail) + " bytes)");
      c.in.seek(*c.raw_base + off);
      bytes = std::make_unique<FileBytes>(c.in);
      from_file = true;
    } else if (c.base64_text) {
      if (off >= c.base64_text->size())
        fail(c, node,
             "offset " + std::to_string(off) + " is beyond the appended data (" +
                 std::to_string(c.base64_text->size()) + " characters)");
      bytes = std::make_unique<Base64Bytes>(c, node, c.base64_text->substr(off));
    } else {
      fail(c, node, "format=\"appended\" but the file has no <AppendedData> element");
    }
  } else {
    fail(c, node, "expected format=\"ascii\", \"binary\" or \"appended\", got '" + format + "'");
  }
  enc_ = c.order;
  const bool swap = (c.order == Encoding::Big) != (std::endian::native == std::endian::big);
  const std::size_t hs = c.header64 ? 8 : 4;
  auto word = [&](const char* which) -> std::uint64_t {
    unsigned char p[8];
    bytes->read(p, hs, std::string("the header's ") + which);
    return hs == 8 ? detail::load<std::uint64_t>(p, swap) : detail::load<std::uint32_t>(p, swap);
  };
  const std::uint64_t expected = checked_mul(c.in, n, size_of(kind), what);
  const std::string values_text = std::to_string(n) + " values of " + std::string(to_string(kind));
  if (!c.zlib) {
    const std::uint64_t nbytes = word("byte count");
    if (nbytes != expected)
      fail(c, node,
           "the binary header says " + std::to_string(nbytes) + " bytes, expected " +
               std::to_string(expected) + " (" + values_text + ")");
    if (nbytes > bytes->left())
      fail(c, node,
           "truncated data: expected " + std::to_string(nbytes) + " bytes, at most " +
               std::to_string(bytes->left()) + " remain");
    if (from_file) return;  // read straight into the destination by the caller
    unsigned char* out = destination(sink, std::size_t(nbytes));
    bytes->read(out, std::size_t(nbytes), what);
  } else {
    const std::uint64_t blocks = word("block count");
    const std::uint64_t block_size = word("block size");
    const std::uint64_t last = word("last block size");
    if (blocks > bytes->left() / hs)
      fail(c, node,
           "the compression header claims " + std::to_string(blocks) + " blocks, but only " +
               std::to_string(bytes->left()) + " bytes remain");
    if (last > block_size)
      fail(c, node,
           "the last block size " + std::to_string(last) + " exceeds the block size " +
               std::to_string(block_size));
    std::vector<std::uint64_t> sizes(static_cast<std::size_t>(blocks));
    std::uint64_t compressed = 0;
    for (auto& s : sizes) {
      s = word("compressed block size");
      if (__builtin_add_overflow(compressed, s, &compressed))
        fail(c, node, "the compressed block sizes overflow 64 bits");
    }
    std::uint64_t total = 0;
    if (blocks > 0) {
      total = checked_mul(c.in, blocks - 1, block_size, what);
      if (__builtin_add_overflow(total, last ? last : block_size, &total))
        fail(c, node, "the block sizes overflow 64 bits");
    }
    if (total != expected)
      fail(c, node,
           "the compression header says " + std::to_string(total) +
               " uncompressed bytes, expected " + std::to_string(expected) + " (" + values_text +
               ")");
    if (compressed > bytes->left())
      fail(c, node,
           "the compressed blocks claim " + std::to_string(compressed) + " bytes, but at most " +
               std::to_string(bytes->left()) + " remain");
    // Deflate cannot expand data more than about 1032:1 (zlib's technical notes).
    if (total / 1032 > compressed + blocks)
      fail(c, node,
           "the compression header claims " + std::to_string(total) + " bytes from " +
               std::to_string(compressed) + " compressed bytes, more than deflate can expand");
    unsigned char* out = destination(sink, std::size_t(total));
    // All compressed blocks first (a tenth of the data or less), then the blocks
    // inflate in parallel, each straight into its place in the output.
    ArrayStorage<unsigned char> packed(static_cast<std::size_t>(compressed));
    bytes->read(packed.data(), packed.size(), "the compressed blocks");
    std::vector<std::uint64_t> starts(sizes.size() + 1, 0);
    for (std::size_t b = 0; b < sizes.size(); ++b) starts[b + 1] = starts[b] + sizes[b];
    auto usize_of = [&](std::size_t b) {
      return (b + 1 < sizes.size() || last == 0) ? block_size : last;
    };
    constexpr int kShort = 1;  // a block that inflated to fewer bytes than its header says
    std::vector<int> status(sizes.size(), Z_OK);
    parallel_for(sizes.size(), 16, Threading{}, [&](std::size_t b0, std::size_t b1) {
      for (std::size_t b = b0; b < b1; ++b) {
        uLongf got = uLongf(usize_of(b));
        const int rc =
            uncompress(out + b * block_size, &got, packed.data() + starts[b], uLong(sizes[b]));
        status[b] = rc != Z_OK ? rc : got != usize_of(b) ? kShort : Z_OK;
      }
    });
    // The first bad block is reported, whichever thread met it.
    for (std::size_t b = 0; b < sizes.size(); ++b) {
      const int rc = status[b];
      if (rc == Z_OK) continue;
      fail(c, node,
           "corrupt zlib block " + std::to_string(b) + " of " + std::to_string(blocks) +
               ": expected " + std::to_string(usize_of(b)) +
               " bytes (zlib: " + (rc == kShort ? "short block" : zError(rc)) + ")");
    }
  }
  if (sink) {
    sunk_ = true;
    return;
  }
  mem_ = std::make_unique<InputStream>(
      InputStream::from_memory(c.in.name(), bytes_.data(), bytes_.size()));
}

ValueSource::~ValueSource() = default;

namespace {

// Values whose file type is the type tsubu holds them in: base64 and zlib data
// are decoded straight into the array (one copy, not two) and swapped in place.
template <class T>
ValueArray read_direct(Context& c, pugi::xml_node array, ScalarKind kind, std::uint64_t n,
                       const std::string& what) {
  Array<T> a;
  ValueSource src(c, array, kind, n, [&](std::size_t bytes) {
    a = Array<T>(bytes / sizeof(T), Uninitialized{});
    return reinterpret_cast<unsigned char*>(a.data());
  });
  if (!src.decoded_into_sink())
    return src.read([&](InputStream& s, Encoding e) {
      return read_value_array(s, e, kind, std::size_t(n), what);
    });
  if constexpr (sizeof(T) > 1)
    if ((src.encoding() == Encoding::Big) != (std::endian::native == std::endian::big))
      detail::swap_in_place(a.data(), a.size());
  return a;
}

}  // namespace

ValueArray read_values(Context& c, pugi::xml_node array, ScalarKind kind, std::uint64_t n,
                       const std::string& what) {
  switch (kind) {
    case ScalarKind::U8:
      return read_direct<std::uint8_t>(c, array, kind, n, what);
    case ScalarKind::I16:
      return read_direct<std::int16_t>(c, array, kind, n, what);
    case ScalarKind::U16:
      return read_direct<std::uint16_t>(c, array, kind, n, what);
    case ScalarKind::I32:
      return read_direct<std::int32_t>(c, array, kind, n, what);
    case ScalarKind::F32:
      return read_direct<float>(c, array, kind, n, what);
    case ScalarKind::F64:
      return read_direct<double>(c, array, kind, n, what);
    default: {
      ValueSource src(c, array, kind, n);
      return src.read([&](InputStream& s, Encoding e) {
        return read_value_array(s, e, kind, std::size_t(n), what);
      });
    }
  }
}

}  // namespace tsubu::io::vtkxml
