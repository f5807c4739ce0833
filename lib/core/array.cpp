#include "tsubu/core/array.hpp"

#include <cmath>
#include <limits>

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
