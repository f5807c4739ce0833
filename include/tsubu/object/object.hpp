// Any tsubu object. A scene node holds one through a shared pointer, so several
// nodes (and several scenes) can show the same data without copying it.
#pragma once

#include <memory>
#include <variant>

#include "tsubu/object/line_object.hpp"
#include "tsubu/object/point_object.hpp"
#include "tsubu/object/polygon_object.hpp"
#include "tsubu/object/structured_volume_object.hpp"
#include "tsubu/object/unstructured_volume_object.hpp"

namespace tsubu {

using Object = std::variant<PointObject, LineObject, PolygonObject, StructuredVolumeObject,
                            UnstructuredVolumeObject>;

inline Bounds bounds_of(const Object& o) {
  return std::visit([](const auto& x) { return x.bounds(); }, o);
}
inline Validation validate(const Object& o) {
  return std::visit([](const auto& x) { return x.validate(); }, o);
}
inline const glm::mat4& xform_of(const Object& o) {
  return std::visit([](const auto& x) -> const glm::mat4& { return x.xform; }, o);
}
std::string_view type_name(const Object& o);

}  // namespace tsubu
