// Reading runs of numbers stored as one of the file formats' scalar types, as
// text or as binary of either byte order, converted to the type tsubu holds them
// in. Binary runs of the destination's own type are read straight into the
// destination and swapped in place; others go through a small stack buffer.
#pragma once

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>

#include "io/input_stream.hpp"
#include "tsubu/core/array.hpp"

namespace tsubu::io {

enum class ScalarKind : std::uint8_t { I8, U8, I16, U16, I32, U32, I64, U64, F32, F64 };
enum class Encoding : std::uint8_t { Ascii, Little, Big };

std::size_t size_of(ScalarKind kind);
bool is_integer(ScalarKind kind);
std::string_view to_string(ScalarKind kind);
// The tsubu value type that holds a file's values of this kind without loss
// (u32/i64/u64 become f64: exact up to 2^53).
DataType value_type_for(ScalarKind kind);

namespace detail {

template <class S>
S load(const unsigned char* p, bool swap) {
  S s;
  std::memcpy(&s, p, sizeof(S));
  if constexpr (sizeof(S) > 1) {
    if (swap) {
      using U =
          std::conditional_t<sizeof(S) == 2, std::uint16_t,
                             std::conditional_t<sizeof(S) == 4, std::uint32_t, std::uint64_t>>;
      U u;
      std::memcpy(&u, &s, sizeof(S));
      if constexpr (sizeof(S) == 2) u = __builtin_bswap16(u);
      if constexpr (sizeof(S) == 4) u = __builtin_bswap32(u);
      if constexpr (sizeof(S) == 8) u = __builtin_bswap64(u);
      std::memcpy(&s, &u, sizeof(S));
    }
  }
  return s;
}

// Converts one value; false when it does not fit T (integers) or T is an
// integer and the value is not integral.
template <class T, class S>
bool convert(S s, T& out) {
  if constexpr (std::is_floating_point_v<T>) {
    if constexpr (std::is_same_v<T, float> && std::is_same_v<S, double>) {
      constexpr double fmax = std::numeric_limits<float>::max();
      if (s > fmax) {
        out = std::numeric_limits<float>::infinity();
        return true;
      }
      if (s < -fmax) {
        out = -std::numeric_limits<float>::infinity();
        return true;
      }
    }
    out = static_cast<T>(s);
    return true;
  } else if constexpr (std::is_floating_point_v<S>) {
    // Only integral values within range: the plain conversion is UB otherwise.
    if (!(s >= static_cast<S>(std::numeric_limits<T>::min()) &&
          s <= static_cast<S>(std::numeric_limits<T>::max())))
      return false;
    const T t = static_cast<T>(s);
    if (static_cast<S>(t) != s) return false;
    out = t;
    return true;
  } else {
    if (!std::in_range<T>(s)) return false;
    out = static_cast<T>(s);
    return true;
  }
}

// Reverses the bytes of each of n values in place. Written on unsigned words
// through memcpy (no aliasing questions) so that the compiler turns it into a
// vector byte shuffle: a big-endian float block swaps at memory speed.
template <class T>
void swap_in_place(T* p, std::size_t n) {
  static_assert(sizeof(T) == 2 || sizeof(T) == 4 || sizeof(T) == 8);
  using U = std::conditional_t<sizeof(T) == 2, std::uint16_t,
                               std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>>;
  auto* b = reinterpret_cast<unsigned char*>(p);
  for (std::size_t i = 0; i < n; ++i) {
    U u;
    std::memcpy(&u, b + i * sizeof(U), sizeof(U));
    if constexpr (sizeof(U) == 2) u = __builtin_bswap16(u);
    if constexpr (sizeof(U) == 4) u = __builtin_bswap32(u);
    if constexpr (sizeof(U) == 8) u = __builtin_bswap64(u);
    std::memcpy(b + i * sizeof(U), &u, sizeof(U));
  }
}

// Bytes per read when values must be swapped: the stream's buffer size, so each
// chunk still goes from the kernel straight into the destination, and is swapped
// while it is in cache rather than in a second pass over hundreds of megabytes.
inline constexpr std::size_t kSwapChunkBytes = std::size_t{1} << 20;

template <class T, class S>
void read_binary_as(InputStream& in, bool swap, T* out, std::size_t n, std::string_view what) {
  if constexpr (std::is_same_v<T, S>) {
    if (!swap || sizeof(T) == 1) {
      in.read_bytes(out, n * sizeof(T), what);
      return;
    }
    if constexpr (sizeof(T) > 1) {
      constexpr std::size_t kChunk = kSwapChunkBytes / sizeof(T);
      for (std::size_t done = 0; done < n;) {
        const std::size_t k = std::min(kChunk, n - done);
        in.read_bytes(out + done, k * sizeof(T), what);
        swap_in_place(out + done, k);
        done += k;
      }
    }
  } else {
    constexpr std::size_t kChunk = 8192;
    unsigned char buf[kChunk * sizeof(S)];
    for (std::size_t done = 0; done < n;) {
      const std::size_t k = std::min(kChunk, n - done);
      in.read_bytes(buf, k * sizeof(S), what);
      for (std::size_t i = 0; i < k; ++i) {
        if (!convert(load<S>(buf + i * sizeof(S), swap), out[done + i])) {
          std::string m = std::string(what) + ": value " + std::to_string(done + i) +
                          " does not fit the type it is read into";
          in.fail(m);
        }
      }
      done += k;
    }
  }
}

}  // namespace detail

// Reads n values of `kind` into out. For text, each value is one token.
template <class T>
void read_scalars(InputStream& in, Encoding enc, ScalarKind kind, T* out, std::size_t n,
                  std::string_view what) {
  if (enc == Encoding::Ascii) {
    in.require_tokens(n, what);
    const char* what_kind = std::is_unsigned_v<T>                       ? "a non-negative integer"
                            : is_integer(kind) || std::is_integral_v<T> ? "an integer"
                                                                        : "a number";
    const std::string expected = std::string(what_kind) + " (" + std::string(what) + ")";
    for (std::size_t i = 0; i < n; ++i) {
      const std::string_view t = in.expect_token(expected);
      if (!parse_number(t, out[i]))
        in.fail_at_token("expected " + expected + ", got '" + std::string(t.substr(0, 40)) + "'");
    }
    return;
  }
  in.require(n, size_of(kind), what);
  const bool swap = (enc == Encoding::Big) != (std::endian::native == std::endian::big);
  switch (kind) {
    case ScalarKind::I8:
      return detail::read_binary_as<T, std::int8_t>(in, swap, out, n, what);
    case ScalarKind::U8:
      return detail::read_binary_as<T, std::uint8_t>(in, swap, out, n, what);
    case ScalarKind::I16:
      return detail::read_binary_as<T, std::int16_t>(in, swap, out, n, what);
    case ScalarKind::U16:
      return detail::read_binary_as<T, std::uint16_t>(in, swap, out, n, what);
    case ScalarKind::I32:
      return detail::read_binary_as<T, std::int32_t>(in, swap, out, n, what);
    case ScalarKind::U32:
      return detail::read_binary_as<T, std::uint32_t>(in, swap, out, n, what);
    case ScalarKind::I64:
      return detail::read_binary_as<T, std::int64_t>(in, swap, out, n, what);
    case ScalarKind::U64:
      return detail::read_binary_as<T, std::uint64_t>(in, swap, out, n, what);
    case ScalarKind::F32:
      return detail::read_binary_as<T, float>(in, swap, out, n, what);
    case ScalarKind::F64:
      return detail::read_binary_as<T, double>(in, swap, out, n, what);
  }
}

// Reads n values of `kind` into a new ValueArray of value_type_for(kind).
ValueArray read_value_array(InputStream& in, Encoding enc, ScalarKind kind, std::size_t n,
                            std::string_view what);

}  // namespace tsubu::io
