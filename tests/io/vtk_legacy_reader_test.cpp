#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <sstream>

#include "io/io_test_util.hpp"

namespace tsubu {
namespace {

using test::contains;
using test::import_error;
using test::import_text;
using test::io_data;

double signed_volume(const UnstructuredVolumeObject& u, std::size_t c) {
  const auto n = u.cell(c);
  const glm::dvec3 a(u.positions[n[0]]), b(u.positions[n[1]]), d(u.positions[n[2]]),
      e(u.positions[n[3]]);
  return glm::dot(glm::cross(b - a, d - a), e - a);
}

TEST(VtkLegacyReader, GmshTetrahedraKeepVtkNodeOrder) {
  const ImportResult r = import_file(io_data("t5_coarse.vtk"));
  const auto& u = std::get<UnstructuredVolumeObject>(r.object);
  EXPECT_EQ(r.report.format, FileFormat::VtkLegacy);
  EXPECT_EQ(u.cell_type, CellType::Tetrahedra);
  EXPECT_GT(u.cell_count(), 100u);
  // VTK_TETRA: nodes 0,1,2 turn counter-clockwise seen from node 3 (positive volume).
  for (std::size_t c = 0; c < u.cell_count(); ++c) ASSERT_GT(signed_volume(u, c), 0.0) << c;
  EXPECT_EQ(r.report.selected_array, "CellEntityIds");
  EXPECT_EQ(u.cell_values.size(), u.cell_count());
  ASSERT_EQ(r.report.arrays.size(), 1u);
  EXPECT_EQ(r.report.arrays[0].association, Association::Cell);
}

TEST(VtkLegacyReader, GmshT5FullSizeAsciiAndBinaryAgree) {
  const std::string dir = std::string(TSUBU_EXTERNAL_DATA_DIR) + "/gmsh";
  const std::string a = dir + "/t5.vtk", b = dir + "/t5_bin.vtk";
  if (!std::filesystem::exists(a) || !std::filesystem::exists(b))
    GTEST_SKIP() << "no " << a << " (bash tools/fetch_test_data.sh makes it)";
  const auto ua = std::get<UnstructuredVolumeObject>(import_file(a).object);
  const auto ub = std::get<UnstructuredVolumeObject>(import_file(b).object);
  EXPECT_EQ(ua.cell_type, CellType::Tetrahedra);
  EXPECT_EQ(ua.cell_count(), ub.cell_count());
  ASSERT_EQ(ua.positions.size(), 2857u);
  ASSERT_EQ(ua.connectivity.size(), ub.connectivity.size());
  EXPECT_TRUE(std::equal(ua.connectivity.begin(), ua.connectivity.end(), ub.connectivity.begin()));
  for (std::size_t i = 0; i < ua.positions.size(); ++i) ASSERT_EQ(ua.positions[i], ub.positions[i]);
}

TEST(VtkLegacyReader, GmshT3TetsAndWedgesAreMixed) {
  const std::string f = std::string(TSUBU_EXTERNAL_DATA_DIR) + "/gmsh/t3.vtk";
  if (!std::filesystem::exists(f))
    GTEST_SKIP() << "no " << f << " (bash tools/fetch_test_data.sh makes it)";
  const ImportResult r = import_file(f);
  const auto& u = std::get<UnstructuredVolumeObject>(r.object);
  EXPECT_EQ(u.cell_type, CellType::Mixed);
  std::size_t tets = 0, prisms = 0;
  for (std::size_t c = 0; c < u.cell_count(); ++c) {
    tets += u.type_of(c) == CellType::Tetrahedra;
    prisms += u.type_of(c) == CellType::Prism;
  }
  EXPECT_EQ(tets, 21720u);
  EXPECT_EQ(prisms, 12308u);
}

TEST(VtkLegacyReader, HybridMeshAsciiEqualsBinary) {
  const auto a = std::get<UnstructuredVolumeObject>(import_file(io_data("hybrid.vtk")).object);
  const auto b = std::get<UnstructuredVolumeObject>(import_file(io_data("hybrid_bin.vtk")).object);
  ASSERT_EQ(a.cell_type, CellType::Mixed);
  std::size_t count[7] = {};
  for (std::size_t c = 0; c < a.cell_count(); ++c) ++count[int(a.type_of(c))];
  EXPECT_EQ(count[int(CellType::Tetrahedra)], 483u);
  EXPECT_EQ(count[int(CellType::Hexahedra)], 64u);
  EXPECT_EQ(count[int(CellType::Prism)], 168u);
  EXPECT_EQ(count[int(CellType::Pyramid)], 16u);
  ASSERT_EQ(a.connectivity.size(), b.connectivity.size());
  EXPECT_TRUE(std::equal(a.connectivity.begin(), a.connectivity.end(), b.connectivity.begin()));
  EXPECT_TRUE(std::equal(a.cell_offsets.begin(), a.cell_offsets.end(), b.cell_offsets.begin()));
  for (std::size_t i = 0; i < a.positions.size(); ++i) ASSERT_EQ(a.positions[i], b.positions[i]);
}

TEST(VtkLegacyReader, SecondOrderGmshCellsAreAClearError) {
  try {
    import_file(io_data("hybrid_o2.vtk"));
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Unsupported);
    EXPECT_TRUE(e.where().line.has_value());
    EXPECT_TRUE(contains(e.what(), "hybrid_o2.vtk:2522")) << e.what();
    EXPECT_TRUE(contains(e.what(), "VTK_TRIQUADRATIC_HEXAHEDRON (29)")) << e.what();
  }
}

TEST(VtkLegacyReader, QuadraticPyramidNamesGmshOrder2) {
  std::ostringstream t;
  t << "# vtk DataFile Version 2.0\nx\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 14 float\n";
  for (int i = 0; i < 14; ++i) t << i << " 0 " << i * i << "\n";
  t << "CELLS 1 15\n14";
  for (int i = 0; i < 14; ++i) t << " " << i;
  t << "\nCELL_TYPES 1\n14\n";
  const std::string text = t.str();
  const Error e = import_error("p14.vtk", text);
  EXPECT_EQ(e.kind(), ErrorKind::Unsupported);
  EXPECT_TRUE(contains(e.what(), "14-node second-order pyramid")) << e.what();
  EXPECT_TRUE(contains(e.what(), "p14.vtk:")) << e.what();
}

const char* kStructuredPoints = R"(# vtk DataFile Version 3.0
a small volume
ASCII
DATASET STRUCTURED_POINTS
DIMENSIONS 3 2 2
ORIGIN 1 2 3
SPACING 0.5 1 2
POINT_DATA 12
SCALARS density float
LOOKUP_TABLE default
0 1 2 3 4 5 6 7 8 9 10 11
VECTORS velocity double
1 0 0  0 1 0  0 0 1  1 1 1  2 0 0  0 2 0
0 0 2  2 2 2  3 0 0  0 3 0  0 0 3  3 3 3
FIELD extra 1
temperature 1 12 int
5 5 5 5 5 5 5 5 5 5 5 7
)";

TEST(VtkLegacyReader, StructuredPointsFirstScalarIsSelected) {
  const ImportResult r = import_text("sp.vtk", kStructuredPoints);
  const auto& s = std::get<StructuredVolumeObject>(r.object);
  EXPECT_EQ(s.dims, glm::uvec3(3, 2, 2));
  EXPECT_EQ(s.origin, glm::vec3(1, 2, 3));
  EXPECT_EQ(s.spacing, glm::vec3(0.5f, 1, 2));
  EXPECT_EQ(s.veclen, 1);
  EXPECT_EQ(s.values.type(), DataType::F32);
  EXPECT_DOUBLE_EQ(s.values.at(11), 11.0);
  EXPECT_EQ(r.report.selected_array, "density");
  ASSERT_EQ(r.report.arrays.size(), 3u);
  EXPECT_EQ(r.report.arrays[1].components, 3);
  EXPECT_EQ(r.report.arrays[2].file_type, "int");
  EXPECT_DOUBLE_EQ(r.report.arrays[2].max, 7.0);
}

TEST(VtkLegacyReader, UserChoosesTheArray) {
  ImportOptions o;
  o.array = "velocity";
  const auto v =
      std::get<StructuredVolumeObject>(import_text("sp.vtk", kStructuredPoints, o).object);
  EXPECT_EQ(v.veclen, 3);
  EXPECT_EQ(v.values.type(), DataType::F64);
  EXPECT_DOUBLE_EQ(v.values.at(35), 3.0);
  o.array = "temperature";
  const auto t =
      std::get<StructuredVolumeObject>(import_text("sp.vtk", kStructuredPoints, o).object);
  EXPECT_EQ(t.values.type(), DataType::I32);
  o.array = "pressure";
  const Error e = import_error("sp.vtk", kStructuredPoints, o);
  EXPECT_TRUE(contains(e.what(), "no array named 'pressure'")) << e.what();
  EXPECT_TRUE(contains(e.what(), "'density' (point)")) << e.what();
}

TEST(VtkLegacyReader, RectilinearAndCurvilinearGrids) {
  const std::string rect = R"(# vtk DataFile Version 3.0
r
ASCII
DATASET RECTILINEAR_GRID
DIMENSIONS 2 3 1
X_COORDINATES 2 float
0 1
Y_COORDINATES 3 double
0 0.5 2
Z_COORDINATES 1 float
7
POINT_DATA 6
SCALARS s unsigned_char
LOOKUP_TABLE default
0 1 2 3 4 255
)";
  const auto r = std::get<StructuredVolumeObject>(import_text("r.vtk", rect).object);
  EXPECT_EQ(r.grid, GridType::Rectilinear);
  EXPECT_EQ(r.values.type(), DataType::U8);
  EXPECT_FLOAT_EQ(r.coords[1][2], 2.0f);
  const std::string curv = R"(# vtk DataFile Version 3.0
c
ASCII
DATASET STRUCTURED_GRID
DIMENSIONS 2 1 1
POINTS 2 float
0 0 0 1 1 1
POINT_DATA 2
SCALARS s short 1
LOOKUP_TABLE default
-3 3
)";
  const auto c = std::get<StructuredVolumeObject>(import_text("c.vtk", curv).object);
  EXPECT_EQ(c.grid, GridType::Curvilinear);
  EXPECT_EQ(c.points[1], glm::vec3(1));
  EXPECT_DOUBLE_EQ(c.values.at(0), -3.0);
}

TEST(VtkLegacyReader, PolyDataPolygonsAndStripsAreTriangulated) {
  const std::string text = R"(# vtk DataFile Version 3.0
p
ASCII
DATASET POLYDATA
POINTS 6 float
0 0 0 1 0 0 1 1 0 0 1 0 0.5 1.5 0 2 2 0
POLYGONS 2 11
4 0 1 2 3
5 0 1 2 4 3
TRIANGLE_STRIPS 1 5
4 0 1 3 2
POINT_DATA 6
NORMALS n float
0 0 1 0 0 1 0 0 1 0 0 1 0 0 1 0 0 1
CELL_DATA 3
COLOR_SCALARS rgb 3
1 0 0 0 1 0 0 0 1
)";
  const ImportResult r = import_text("p.vtk", text);
  const auto& p = std::get<PolygonObject>(r.object);
  ASSERT_EQ(p.triangles.size(), 2u + 3u + 2u);
  EXPECT_EQ(p.triangles[0], glm::uvec3(0, 1, 2));
  EXPECT_EQ(p.triangles[1], glm::uvec3(0, 2, 3));
  // Strip 0 1 3 2: (0 1 3), then (3 1 2) with the winding kept.
  EXPECT_EQ(p.triangles[5], glm::uvec3(0, 1, 3));
  EXPECT_EQ(p.triangles[6], glm::uvec3(3, 1, 2));
  EXPECT_EQ(p.normal_binding, NormalBinding::Vertex);
  EXPECT_EQ(p.color_binding, ColorBinding::Primitive);
  ASSERT_EQ(p.colors.size(), 7u);
  EXPECT_EQ(p.colors[0], glm::u8vec3(255, 0, 0));
  EXPECT_EQ(p.colors[4], glm::u8vec3(0, 255, 0));
  EXPECT_EQ(p.colors[6], glm::u8vec3(0, 0, 255));
  EXPECT_EQ(r.report.selected_array, "rgb");
}

TEST(VtkLegacyReader, Vtk51OffsetsConnectivityLayout) {
  const std::string text = R"(# vtk DataFile Version 5.1
v
ASCII
DATASET UNSTRUCTURED_GRID
POINTS 5 float
0 0 0 1 0 0 0 1 0 0 0 1 1 1 1
CELLS 3 8
OFFSETS vtktypeint64
0 4 8
CONNECTIVITY vtktypeint64
0 1 2 3 1 2 3 4
CELL_TYPES 2
10
10
POINT_DATA 5
SCALARS f double
LOOKUP_TABLE default
0 1 2 3 nan
)";
  const ImportResult r = import_text("v51.vtk", text);
  const auto& u = std::get<UnstructuredVolumeObject>(r.object);
  EXPECT_EQ(u.cell_count(), 2u);
  EXPECT_EQ(u.cell(1)[3], 4u);
  EXPECT_EQ(r.report.arrays[0].non_finite, 1u);
  EXPECT_DOUBLE_EQ(r.report.arrays[0].max, 3.0);
}

TEST(VtkLegacyReader, LinesAndVerticesOnly) {
  const std::string text = R"(# vtk DataFile Version 3.0
l
ASCII
DATASET POLYDATA
POINTS 3 float
0 0 0 1 0 0 2 1 0
LINES 1 4
3 0 1 2
)";
  const ImportResult r = import_text("l.vtk", text);
  const auto& l = std::get<LineObject>(r.object);
  EXPECT_EQ(l.type, LineType::Segment);
  EXPECT_EQ(l.line_count(), 2u);
}

// A big-endian BINARY file built byte by byte, as VTK writes it.
std::string be32(float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, 4);
  u = __builtin_bswap32(u);
  return std::string(reinterpret_cast<const char*>(&u), 4);
}

TEST(VtkLegacyReader, BinaryBigEndianStructuredPoints) {
  std::string text =
      "# vtk DataFile Version 3.0\nb\nBINARY\nDATASET STRUCTURED_POINTS\n"
      "DIMENSIONS 2 2 1\nSPACING 1 1 1\nORIGIN 0 0 0\nPOINT_DATA 4\n"
      "SCALARS s float 1\nLOOKUP_TABLE default\n";
  // 10.0f is 0x41200000: its bytes contain '\n'-free data; 2.5e-39 starts with 0x00 0x1b.
  for (float v : {10.0f, -1.5f, 2.5e-39f, 1e30f}) text += be32(v);
  text += "\n";
  const auto s = std::get<StructuredVolumeObject>(import_text("b.vtk", text).object);
  EXPECT_FLOAT_EQ(float(s.values.at(0)), 10.0f);
  EXPECT_FLOAT_EQ(float(s.values.at(1)), -1.5f);
  EXPECT_FLOAT_EQ(float(s.values.at(3)), 1e30f);
}

TEST(VtkLegacyReader, HeaderCountBeyondTheFileIsAnErrorNotAnAllocation) {
  const Error e = import_error(
      "huge.vtk",
      "# vtk DataFile Version 3.0\nh\nBINARY\nDATASET POLYDATA\nPOINTS 1000000000000 float\n");
  EXPECT_EQ(e.kind(), ErrorKind::Unsupported);  // beyond 2^32 points, refused before reading
  const Error f = import_error(
      "huge.vtk",
      "# vtk DataFile Version 3.0\nh\nBINARY\nDATASET POLYDATA\nPOINTS 100000000 float\n1234");
  EXPECT_EQ(f.kind(), ErrorKind::Parse);
  EXPECT_TRUE(contains(f.what(), "claims 300000000")) << f.what();
  EXPECT_TRUE(contains(f.what(), "huge.vtk:6")) << f.what();
}

}  // namespace
}  // namespace tsubu
