// Internal pieces of the VTK XML reader (.vti .vtu .vtp) shared by its two
// files: decoding one <DataArray>'s values (vtk_xml_data.cpp) and the datasets
// (vtk_xml_reader.cpp). File format: "VTK File Formats" (VTK User's Guide 11th
// ed., ch. 19, XML formats) and the VTK wiki page "VTK XML Formats" for
// header_type and the compressed-block header.
#pragma once

#include <pugixml.hpp>

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "io/input_stream.hpp"
#include "io/scalar_reader.hpp"

namespace tsubu::io::vtkxml {

// What the <VTKFile> element and the appended section say about binary data.
struct Context {
  InputStream& in;
  std::string_view xml;  // the parsed text (for line numbers)
  Encoding order = Encoding::Little;
  bool header64 = false;  // header_type="UInt64"
  bool zlib = false;      // compressor="vtkZLibDataCompressor"
  // <AppendedData encoding="raw">: the file offset of the byte after '_'.
  std::optional<std::uint64_t> raw_base;
  // <AppendedData encoding="base64">: the text after '_'.
  std::optional<std::string_view> base64_text;
};

// The element's path ("VTKFile/ImageData/Piece/PointData/DataArray[RTData]"),
// its byte offset and line in the file.
ErrorLocation where(const Context& c, pugi::xml_node node);
[[noreturn]] void fail(const Context& c, pugi::xml_node node, const std::string& message,
                       ErrorKind kind = ErrorKind::Parse);

// VTK's type names (Int8 .. Float64, and the old names Char, Int, Float ...).
std::optional<ScalarKind> scalar_kind(std::string_view vtk_type);

// The values of one <DataArray> (format ascii, binary or appended), ready to be
// read as n values of `kind` from stream() with encoding(). Raw appended data
// that is not compressed is read straight from the file (one copy); base64 and
// compressed data are decoded into a buffer first. Every size in a header is
// checked against the bytes that can be left before anything is allocated.
class ValueSource {
 public:
  // `sink`, when given, is asked (once the header is checked) for the place of
  // the decoded bytes: base64 and zlib data are then decoded straight into it,
  // in the file's byte order, and decoded_into_sink() says so.
  ValueSource(Context& c, pugi::xml_node array, ScalarKind kind, std::uint64_t n,
              const std::function<unsigned char*(std::size_t)>& sink = {});
  ValueSource(const ValueSource&) = delete;
  ValueSource& operator=(const ValueSource&) = delete;
  ~ValueSource();

  InputStream& stream() { return mem_ ? *mem_ : ctx_.in; }
  Encoding encoding() const { return enc_; }
  bool decoded_into_sink() const { return sunk_; }
  // Runs f(stream(), encoding()); errors from a decoded buffer are re-raised at
  // the element (their offsets are the buffer's, not the file's).
  template <class F>
  auto read(F&& f) {
    try {
      return f(stream(), enc_);
    } catch (const Error& e) {
      if (!mem_) throw;
      fail(ctx_, node_, e.message() + " (in the element's data)", e.kind());
    }
  }

 private:
  Context& ctx_;
  pugi::xml_node node_;
  Encoding enc_ = Encoding::Ascii;
  bool sunk_ = false;
  // Decoded data when there is no sink: not zero-filled first.
  ArrayStorage<unsigned char> bytes_;
  unsigned char* destination(const std::function<unsigned char*(std::size_t)>& sink,
                             std::size_t n) {
    if (sink) return sink(n);
    bytes_.resize(n);
    return bytes_.data();
  }
  std::unique_ptr<InputStream> mem_;
};

// Reads the array's n values into a new ValueArray of value_type_for(kind).
ValueArray read_values(Context& c, pugi::xml_node array, ScalarKind kind, std::uint64_t n,
                       const std::string& what);

}  // namespace tsubu::io::vtkxml
