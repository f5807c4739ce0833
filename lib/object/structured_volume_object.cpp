#include "tsubu/object/structured_volume_object.hpp"

#include <cmath>

#include "object/validate_util.hpp"

namespace tsubu {

ValueRange StructuredVolumeObject::range() const {
  if (value_range) return *value_range;
  if (veclen == 1) {
    const auto [lo, hi] = values.finite_range();
    return {lo, hi};
  }
  // Vectors: the range of magnitudes, which is what a scalar renderer maps.
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  const std::size_t n = values.size() / std::size_t(std::max(veclen, 1));
  for (std::size_t i = 0; i < n; ++i) {
    double s = 0.0;
    for (int c = 0; c < veclen; ++c) {
      const double v = values.at(i * veclen + c);
      s += v * v;
    }
    const double m = std::sqrt(s);
    if (!std::isfinite(m)) continue;
    lo = std::min(lo, m);
    hi = std::max(hi, m);
  }
  return lo <= hi ? ValueRange{lo, hi} : ValueRange{0.0, 0.0};
}

Bounds StructuredVolumeObject::bounds() const {
  Bounds b;
  if (node_count() == 0) return b;
  switch (grid) {
    case GridType::Uniform:
      b.extend(origin);
      b.extend(origin + spacing * glm::vec3(glm::max(dims, glm::uvec3(1)) - glm::uvec3(1)));
      break;
    case GridType::Rectilinear:
      for (int a = 0; a < 3; ++a) {
        if (coords[a].empty()) return Bounds{};
        b.min[a] = coords[a][0];
        b.max[a] = coords[a][coords[a].size() - 1];
      }
      break;
    case GridType::Curvilinear:
      return detail::bounds_of_points(points, xform);
  }
  return b.transformed(xform);
}

Validation StructuredVolumeObject::validate() const {
  if (dims.x == 0 || dims.y == 0 || dims.z == 0)
    return invalid_object("dims must be positive in every axis, got " + std::to_string(dims.x) +
                          "x" + std::to_string(dims.y) + "x" + std::to_string(dims.z));
  if (veclen != 1 && veclen != 3) return invalid_object("veclen must be 1 or 3");
  const std::size_t n = node_count();
  if (values.size() != n * std::size_t(veclen))
    return invalid_object(detail::count_message("values", values.size(),
                                                std::to_string(n * veclen) + " (nodes x veclen)"));
  switch (grid) {
    case GridType::Uniform:
      for (int a = 0; a < 3; ++a)
        if (!(spacing[a] > 0.0f) || !std::isfinite(spacing[a]))
          return invalid_object("spacing must be finite and positive in every axis");
      break;
    case GridType::Rectilinear:
      for (int a = 0; a < 3; ++a) {
        if (coords[a].size() != dims[a])
          return invalid_object(
              detail::count_message("coords[axis]", coords[a].size(), std::to_string(dims[a])));
        for (std::size_t i = 1; i < coords[a].size(); ++i)
          if (!(coords[a][i] > coords[a][i - 1]))
            return invalid_object("coords[" + std::to_string(a) + "] must increase strictly (at " +
                                  std::to_string(i) + ")");
      }
      break;
    case GridType::Curvilinear:
      if (points.size() != n)
        return invalid_object(detail::count_message("points", points.size(), std::to_string(n)));
      if (auto e = detail::check_finite_positions(points, "points")) return e;
      break;
  }
  if (value_range && !(value_range->min <= value_range->max))
    return invalid_object("value_range min must not exceed max");
  return std::nullopt;
}

StructuredVolumeObject StructuredVolumeObject::clone() const {
  StructuredVolumeObject o = *this;
  for (int a = 0; a < 3; ++a) o.coords[a] = coords[a].clone();
  o.points = points.clone();
  o.values = values.clone();
  return o;
}

}  // namespace tsubu
