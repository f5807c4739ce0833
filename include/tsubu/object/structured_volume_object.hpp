// A volume on a structured grid: uniform (origin + spacing), rectilinear (one
// coordinate array per axis) or curvilinear (one position per node). Node values
// are scalars (veclen 1) or vectors (veclen 3), in any of the six DataTypes,
// stored x fastest: index = (k * ny + j) * nx + i.
#pragma once

#include <cstdint>
#include <optional>

#include "tsubu/core/array.hpp"
#include "tsubu/core/error.hpp"
#include "tsubu/core/math.hpp"

namespace tsubu {

enum class GridType : std::uint8_t { Uniform, Rectilinear, Curvilinear };

struct ValueRange {
  double min = 0.0;
  double max = 1.0;
};

struct StructuredVolumeObject {
  GridType grid = GridType::Uniform;
  glm::uvec3 dims{0};  // nodes per axis
  glm::vec3 origin{0.0f};
  glm::vec3 spacing{1.0f};
  Array<float> coords[3];   // Rectilinear: dims[a] increasing coordinates per axis
  Array<glm::vec3> points;  // Curvilinear: one position per node
  ValueArray values;        // node values, veclen per node
  int veclen = 1;
  // The range the transfer function maps; when unset, the finite range of the data.
  std::optional<ValueRange> value_range;
  glm::mat4 xform{1.0f};

  std::size_t node_count() const {
    return std::size_t{dims.x} * std::size_t{dims.y} * std::size_t{dims.z};
  }
  std::size_t index(unsigned i, unsigned j, unsigned k) const {
    return (std::size_t{k} * dims.y + j) * dims.x + i;
  }
  // The user's range when set, else the data's finite range (scalars) or the
  // range of vector magnitudes.
  ValueRange range() const;
  Bounds bounds() const;
  Validation validate() const;
  StructuredVolumeObject clone() const;
};

}  // namespace tsubu
