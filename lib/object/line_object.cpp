#include "tsubu/object/line_object.hpp"

#include "object/validate_util.hpp"

namespace tsubu {

std::size_t LineObject::line_count() const {
  switch (type) {
    case LineType::Strip:
      return positions.size() >= 2 ? 1 : 0;
    case LineType::Uniline:
      return connections.size() >= 2 ? 1 : 0;
    case LineType::Polyline:
    case LineType::Segment:
      return connections.size() / 2;
  }
  return 0;
}

Bounds LineObject::bounds() const {
  Bounds b = detail::bounds_of_points(positions, xform);
  // Widths reach out of the centre line: grow by half the widest.
  float w = width;
  for (float x : widths) w = std::max(w, x);
  if (!b.empty()) {
    b.min -= glm::vec3(0.5f * w);
    b.max += glm::vec3(0.5f * w);
  }
  return b;
}

Validation LineObject::validate() const {
  const std::size_t n = positions.size();
  if (auto e = detail::check_finite_positions(positions, "positions")) return e;
  if (type == LineType::Polyline || type == LineType::Segment) {
    if (connections.size() % 2 != 0)
      return invalid_object("connections must hold pairs, has " +
                            std::to_string(connections.size()) + " entries");
  }
  if (const std::size_t i =
          detail::first_index_not_below(connections.data(), connections.size(), n);
      i < connections.size())
    return invalid_object("connections[" + std::to_string(i) +
                          "] = " + std::to_string(connections[i]) + " is out of range (" +
                          std::to_string(n) + " vertices)");
  if (type == LineType::Polyline) {
    for (std::size_t i = 0; i + 1 < connections.size(); i += 2)
      if (connections[i] > connections[i + 1])
        return invalid_object("polyline " + std::to_string(i / 2) + " runs backwards");
  }
  switch (color_binding) {
    case ColorBinding::Object:
      break;
    case ColorBinding::Vertex:
      if (colors.size() != n)
        return invalid_object(detail::count_message("colors", colors.size(), std::to_string(n)));
      break;
    case ColorBinding::Primitive:
      if (colors.size() != line_count())
        return invalid_object(
            detail::count_message("colors", colors.size(), std::to_string(line_count())));
      break;
  }
  if (auto e = detail::check_optional_count(widths, n, "widths")) return e;
  if (!(width >= 0.0f)) return invalid_object("width must be >= 0");
  if (!(opacity >= 0.0f && opacity <= 1.0f)) return invalid_object("opacity must be in [0, 1]");
  return std::nullopt;
}

LineObject LineObject::clone() const {
  LineObject o = *this;
  o.positions = positions.clone();
  o.connections = connections.clone();
  o.colors = colors.clone();
  o.widths = widths.clone();
  return o;
}

}  // namespace tsubu
