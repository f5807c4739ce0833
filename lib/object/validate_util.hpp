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

// The first position with a NaN or infinite coordinate, as an error. Both
// sweeps below run over blocks of points in parallel (the caller's task
// arena), branch-free inside a block so that the compiler vectorises them:
// every frame validates and bounds every object, and a serial sweep over the
// 100 MB of a large particle set cost about 10 ms each (docs/particles.md).
// The results do not depend on the blocks or threads: the first bad index,
// and the minima and maxima Bounds::extend gives (up to the sign of a zero).
Validation check_finite_positions(const Array<glm::vec3>& p, const char* what);
// The bounds of the finite positions (empty when there are none), transformed.
Bounds bounds_of_points(const Array<glm::vec3>& p, const glm::mat4& xform);

}  // namespace tsubu::detail
