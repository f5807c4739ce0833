#include "tsubu/object/polygon_object.hpp"

#include "object/validate_util.hpp"

namespace tsubu {

Bounds PolygonObject::bounds() const {
  return detail::bounds_of_points(positions, xform);
}

namespace {
Validation check_binding(ColorBinding b, std::size_t got, std::size_t vertices, std::size_t faces,
                         const char* what) {
  if (b == ColorBinding::Vertex && got != vertices)
    return invalid_object(
        detail::count_message(what, got, std::to_string(vertices) + " (per vertex)"));
  if (b == ColorBinding::Primitive && got != faces)
    return invalid_object(detail::count_message(what, got, std::to_string(faces) + " (per face)"));
  return std::nullopt;
}
}  // namespace

Validation PolygonObject::validate() const {
  const std::size_t n = positions.size();
  const std::size_t f = triangles.size();
  if (auto e = detail::check_finite_positions(positions, "positions")) return e;
  // A triangle is three packed indices (glm::uvec3), so the triangles are 3f of them.
  static_assert(sizeof(glm::uvec3) == 3 * sizeof(std::uint32_t));
  const std::uint32_t* idx = f ? &triangles[0][0] : nullptr;
  if (const std::size_t i = detail::first_index_not_below(idx, 3 * f, n); i < 3 * f)
    return invalid_object("triangles[" + std::to_string(i / 3) + "] refers to vertex " +
                          std::to_string(idx[i]) + ", but there are " + std::to_string(n) +
                          " vertices");
  if (auto e = check_binding(color_binding, colors.size(), n, f, "colors")) return e;
  if (auto e = check_binding(opacity_binding, opacities.size(), n, f, "opacities")) return e;
  for (std::size_t i = 0; i < opacities.size(); ++i)
    if (!(opacities[i] >= 0.0f && opacities[i] <= 1.0f))
      return invalid_object("opacities[" + std::to_string(i) + "] is outside [0, 1]");
  if (!(opacity >= 0.0f && opacity <= 1.0f)) return invalid_object("opacity must be in [0, 1]");
  if (normal_binding == NormalBinding::Vertex && normals.size() != n)
    return invalid_object(
        detail::count_message("normals", normals.size(), std::to_string(n) + " (per vertex)"));
  if (normal_binding == NormalBinding::Face && normals.size() != f)
    return invalid_object(
        detail::count_message("normals", normals.size(), std::to_string(f) + " (per face)"));
  return std::nullopt;
}

bool PolygonObject::is_opaque() const {
  if (opacity_binding == ColorBinding::Object) return opacity >= 1.0f;
  for (float a : opacities)
    if (a < 1.0f) return false;
  return true;
}

PolygonObject PolygonObject::clone() const {
  PolygonObject o = *this;
  o.positions = positions.clone();
  o.triangles = triangles.clone();
  o.colors = colors.clone();
  o.opacities = opacities.clone();
  o.normals = normals.clone();
  return o;
}

}  // namespace tsubu
