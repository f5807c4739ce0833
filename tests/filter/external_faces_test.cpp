#include "tsubu/filter/external_faces.hpp"

#include <gtest/gtest.h>

#include <map>
#include <utility>

#include "tsubu/filter/analytic_volumes.hpp"
#include "tsubu/filter/structured_to_tetrahedra.hpp"

namespace tsubu {
namespace {

// Every edge of a closed, consistently oriented surface is used once in each
// direction.
void expect_closed_and_consistent(const PolygonObject& m) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
  for (const glm::uvec3& t : m.triangles) {
    for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
  }
  for (const auto& [e, n] : directed) {
    EXPECT_EQ(n, 1) << "edge " << e.first << "-" << e.second << " used " << n << " times";
    EXPECT_EQ(directed.count({e.second, e.first}), 1u)
        << "edge " << e.first << "-" << e.second << " has no opposite";
  }
}

// Outward: the normal points away from the centre of a convex mesh.
void expect_outward(const PolygonObject& m, const glm::vec3& centre) {
  for (const glm::uvec3& t : m.triangles) {
    const glm::vec3 a = m.positions[t.x], b = m.positions[t.y], c = m.positions[t.z];
    EXPECT_GT(glm::dot(glm::cross(b - a, c - a), (a + b + c) / 3.0f - centre), 0.0f);
  }
}

UnstructuredVolumeObject one_cell(CellType type, std::vector<glm::vec3> nodes) {
  UnstructuredVolumeObject v;
  v.cell_type = type;
  v.positions = Array<glm::vec3>(nodes.size());
  std::copy(nodes.begin(), nodes.end(), v.positions.data());
  v.connectivity = Array<std::uint32_t>(nodes.size());
  for (std::uint32_t i = 0; i < nodes.size(); ++i) v.connectivity[i] = i;
  return v;
}

TEST(ExternalFaces, OneTetrahedronIsItsFourFaces) {
  const auto v = one_cell(CellType::Tetrahedra, {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}});
  const PolygonObject m = external_faces(v);
  EXPECT_EQ(m.triangle_count(), 4u);
  expect_closed_and_consistent(m);
  expect_outward(m, glm::vec3(0.25f));
}

TEST(ExternalFaces, OneHexahedronIsTwelveTriangles) {
  const auto v = one_cell(
      CellType::Hexahedra,
      {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}});
  const PolygonObject m = external_faces(v);
  EXPECT_EQ(m.triangle_count(), 12u);
  expect_closed_and_consistent(m);
  expect_outward(m, glm::vec3(0.5f));
}

TEST(ExternalFaces, InnerFacesOfAGridCancelAndQuadsAreCutThroughTheirLowestNode) {
  // 3x3x3 nodes: 8 hexahedra, each boundary quad cut into 2 triangles.
  StructuredVolumeObject g = marschner_lobb(3);
  for (CellType type : {CellType::Tetrahedra, CellType::Hexahedra}) {
    UnstructuredVolumeObject v;
    if (type == CellType::Tetrahedra) {
      v = structured_to_tetrahedra(g, TetrahedraSplit::Six);
    } else {
      v.cell_type = CellType::Hexahedra;
      v.positions = structured_to_tetrahedra(g).positions;
      v.connectivity = Array<std::uint32_t>(8 * 8);
      std::size_t k = 0;
      for (unsigned z = 0; z < 2; ++z)
        for (unsigned y = 0; y < 2; ++y)
          for (unsigned x = 0; x < 2; ++x) {
            auto id = [&](unsigned i, unsigned j, unsigned l) {
              return (z + l) * 9 + (y + j) * 3 + x + i;
            };
            for (auto n : {id(0, 0, 0), id(1, 0, 0), id(1, 1, 0), id(0, 1, 0), id(0, 0, 1),
                           id(1, 0, 1), id(1, 1, 1), id(0, 1, 1)})
              v.connectivity[k++] = n;
          }
    }
    const PolygonObject m = external_faces(v);
    EXPECT_EQ(m.triangle_count(), 6u * 4u * 2u) << to_string(type);
    EXPECT_EQ(m.positions.size(), 26u) << "the centre node is not on the boundary";
    expect_closed_and_consistent(m);
    const Bounds b = m.bounds();
    expect_outward(m, 0.5f * (b.min + b.max));
  }
}

TEST(ExternalFaces, MixedCellsShareTheirFaces) {
  // A prism on top of a hexahedron, and a pyramid beside it: 8 + 2 + 1 nodes.
  UnstructuredVolumeObject v;
  v.cell_type = CellType::Mixed;
  const std::vector<glm::vec3> p{{0, 0, 0},    {1, 0, 0},    {1, 1, 0},      {0, 1, 0},
                                 {0, 0, 1},    {1, 0, 1},    {1, 1, 1},      {0, 1, 1},
                                 {0.5f, 0, 2}, {0.5f, 1, 2}, {2, 0.5f, 0.5f}};
  v.positions = Array<glm::vec3>(p.size());
  std::copy(p.begin(), p.end(), v.positions.data());
  const std::vector<std::uint32_t> conn{0, 1, 2, 3, 4, 5, 6, 7,  // hexahedron
                                        4, 5, 8, 7, 6, 9,        // prism (VTK_WEDGE)
                                        1, 2, 6, 5, 10};         // pyramid, base = hex face
  v.connectivity = Array<std::uint32_t>(conn.size());
  std::copy(conn.begin(), conn.end(), v.connectivity.data());
  v.cell_types = Array<CellType>(3);
  v.cell_types[0] = CellType::Hexahedra;
  v.cell_types[1] = CellType::Prism;
  v.cell_types[2] = CellType::Pyramid;
  v.cell_offsets = Array<std::uint64_t>(4);
  v.cell_offsets[0] = 0;
  v.cell_offsets[1] = 8;
  v.cell_offsets[2] = 14;
  v.cell_offsets[3] = 19;
  ASSERT_FALSE(v.validate()) << v.validate()->what();
  const PolygonObject m = external_faces(v);
  // Hexahedron: 6 quads minus the top (prism) and +x side (pyramid): 4 quads;
  // prism: 2 triangles + 3 quads minus its bottom: 2 + 2 quads; pyramid: 4 triangles.
  EXPECT_EQ(m.triangle_count(), 4u * 2 + 2 + 2 * 2 + 4);
  expect_closed_and_consistent(m);
}

TEST(ExternalFaces, QuadraticCellsGiveTheirCornerFaces) {
  std::vector<glm::vec3> p{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const std::vector<std::pair<int, int>> mids{{0, 1}, {1, 2}, {2, 0}, {0, 3}, {1, 3}, {2, 3}};
  for (auto [a, b] : mids) p.push_back(0.5f * (p[std::size_t(a)] + p[std::size_t(b)]));
  const PolygonObject m = external_faces(one_cell(CellType::QuadraticTetrahedra, p));
  EXPECT_EQ(m.triangle_count(), 4u);
  EXPECT_EQ(m.positions.size(), 4u);
  expect_closed_and_consistent(m);
}

TEST(ExternalFaces, VerticesTakeTheirColourFromTheTransferFunction) {
  auto v = one_cell(CellType::Tetrahedra, {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}});
  Array<float> values(4);
  for (int i = 0; i < 4; ++i) values[std::size_t(i)] = float(i);
  v.values = values;
  ExternalFacesOptions o;
  o.transfer_function = TransferFunction::preset(ColorMapPreset::Rainbow);
  o.opacity = 0.3f;
  const PolygonObject m = external_faces(v, o);
  ASSERT_EQ(m.color_binding, ColorBinding::Vertex);
  ASSERT_EQ(m.colors.size(), 4u);
  EXPECT_FLOAT_EQ(m.opacity, 0.3f);
  EXPECT_FALSE(m.validate());
  // The lowest and highest values map to the ends of the colour map.
  const glm::vec4 lo = o.transfer_function->sample_normalized(0.0f);
  const glm::vec4 hi = o.transfer_function->sample_normalized(1.0f);
  EXPECT_EQ(m.colors[0], glm::u8vec3(to_unorm8(lo.r), to_unorm8(lo.g), to_unorm8(lo.b)));
  EXPECT_EQ(m.colors[3], glm::u8vec3(to_unorm8(hi.r), to_unorm8(hi.g), to_unorm8(hi.b)));
  EXPECT_NE(m.colors[0], m.colors[3]);
}

TEST(ExternalFaces, AnInvalidVolumeThrows) {
  auto v = one_cell(CellType::Tetrahedra, {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}});
  v.connectivity[2] = 99;
  EXPECT_THROW(external_faces(v), Error);
}

}  // namespace
}  // namespace tsubu
