#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>

#include "io/io_test_util.hpp"
#include "support/scratch_dir.hpp"

namespace tsubu {
namespace {

using test::contains;
using test::io_data;

double signed_volume(const UnstructuredVolumeObject& u, std::size_t c) {
  const auto n = u.cell(c);
  const glm::dvec3 a(u.positions[n[0]]), b(u.positions[n[1]]), d(u.positions[n[2]]),
      e(u.positions[n[3]]);
  return glm::dot(glm::cross(b - a, d - a), e - a);
}

TEST(TetGenReader, OneBasedCubeFromAnyOfItsFiles) {
  for (const char* f : {"cube.1.node", "cube.1.ele"}) {
    const ImportResult r = import_file(io_data(f));
    EXPECT_EQ(r.report.format, FileFormat::TetGen);
    const auto& u = std::get<UnstructuredVolumeObject>(r.object);
    EXPECT_EQ(u.positions.size(), 210u);
    ASSERT_EQ(u.cell_count(), 562u);
    // TetGen's node 1 is tsubu's node 0: the cube's corner (0, 0, 0).
    EXPECT_EQ(u.positions[0], glm::vec3(0, 0, 0));
    for (std::size_t c = 0; c < u.cell_count(); ++c) ASSERT_GT(signed_volume(u, c), 0.0) << c;
  }
  const auto faces = std::get<PolygonObject>(import_file(io_data("cube.1.face")).object);
  EXPECT_EQ(faces.triangles.size(), 374u);
}

TEST(TetGenReader, ZeroBasedSphere) {
  const auto u = std::get<UnstructuredVolumeObject>(import_file(io_data("sphere.1.node")).object);
  EXPECT_EQ(u.positions.size(), 803u);
  EXPECT_EQ(u.cell_count(), 2706u);
  for (std::size_t c = 0; c < u.cell_count(); ++c) ASSERT_GT(signed_volume(u, c), 0.0) << c;
}

TEST(TetGenReader, IndexOutOfRangeNamesTheFileAndLine) {
  const std::string dir = std::string(TSUBU_TEST_OUTPUT_DIR) + "/io";
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/bad.node")
      << "# four points\n4 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n";
  std::ofstream(dir + "/bad.ele") << "1 4 0\n1 1 2 3 5\n";
  try {
    import_file(dir + "/bad.ele");
    FAIL();
  } catch (const Error& e) {
    EXPECT_TRUE(contains(e.what(), "bad.ele:2:")) << e.what();
    EXPECT_TRUE(contains(e.what(), "cell 0 refers to point 5, but the points are 1..4"))
        << e.what();
  }
}

}  // namespace
}  // namespace tsubu

namespace tsubu {
namespace {

// Each node attribute and the marker are arrays of their own (they once shared
// one storage, so every attribute showed the last one's values).
TEST(TetGenReader, NodeAttributesAndMarkersAreSeparateArrays) {
  const test::ScratchDir scratch;
  const auto& dir = scratch.path();
  std::ofstream((dir / "m.node").string()) << "4 3 2 1\n"
                                              "0 0 0 0  10 -1  7\n"
                                              "1 1 0 0  11 -2  7\n"
                                              "2 0 1 0  12 -3  8\n"
                                              "3 0 0 1  13 -4  8\n";
  std::ofstream((dir / "m.ele").string()) << "1 4 0\n0 0 1 2 3\n";
  const ImportResult r = import_file((dir / "m.node").string());
  std::map<std::string, std::pair<double, double>> range;
  for (const auto& a : r.report.arrays) range[a.name] = {a.min, a.max};
  ASSERT_EQ(range.count("attribute_0"), 1u);
  EXPECT_EQ(range["attribute_0"], std::make_pair(10.0, 13.0));
  EXPECT_EQ(range["attribute_1"], std::make_pair(-4.0, -1.0));
  EXPECT_EQ(range["boundary_marker"], std::make_pair(7.0, 8.0));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace tsubu
