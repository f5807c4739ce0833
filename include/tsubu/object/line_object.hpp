// Lines: strips, a single polyline through given vertices, several polylines,
// or independent segments, as in KVS's LineObject.
#pragma once

#include <cstdint>

#include "tsubu/core/array.hpp"
#include "tsubu/core/error.hpp"
#include "tsubu/core/math.hpp"

namespace tsubu {

enum class LineType : std::uint8_t {
  Strip,     // one line through all vertices in order; `connections` unused
  Uniline,   // one line through the vertices listed in `connections`
  Polyline,  // several lines; connections holds (first, last) vertex pairs
  Segment,   // independent segments; connections holds (a, b) vertex pairs
};

enum class ColorBinding : std::uint8_t { Object, Vertex, Primitive };

struct LineObject {
  LineType type = LineType::Strip;
  Array<glm::vec3> positions;
  Array<std::uint32_t> connections;
  // Per vertex (Vertex), per line or segment (Primitive), or `color` (Object).
  ColorBinding color_binding = ColorBinding::Object;
  Array<glm::u8vec3> colors;
  glm::u8vec3 color{255, 255, 255};
  // Empty: every vertex has `width`. Otherwise one width per vertex (object space).
  Array<float> widths;
  float width = 1.0f;
  float opacity = 1.0f;
  glm::mat4 xform{1.0f};

  // The number of lines (Strip, Uniline: 1; Polyline: pairs; Segment: pairs).
  std::size_t line_count() const;
  Bounds bounds() const;
  Validation validate() const;
  LineObject clone() const;
};

}  // namespace tsubu
