#include "tsubu/core/error.hpp"

#include <sstream>

namespace tsubu {

std::string_view to_string(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::InvalidArgument:
      return "invalid argument";
    case ErrorKind::InvalidObject:
      return "invalid object";
    case ErrorKind::Io:
      return "i/o error";
    case ErrorKind::Parse:
      return "parse error";
    case ErrorKind::Unsupported:
      return "unsupported";
  }
  return "error";
}

namespace {
// "file:line: byte N: key: message", with only the parts that are known.
// (Built with a stream: GCC 12 warns falsely about chains of std::string +.)
std::string format(const std::string& message, const ErrorLocation& w) {
  std::ostringstream out;
  if (!w.file.empty()) {
    out << w.file;
    if (w.line) out << ':' << *w.line;
    out << ": ";
  } else if (w.line) {
    out << "line " << *w.line << ": ";
  }
  if (w.byte_offset) out << "byte " << *w.byte_offset << ": ";
  if (!w.key.empty()) out << w.key << ": ";
  out << message;
  return out.str();
}
}  // namespace

Error::Error(ErrorKind kind, std::string message, ErrorLocation where)
    : std::runtime_error(format(message, where)),
      kind_(kind),
      message_(std::move(message)),
      where_(std::move(where)) {}

}  // namespace tsubu
