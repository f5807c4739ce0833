// A set of points (particles): positions with optional per-point colour,
// normal and size. Particle sets for ensemble rendering are contiguous runs of
// points described by set_offsets.
#pragma once

#include <cstdint>

#include "tsubu/core/array.hpp"
#include "tsubu/core/error.hpp"
#include "tsubu/core/math.hpp"

namespace tsubu {

struct PointObject {
  Array<glm::vec3> positions;
  // Empty: every point has `color`. Otherwise one colour per point.
  Array<glm::u8vec3> colors;
  glm::u8vec3 color{255, 255, 255};
  // Empty: no normals (unshaded). Otherwise one unit normal per point.
  Array<glm::vec3> normals;
  // Empty: none. Otherwise one octahedral 32-bit normal per point
  // (tsubu/object/packed_normal.hpp; 0 = no normal), 4 bytes instead of 12: what
  // particle mappers write. A renderer uses `normals` when both are set.
  Array<std::uint32_t> packed_normals;
  // Empty: none. Otherwise one 32-bit word per point holding both an RGB565
  // colour and an 8+8-bit octahedral normal (tsubu/object/packed_point.hpp):
  // with the position, 16 bytes per point. What particle mappers write with
  // ParticleSamplingParams::compact; it takes the place of `colors` and
  // `packed_normals` (a renderer uses it when it is set).
  Array<std::uint32_t> packed_color_normals;
  // Empty: every point has `size`. Otherwise one size per point (the renderer
  // decides the unit: pixels or object-space diameter).
  Array<float> sizes;
  float size = 1.0f;
  // Empty: one set holding all points. Otherwise set k is the points
  // [set_offsets[k], set_offsets[k+1]); size is the number of sets + 1.
  Array<std::uint64_t> set_offsets;
  glm::mat4 xform{1.0f};

  std::size_t point_count() const { return positions.size(); }
  std::size_t set_count() const { return set_offsets.empty() ? 1 : set_offsets.size() - 1; }
  Bounds bounds() const;
  Validation validate() const;
  PointObject clone() const;
};

}  // namespace tsubu
