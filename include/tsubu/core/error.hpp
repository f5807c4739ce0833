// Typed errors. The library never prints and never exits: it throws an Error
// (or returns one from validate()), and the caller decides what to do.
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace tsubu {

enum class ErrorKind : std::uint8_t {
  InvalidArgument,  // a parameter the caller passed is out of range
  InvalidObject,    // an object's arrays break one of its invariants
  Io,               // a file could not be opened, read or written
  Parse,            // a file's content is not what its format says
  Unsupported,      // valid input that tsubu does not handle (yet)
};

std::string_view to_string(ErrorKind kind);

// Where an input error was found. Every field is optional; what() prints those set.
struct ErrorLocation {
  std::string file;
  std::optional<std::uint64_t> line;         // 1-based
  std::optional<std::uint64_t> byte_offset;  // 0-based, from the start of the file
  std::string key;                           // a key path in a structured file (a.b[2].c)
};

class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, std::string message, ErrorLocation where = {});

  ErrorKind kind() const { return kind_; }
  const std::string& message() const { return message_; }
  const ErrorLocation& where() const { return where_; }

 private:
  ErrorKind kind_;
  std::string message_;
  ErrorLocation where_;
};

// What validate() returns: nothing when the object is sound, else the first
// broken invariant.
using Validation = std::optional<Error>;

inline Error invalid_object(std::string message) {
  return Error(ErrorKind::InvalidObject, std::move(message));
}
inline Error invalid_argument(std::string message) {
  return Error(ErrorKind::InvalidArgument, std::move(message));
}

}  // namespace tsubu
