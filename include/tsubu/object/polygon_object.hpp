// A triangle mesh with per-vertex or per-face colour, opacity and normal.
#pragma once

#include <cstdint>

#include "tsubu/core/array.hpp"
#include "tsubu/core/error.hpp"
#include "tsubu/core/math.hpp"
#include "tsubu/object/line_object.hpp"  // ColorBinding

namespace tsubu {

enum class NormalBinding : std::uint8_t { None, Vertex, Face };

struct PolygonObject {
  Array<glm::vec3> positions;
  Array<glm::uvec3> triangles;  // vertex indices, counter-clockwise seen from the front

  ColorBinding color_binding = ColorBinding::Object;  // Primitive = per face
  Array<glm::u8vec3> colors;
  glm::u8vec3 color{255, 255, 255};

  ColorBinding opacity_binding = ColorBinding::Object;  // Primitive = per face
  Array<float> opacities;                               // each in [0, 1]
  float opacity = 1.0f;

  NormalBinding normal_binding = NormalBinding::None;  // None: face normals computed
  Array<glm::vec3> normals;
  glm::mat4 xform{1.0f};

  std::size_t triangle_count() const { return triangles.size(); }
  Bounds bounds() const;
  Validation validate() const;
  PolygonObject clone() const;
  // True when every opacity (object, face or vertex) is 1.
  bool is_opaque() const;
};

}  // namespace tsubu
