// A buffered output file that appears under its name only when complete: bytes
// go to "<path>.tmp~" and commit() renames it. Destroyed without commit(), the
// temporary is removed. Failures are Error(Io) with the path.
#pragma once

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "tsubu/core/error.hpp"

namespace tsubu::io {

class OutputFile {
 public:
  explicit OutputFile(std::string path);
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  void write(const void* data, std::size_t n);
  void text(std::string_view s) { write(s.data(), s.size()); }
  // One value in the given byte order.
  template <class T>
  void put(T v, bool big_endian) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (big_endian != (std::endian::native == std::endian::big))
      for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
    write(b, sizeof(T));
  }
  // n values in the given byte order (in chunks: no per-value call).
  template <class T>
  void put_array(const T* v, std::size_t n, bool big_endian) {
    if (sizeof(T) == 1 || big_endian == (std::endian::native == std::endian::big)) {
      write(v, n * sizeof(T));
      return;
    }
    unsigned char chunk[1 << 15];
    constexpr std::size_t per = sizeof(chunk) / sizeof(T);
    for (std::size_t i = 0; i < n; i += per) {
      const std::size_t k = std::min(per, n - i);
      std::memcpy(chunk, v + i, k * sizeof(T));
      for (std::size_t j = 0; j < k; ++j)
        for (std::size_t b = 0; b < sizeof(T) / 2; ++b)
          std::swap(chunk[j * sizeof(T) + b], chunk[j * sizeof(T) + sizeof(T) - 1 - b]);
      write(chunk, k * sizeof(T));
    }
  }
  void commit();
  const std::string& path() const { return path_; }

 private:
  void flush();
  std::string path_, tmp_;
  std::FILE* f_ = nullptr;
  std::vector<unsigned char> buf_;
  bool committed_ = false;
};

// Shortest text that reads back as the same float / double.
std::string format_number(double v);
std::string format_number(float v);

}  // namespace tsubu::io
