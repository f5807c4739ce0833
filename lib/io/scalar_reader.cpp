#include "io/scalar_reader.hpp"

namespace tsubu::io {

std::size_t size_of(ScalarKind kind) {
  switch (kind) {
    case ScalarKind::I8:
    case ScalarKind::U8:
      return 1;
    case ScalarKind::I16:
    case ScalarKind::U16:
      return 2;
    case ScalarKind::I32:
    case ScalarKind::U32:
    case ScalarKind::F32:
      return 4;
    case ScalarKind::I64:
    case ScalarKind::U64:
    case ScalarKind::F64:
      return 8;
  }
  return 1;
}

bool is_integer(ScalarKind kind) {
  return kind != ScalarKind::F32 && kind != ScalarKind::F64;
}

std::string_view to_string(ScalarKind kind) {
  switch (kind) {
    case ScalarKind::I8:
      return "i8";
    case ScalarKind::U8:
      return "u8";
    case ScalarKind::I16:
      return "i16";
    case ScalarKind::U16:
      return "u16";
    case ScalarKind::I32:
      return "i32";
    case ScalarKind::U32:
      return "u32";
    case ScalarKind::I64:
      return "i64";
    case ScalarKind::U64:
      return "u64";
    case ScalarKind::F32:
      return "f32";
    case ScalarKind::F64:
      return "f64";
  }
  return "?";
}

DataType value_type_for(ScalarKind kind) {
  switch (kind) {
    case ScalarKind::U8:
      return DataType::U8;
    case ScalarKind::I8:
    case ScalarKind::I16:
      return DataType::I16;
    case ScalarKind::U16:
      return DataType::U16;
    case ScalarKind::I32:
      return DataType::I32;
    case ScalarKind::F32:
      return DataType::F32;
    case ScalarKind::U32:
    case ScalarKind::I64:
    case ScalarKind::U64:
    case ScalarKind::F64:
      return DataType::F64;
  }
  return DataType::F64;
}

namespace {
template <class T>
ValueArray read_typed(InputStream& in, Encoding enc, ScalarKind kind, std::size_t n,
                      std::string_view what) {
  // The count was checked against the file before this allocation.
  if (enc == Encoding::Ascii)
    in.require_tokens(n, what);
  else
    in.require(n, size_of(kind), what);
  Array<T> a(n, Uninitialized{});
  read_scalars(in, enc, kind, a.data(), n, what);
  return ValueArray(std::move(a));
}
}  // namespace

ValueArray read_value_array(InputStream& in, Encoding enc, ScalarKind kind, std::size_t n,
                            std::string_view what) {
  switch (value_type_for(kind)) {
    case DataType::U8:
      return read_typed<std::uint8_t>(in, enc, kind, n, what);
    case DataType::I16:
      return read_typed<std::int16_t>(in, enc, kind, n, what);
    case DataType::U16:
      return read_typed<std::uint16_t>(in, enc, kind, n, what);
    case DataType::I32:
      return read_typed<std::int32_t>(in, enc, kind, n, what);
    case DataType::F32:
      return read_typed<float>(in, enc, kind, n, what);
    case DataType::F64:
      return read_typed<double>(in, enc, kind, n, what);
  }
  return {};
}

}  // namespace tsubu::io
