#include "tsubu/core/array.hpp"

#include <cmath>
#include <limits>
#include <type_traits>

namespace tsubu {

std::string_view to_string(DataType type) {
  switch (type) {
    case DataType::U8:
      return "u8";
    case DataType::I16:
      return "i16";
    case DataType::U16:
      return "u16";
    case DataType::I32:
      return "i32";
    case DataType::F32:
      return "f32";
    case DataType::F64:
      return "f64";
  }
  return "?";
}

std::size_t size_of(DataType type) {
  switch (type) {
    case DataType::U8:
      return 1;
    case DataType::I16:
    case DataType::U16:
      return 2;
    case DataType::I32:
    case DataType::F32:
      return 4;
    case DataType::F64:
      return 8;
  }
  return 0;
}

std::pair<double, double> ValueArray::finite_range() const {
  return std::visit(
      [](const auto& a) {
        using T = typename std::decay_t<decltype(a)>::value_type;
        if constexpr (std::is_integral_v<T>) {
          // Every integer is finite: a plain min/max the compiler vectorises
          // (the double loop below ran at about a value per cycle, 35 ms for
          // a 35 M-voxel u8 volume, on every range() of a volume without a
          // value_range).
          if (a.empty()) return std::pair{0.0, 0.0};
          const T* p = a.data();
          T lo = p[0], hi = p[0];
          for (std::size_t i = 1; i < a.size(); ++i) {
            lo = p[i] < lo ? p[i] : lo;
            hi = p[i] > hi ? p[i] : hi;
          }
          return std::pair{static_cast<double>(lo), static_cast<double>(hi)};
        }
        double lo = std::numeric_limits<double>::infinity();
        double hi = -lo;
        for (const auto v : a) {
          const double d = static_cast<double>(v);
          if (!std::isfinite(d)) continue;
          lo = d < lo ? d : lo;
          hi = d > hi ? d : hi;
        }
        return lo <= hi ? std::pair{lo, hi} : std::pair{0.0, 0.0};
      },
      values_);
}

std::size_t ValueArray::non_finite_count() const {
  return std::visit(
      [](const auto& a) {
        std::size_t n = 0;
        using T = typename std::decay_t<decltype(a)>::value_type;
        if constexpr (std::is_floating_point_v<T>) {
          for (const auto v : a) n += std::isfinite(v) ? 0 : 1;
        }
        return n;
      },
      values_);
}

}  // namespace tsubu
