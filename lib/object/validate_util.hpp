// Helpers shared by the objects' validate() functions.
#pragma once

#include <cmath>
#include <string>

#include "tsubu/core/array.hpp"
#include "tsubu/core/error.hpp"
#include "tsubu/core/math.hpp"

namespace tsubu::detail {

inline std::string count_message(const char* what, std::size_t got, const std::string& expected) {
  return std::string(what) + " has " + std::to_string(got) + " entries, expected " + expected;
}

// An optional per-element array: empty, or exactly n entries.
template <class T>
Validation check_optional_count(const Array<T>& a, std::size_t n, const char* what) {
  if (!a.empty() && a.size() != n)
    return invalid_object(count_message(what, a.size(), "0 or " + std::to_string(n)));
  return std::nullopt;
}

inline Validation check_finite_positions(const Array<glm::vec3>& p, const char* what) {
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto& v = p[i];
    if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z))
      return invalid_object(std::string(what) + "[" + std::to_string(i) + "] is not finite");
  }
  return std::nullopt;
}

inline Bounds bounds_of_points(const Array<glm::vec3>& p, const glm::mat4& xform) {
  Bounds b;
  for (const auto& v : p) b.extend(v);
  return b.transformed(xform);
}

}  // namespace tsubu::detail
