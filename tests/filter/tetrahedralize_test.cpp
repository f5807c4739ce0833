#ifdef TSUBU_WITH_TETGEN
#include "tsubu/filter/tetrahedralize.hpp"

#include <gtest/gtest.h>

namespace tsubu {
namespace {

PolygonObject unit_cube_surface() {
  PolygonObject m;
  m.positions = Array<glm::vec3>{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                 {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  m.triangles = Array<glm::uvec3>{{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                                  {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
  return m;
}

TEST(Tetrahedralize, CubeVolumeIsOne) {
  TetrahedralizeOptions o;
  o.max_volume = 0.01;
  const UnstructuredVolumeObject mesh = tetrahedralize(unit_cube_surface(), o);
  EXPECT_FALSE(mesh.validate().has_value());
  EXPECT_GT(mesh.cell_count(), 100u);
  double volume = 0.0;
  for (std::size_t c = 0; c < mesh.cell_count(); ++c) {
    const auto n = mesh.cell(c);
    const glm::dvec3 a(mesh.positions[n[0]]), b(mesh.positions[n[1]]), cc(mesh.positions[n[2]]),
        d(mesh.positions[n[3]]);
    volume += std::abs(glm::dot(b - a, glm::cross(cc - a, d - a))) / 6.0;
  }
  EXPECT_NEAR(volume, 1.0, 1e-9);
}

TEST(Tetrahedralize, RejectsOpenSurface) {
  PolygonObject m;
  m.positions = Array<glm::vec3>{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.triangles = Array<glm::uvec3>{{0, 1, 2}};
  EXPECT_THROW(tetrahedralize(m), Error);
}

}  // namespace
}  // namespace tsubu
#endif
