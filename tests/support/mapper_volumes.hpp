// Small volumes and views shared by the particle tests.
#pragma once

#include "tsubu/object/structured_volume_object.hpp"
#include "tsubu/object/unstructured_volume_object.hpp"
#include "tsubu/render/camera.hpp"

namespace tsubu::test {

// One cell of size `size` at the origin, value `lo` on the x = 0 face and
// `hi` on x = size.x, value range [0, 1].
inline StructuredVolumeObject one_cell_volume(float lo, float hi, glm::vec3 size) {
  StructuredVolumeObject v;
  v.dims = glm::uvec3(2);
  v.spacing = size;
  Array<float> values(8);
  for (int n = 0; n < 8; ++n) values[n] = (n & 1) ? hi : lo;
  v.values = values;
  v.value_range = ValueRange{0.0, 1.0};
  return v;
}

// A camera framing the object from an oblique direction, square image.
template <class V>
Camera view_of(const V& v, int size) {
  return Camera::look_at_bounds(v.bounds(), {0.4f, 0.5f, 1.0f}, size, size);
}

// A unit cube [0,1]^3 cut into 6 tetrahedra around the diagonal 0-6 (VTK
// hexahedron corner numbering), value = x.
inline UnstructuredVolumeObject cube_tetrahedra() {
  UnstructuredVolumeObject u;
  u.cell_type = CellType::Tetrahedra;
  u.positions = Array<glm::vec3>(
      {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}});
  u.connectivity = Array<std::uint32_t>(
      {0, 1, 2, 6, 0, 2, 3, 6, 0, 3, 7, 6, 0, 7, 4, 6, 0, 4, 5, 6, 0, 5, 1, 6});
  Array<float> values(8);
  for (int i = 0; i < 8; ++i) values[i] = u.positions[i].x;
  u.values = values;
  u.value_range = ValueRange{0.0, 1.0};
  return u;
}

}  // namespace tsubu::test
