#include "tsubu/object/object.hpp"

namespace tsubu {

std::string_view type_name(const Object& o) {
  static constexpr std::string_view names[] = {"PointObject", "LineObject", "PolygonObject",
                                               "StructuredVolumeObject",
                                               "UnstructuredVolumeObject"};
  return names[o.index()];
}

}  // namespace tsubu
