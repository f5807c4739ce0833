// PLY, STL and OBJ importers.
#include <gtest/gtest.h>

#include <bit>
#include <cstring>
#include <filesystem>

#include "io/io_test_util.hpp"

namespace tsubu {
namespace {

using test::contains;
using test::import_error;
using test::import_text;

template <class T>
void put(std::string& s, T v, bool big = false) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (big != (std::endian::native == std::endian::big)) std::reverse(b, b + sizeof(T));
  s.append(reinterpret_cast<const char*>(b), sizeof(T));
}

const char* kAsciiPly = R"(ply
format ascii 1.0
comment a square and a triangle
element vertex 5
property float x
property float y
property float z
property uchar red
property uchar green
property uchar blue
property float confidence
element face 2
property list uchar int vertex_indices
end_header
0 0 0 255 0 0 0.5
1 0 0 0 255 0 0.25
1 1 0 0 0 255 1
0 1 0 9 9 9 0
2 2 2 1 2 3 0.75
4 0 1 2 3
3 1 4 2
)";

TEST(PlyReader, AsciiColoursAndPolygonFaces) {
  const ImportResult r = import_text("a.ply", kAsciiPly);
  const auto& p = std::get<PolygonObject>(r.object);
  ASSERT_EQ(p.triangles.size(), 3u);
  EXPECT_EQ(p.triangles[1], glm::uvec3(0, 2, 3));
  EXPECT_EQ(p.triangles[2], glm::uvec3(1, 4, 2));
  EXPECT_EQ(p.color_binding, ColorBinding::Vertex);
  EXPECT_EQ(p.colors[2], glm::u8vec3(0, 0, 255));
  ASSERT_EQ(r.report.arrays.size(), 2u);
  EXPECT_EQ(r.report.arrays[1].name, "confidence");
  EXPECT_DOUBLE_EQ(r.report.arrays[1].max, 1.0);
}

std::string binary_ply(bool big) {
  std::string s =
      std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
      " 1.0\nelement vertex 4\nproperty double x\nproperty double y\nproperty double z\n"
      "property float nx\nproperty float ny\nproperty float nz\n"
      "element face 1\nproperty list ushort uint vertex_indices\n"
      "element edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n";
  const double xyz[4][3] = {{0, 0, 0}, {10, 0, 0}, {10, 10, 0}, {0, 10, 0}};
  for (const auto& v : xyz) {
    for (double c : v) put(s, c, big);
    for (float n : {0.0f, 0.0f, 1.0f}) put(s, n, big);
  }
  put<std::uint16_t>(s, 4, big);
  for (std::uint32_t i : {3u, 2u, 1u, 0u}) put(s, i, big);
  put<std::int32_t>(s, 0, big);
  put<std::int32_t>(s, 1, big);
  return s;
}

TEST(PlyReader, BinaryLittleAndBigEndianAgree) {
  for (bool big : {false, true}) {
    const ImportResult r = import_text("b.ply", binary_ply(big));
    const auto& p = std::get<PolygonObject>(r.object);
    ASSERT_EQ(p.triangles.size(), 2u) << big;
    EXPECT_EQ(p.triangles[0], glm::uvec3(3, 2, 1));
    EXPECT_EQ(p.positions[2], glm::vec3(10, 10, 0));
    EXPECT_EQ(p.normal_binding, NormalBinding::Vertex);
    EXPECT_EQ(p.normals[1], glm::vec3(0, 0, 1));
    ASSERT_FALSE(r.report.notes.empty());
    EXPECT_TRUE(contains(r.report.notes[0], "element 'edge'")) << r.report.notes[0];
  }
}

TEST(PlyReader, FaceIndexOutOfRangeNamesTheFaceAndByte) {
  std::string s = binary_ply(false);
  s[s.size() - 8 - 4] = 9;  // the last index of the face: 0 -> 9
  const Error e = import_error("b.ply", s);
  EXPECT_EQ(e.kind(), ErrorKind::Parse);
  EXPECT_TRUE(contains(e.what(), "face 0 refers to vertex 9, but there are 4 vertices"))
      << e.what();
  EXPECT_TRUE(e.where().byte_offset.has_value());
}

TEST(PlyReader, StanfordDragonRes4) {
  const std::string f = std::string(TSUBU_EXTERNAL_DATA_DIR) + "/dragon/dragon_vrip_res4.ply";
  if (!std::filesystem::exists(f))
    GTEST_SKIP() << "no " << f << " (bash tools/fetch_test_data.sh makes it)";
  const auto p = std::get<PolygonObject>(import_file(f).object);
  EXPECT_EQ(p.positions.size(), 5205u);
  EXPECT_EQ(p.triangles.size(), 11102u);
  const Bounds b = p.bounds();
  EXPECT_NEAR(b.max.y - b.min.y, 0.15, 0.05);  // the dragon is about 0.2 x 0.15 x 0.1
}

std::string binary_stl(const char* header_start) {
  std::string s(80, ' ');
  std::memcpy(s.data(), header_start, std::strlen(header_start));
  put<std::uint32_t>(s, 2);
  for (int t = 0; t < 2; ++t) {
    for (int i = 0; i < 3; ++i) put(s, 0.0f);
    const float v[3][3] = {{0, 0, 0}, {1, 0, float(t)}, {0, 1, 0}};
    for (const auto& c : v)
      for (float x : c) put(s, x);
    put<std::uint16_t>(s, 0);
  }
  return s;
}

TEST(StlReader, BinaryIsDetectedBySizeEvenWithASolidHeader) {
  for (const char* h : {"binary header", "solid but binary"}) {
    const ImportResult r = import_text("m.stl", binary_stl(h));
    const auto& p = std::get<PolygonObject>(r.object);
    EXPECT_EQ(p.triangles.size(), 2u) << h;
    EXPECT_EQ(p.positions[4], glm::vec3(1, 0, 1));
  }
}

TEST(StlReader, BinaryCountLargerThanTheFile) {
  std::string s = binary_stl("x");
  s[80] = 100;  // 100 triangles in a 2-triangle file
  ImportOptions o;
  o.format = FileFormat::Stl;
  const Error e = import_error("m.stl", s, o);
  EXPECT_TRUE(contains(e.what(), "claims 100 triangles")) << e.what();
  EXPECT_TRUE(contains(e.what(), "byte 80")) << e.what();
}

TEST(StlReader, AsciiSolid) {
  const std::string s =
      "solid cube\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n"
      "   vertex 1 1 0\n  endloop\n endfacet\n facet normal 0 0 1\n outer loop\n vertex 0 0 0\n"
      " vertex 1 1 0\n vertex 0 1 0\n endloop\n endfacet\nendsolid cube\n";
  const auto p = std::get<PolygonObject>(import_text("c.stl", s).object);
  EXPECT_EQ(p.triangles.size(), 2u);
  EXPECT_EQ(p.positions[5], glm::vec3(0, 1, 0));
  const std::string bad = "solid x\n facet normal 0 0 1\n outer loop\n vertex 0 0 zero\n";
  const Error e = import_error("c.stl", bad);
  EXPECT_TRUE(contains(e.what(), "c.stl:4: byte ")) << e.what();
  EXPECT_TRUE(contains(e.what(), "expected a vertex coordinate, got 'zero'")) << e.what();
}

TEST(ObjReader, FacesWithAllCornerFormsAndNegativeIndices) {
  const std::string s = R"(# a quad and a triangle
mtllib none.mtl
o thing
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
vt 0 0
vn 0 0 1
f 1/1/1 2//1 3/1 4
f -4 -3 -1
)";
  const ImportResult r = import_text("q.obj", s);
  const auto& p = std::get<PolygonObject>(r.object);
  ASSERT_EQ(p.triangles.size(), 3u);
  EXPECT_EQ(p.triangles[1], glm::uvec3(0, 2, 3));
  EXPECT_EQ(p.triangles[2], glm::uvec3(0, 1, 3));
  EXPECT_EQ(p.normal_binding, NormalBinding::None);  // vertices 3, 4 have no normal
  EXPECT_TRUE(contains(r.report.notes[0], "mtllib")) << r.report.notes[0];
}

TEST(ObjReader, IndexOutOfRangeGivesTheLine) {
  const Error e = import_error("q.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 4\n");
  EXPECT_TRUE(contains(e.what(), "q.obj:5:")) << e.what();
  EXPECT_TRUE(contains(e.what(), "vertex index 4 is out of range: 3 defined so far")) << e.what();
}

}  // namespace
}  // namespace tsubu
