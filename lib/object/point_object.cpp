#include "tsubu/object/point_object.hpp"

#include "object/validate_util.hpp"

namespace tsubu {

Bounds PointObject::bounds() const {
  return detail::bounds_of_points(positions, xform);
}

Validation PointObject::validate() const {
  const std::size_t n = positions.size();
  if (auto e = detail::check_finite_positions(positions, "positions")) return e;
  if (auto e = detail::check_optional_count(colors, n, "colors")) return e;
  if (auto e = detail::check_optional_count(normals, n, "normals")) return e;
  if (auto e = detail::check_optional_count(packed_normals, n, "packed_normals")) return e;
  if (auto e = detail::check_optional_count(packed_color_normals, n, "packed_color_normals"))
    return e;
  if (auto e = detail::check_optional_count(sizes, n, "sizes")) return e;
  if (!(size >= 0.0f) || !std::isfinite(size)) return invalid_object("size must be >= 0");
  for (std::size_t i = 0; i < sizes.size(); ++i)
    if (!(sizes[i] >= 0.0f) || !std::isfinite(sizes[i]))
      return invalid_object("sizes[" + std::to_string(i) + "] must be finite and >= 0");
  if (!set_offsets.empty()) {
    if (set_offsets.size() < 2) return invalid_object("set_offsets needs at least 2 entries");
    if (set_offsets[0] != 0) return invalid_object("set_offsets[0] must be 0");
    for (std::size_t k = 1; k < set_offsets.size(); ++k)
      if (set_offsets[k] < set_offsets[k - 1])
        return invalid_object("set_offsets must not decrease (at " + std::to_string(k) + ")");
    if (set_offsets[set_offsets.size() - 1] != n)
      return invalid_object("the last set offset (" +
                            std::to_string(set_offsets[set_offsets.size() - 1]) +
                            ") must equal the point count (" + std::to_string(n) + ")");
  }
  return std::nullopt;
}

PointObject PointObject::clone() const {
  PointObject o = *this;
  o.positions = positions.clone();
  o.colors = colors.clone();
  o.normals = normals.clone();
  o.packed_normals = packed_normals.clone();
  o.packed_color_normals = packed_color_normals.clone();
  o.sizes = sizes.clone();
  o.set_offsets = set_offsets.clone();
  return o;
}

}  // namespace tsubu
