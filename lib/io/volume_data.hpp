// Reading a block of volume values (raw bytes, gzip-compressed bytes or text)
// straight into the array the volume keeps: shared by the NRRD and raw readers.
#pragma once

#include "io/input_stream.hpp"
#include "io/scalar_reader.hpp"

namespace tsubu::io {

enum class BlockEncoding : std::uint8_t { Raw, Gzip, Text };

// n values of `kind`, stored with byte order `endian` (ignored for text and for
// one-byte kinds), from `in`'s current position.
ValueArray read_value_block(InputStream& in, BlockEncoding encoding, ScalarKind kind,
                            bool big_endian, std::size_t n, std::string_view what);

}  // namespace tsubu::io
