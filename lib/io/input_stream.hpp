// The byte and text reader under every importer. It reads a file through a
// fixed buffer (binary blocks go straight into their destination, so an import
// holds one copy of the data), or bytes already in memory, and knows at every
// moment its byte offset and, while the content is text, its line number: every
// error it raises names the file, the line or byte, and what was expected.
#pragma once

#include <charconv>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "tsubu/core/error.hpp"

namespace tsubu::io {

inline ErrorLocation file_location(std::string file, std::optional<std::uint64_t> byte = {},
                                   std::optional<std::uint64_t> line = {}) {
  ErrorLocation w;
  w.file = std::move(file);
  w.byte_offset = byte;
  w.line = line;
  return w;
}

class InputStream {
 public:
  // Throws Error(Io) when the path cannot be opened or is not a regular file.
  static InputStream open_file(const std::string& path);
  // `data` must outlive the stream.
  static InputStream from_memory(std::string name, const void* data, std::size_t size);

  InputStream(InputStream&&) noexcept;
  InputStream& operator=(InputStream&&) noexcept;
  ~InputStream();

  const std::string& name() const { return name_; }
  std::uint64_t size() const { return size_; }
  std::uint64_t offset() const { return window_offset_ + std::uint64_t(cur_ - begin_); }
  std::uint64_t remaining() const { return size_ - offset(); }
  bool at_end() { return cur_ == end_ && !refill(); }

  // Where the next byte is; after binary data the line is no longer known.
  ErrorLocation where() const;
  // Where the last token returned by next_token() began.
  ErrorLocation token_where() const;
  [[noreturn]] void fail(const std::string& message, ErrorKind kind = ErrorKind::Parse) const;
  [[noreturn]] void fail_at_token(const std::string& message,
                                  ErrorKind kind = ErrorKind::Parse) const;

  int peek() { return (cur_ != end_ || refill()) ? *cur_ : -1; }
  int get() {
    if (cur_ == end_ && !refill()) return -1;
    const int c = *cur_++;
    if (c == '\n') ++line_;
    return c;
  }

  // --- text -----------------------------------------------------------------
  // The next whitespace-separated token (empty at the end of the file). The view
  // stays valid until the next call that reads.
  std::string_view next_token();
  // The next token, or an error "unexpected end of file: expected <what>".
  std::string_view expect_token(std::string_view what);
  // The rest of the current line (without '\n' or '\r\n'); false at end of file.
  bool next_line(std::string& line);
  // Skips blanks and tabs up to and including the end of the line; anything else
  // there is an error. Binary data in VTK and PLY start right after that newline.
  void finish_line(std::string_view what);
  void skip_whitespace();

  template <class T>
  T next_number(std::string_view what);

  // --- binary ---------------------------------------------------------------
  // Exactly n bytes, or an error saying how many were expected and how many remain.
  void read_bytes(void* dst, std::size_t n, std::string_view what);
  // Up to n bytes; returns how many (0 at the end).
  std::size_t read_some(void* dst, std::size_t n);
  void skip(std::uint64_t n, std::string_view what);
  // Makes the next n bytes (n <= 64 KiB) readable in one piece without copying
  // them out: a pointer to them, or nullptr when fewer than n remain. advance()
  // consumes them. Fixed-size binary records are decoded in place this way.
  const unsigned char* ensure(std::size_t n) {
    lines_known_ = false;
    if (std::size_t(end_ - cur_) >= n) return cur_;
    return ensure_slow(n);
  }
  void advance(std::size_t n) { cur_ += n; }
  void seek(std::uint64_t offset);
  // Back to the start, with line numbers known again.
  void rewind() {
    seek(0);
    line_ = 1;
    lines_known_ = true;
  }

  // Header counts are checked against the bytes left BEFORE anything is allocated:
  // `count` items of at least `min_bytes_each` bytes must fit in what remains.
  void require(std::uint64_t count, std::uint64_t min_bytes_each, std::string_view what) const;
  // The same for `count` text tokens (each at least one character and a separator).
  void require_tokens(std::uint64_t count, std::string_view what) const { require(count, 2, what); }

 private:
  InputStream() = default;
  bool refill();
  const unsigned char* ensure_slow(std::size_t n);

  std::string name_;
  int fd_ = -1;
  std::unique_ptr<unsigned char[]> buffer_;
  std::size_t buffer_size_ = 0;
  const unsigned char* begin_ = nullptr;
  const unsigned char* cur_ = nullptr;
  const unsigned char* end_ = nullptr;
  std::uint64_t window_offset_ = 0;  // file offset of begin_
  std::uint64_t size_ = 0;
  std::uint64_t line_ = 1;
  bool lines_known_ = true;
  std::string token_;
  std::uint64_t token_offset_ = 0;
  std::uint64_t token_line_ = 1;
};

// Parses a whole token as a number of type T. Floating types accept nan/inf;
// integers must be integral and in T's range. False when the token is not that.
template <class T>
bool parse_number(std::string_view token, T& out) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  const char* first = token.data();
  const char* last = first + token.size();
  if constexpr (std::is_floating_point_v<T>) {
    double d = 0.0;
    const auto r = std::from_chars(first, last, d);
    if (r.ec != std::errc() || r.ptr != last) return false;
    if constexpr (std::is_same_v<T, float>) {
      // A double beyond float's range must become an infinity explicitly: the
      // plain conversion is undefined behaviour.
      constexpr double fmax = std::numeric_limits<float>::max();
      if (d > fmax) {
        out = std::numeric_limits<float>::infinity();
        return true;
      }
      if (d < -fmax) {
        out = -std::numeric_limits<float>::infinity();
        return true;
      }
    }
    out = static_cast<T>(d);
    return true;
  } else {
    const auto r = std::from_chars(first, last, out);
    return r.ec == std::errc() && r.ptr == last && first != last;
  }
}

template <class T>
T InputStream::next_number(std::string_view what) {
  const std::string_view t = expect_token(what);
  T v{};
  if (!parse_number(t, v)) {
    std::string m = "expected ";
    m.append(what);
    m.append(", got '");
    m.append(t.substr(0, 40));
    m.append("'");
    fail_at_token(m);
  }
  return v;
}

}  // namespace tsubu::io
