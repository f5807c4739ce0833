// Helpers shared by the objects' validate() functions.
#pragma once

#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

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
// The first of idx[0, count) that is n or more, or count when there is none:
// the index arrays of meshes and lines (4 M entries for a mesh of 1 M
// tetrahedra, which a serial loop with an early exit took ~3 ms to check every
// frame). Blocks in parallel, each a branch-free maximum the compiler
// vectorises; only a block whose maximum is out of range is searched.
std::size_t first_index_not_below(const std::uint32_t* idx, std::size_t count, std::size_t n);
// The bounds of the finite positions (empty when there are none), transformed.
Bounds bounds_of_points(const Array<glm::vec3>& p, const glm::mat4& xform);

// One frame validates every object and then asks for its bounds: two sweeps
// over the same positions (100 MB for a large particle set, each bound by
// memory bandwidth). While a memo is alive on a thread (the compositor keeps
// one for a frame), check_finite_positions of an array of kMinPoints or more
// also computes the bounds in its pass and keeps them, and bounds_of_points of
// the same storage, data and size on that thread takes them: the bounds of
// one sweep, the same bytes (the same blocks, combined in the same order).
// Only for a span in which nothing writes the positions: the memo does not
// see writes.
class PositionSweepMemo {
 public:
  static constexpr std::size_t kMinPoints = std::size_t(1) << 15;

  PositionSweepMemo();  // this thread's memo until destroyed (then the previous one again)
  ~PositionSweepMemo();
  PositionSweepMemo(const PositionSweepMemo&) = delete;
  PositionSweepMemo& operator=(const PositionSweepMemo&) = delete;

 private:
  friend Validation check_finite_positions(const Array<glm::vec3>& p, const char* what);
  friend Bounds bounds_of_points(const Array<glm::vec3>& p, const glm::mat4& xform);
  struct Entry {
    const void* identity;
    std::weak_ptr<const void> alive;  // so a storage freed and another made there never matches
    const glm::vec3* data;
    std::size_t size;
    Bounds box;  // before the xform
  };
  std::vector<Entry> entries_;
  PositionSweepMemo* previous_;
};

}  // namespace tsubu::detail
